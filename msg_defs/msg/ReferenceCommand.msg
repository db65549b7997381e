# Commanded trajectory from the reference node (or any other publisher).
# Which fields are used depends on command_type; unused fields are NaN.
# Units: rad, rad/s, ft/s.

uint8 ANGLES_AERO=0             # alpha, beta commanded (chapters 1-3, 6)
uint8 ANGLES_EULER=1            # phi, theta, psi commanded (chapters 4-5)
uint8 BODY_RATES=2              # p, q, r commanded (chapter 7)

std_msgs/Header header

uint8 command_type
string profile                  # name of the command profile, e.g. "doublet"

float64 alpha                   # rad
float64 beta                    # rad
float64 phi                     # rad
float64 theta                   # rad
float64 psi                     # rad
float64 p                       # rad/s
float64 q                       # rad/s
float64 r                       # rad/s
float64 airspeed                # VT held by the throttle PID, ft/s
