# Noisy measurements from the sensor model: only what the vehicle can measure.
# A hypersonic vehicle has no alpha/beta vanes: alpha and beta are filled only in experiments
# that measure them (has_alpha_beta); otherwise they are NaN.
# Units: ft/s, rad, rad/s.

std_msgs/Header header          # stamp: simulated sample time

float64 airspeed                # VT, ft/s
float64 phi                     # rad
float64 theta                   # rad
float64 psi                     # rad
float64 p                       # rad/s
float64 q                       # rad/s
float64 r                       # rad/s
float64 alpha                   # rad, NaN unless has_alpha_beta
float64 beta                    # rad, NaN unless has_alpha_beta
float64 altitude                # ft, NaN unless has_altitude

bool has_airspeed
bool has_attitude               # phi, theta, psi
bool has_rates                  # p, q, r
bool has_alpha_beta
bool has_altitude

uint64 sequence                 # sample counter since start, for loss accounting
