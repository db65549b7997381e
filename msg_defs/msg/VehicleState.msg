# Truth state of the simulated vehicle, published by the plant at its output rate.
# Units: the dissertation's imperial set (ft, s, lbf, slug); angles in radians.
# Frames: body axes x forward, y right, z down; position north-east, altitude positive up.

std_msgs/Header header          # stamp: simulated time of this state

string vehicle                  # "ghv6dof", "ghv_longitudinal" or "f16"

float64 airspeed                # VT, true airspeed, ft/s
float64 alpha                   # angle of attack, rad
float64 beta                    # sideslip angle, rad
float64 phi                     # roll angle (3-2-1 Euler), rad
float64 theta                   # pitch angle (3-2-1 Euler), rad
float64 psi                     # yaw angle (3-2-1 Euler), rad
float64 p                       # body roll rate, rad/s
float64 q                       # body pitch rate, rad/s
float64 r                       # body yaw rate, rad/s
float64 north                   # position north of the start point, ft
float64 east                    # position east of the start point, ft
float64 altitude                # altitude above mean sea level, ft

float64 mach                    # Mach number, 1
float64 dynamic_pressure        # qbar, lbf/ft^2
float64 engine_power            # F-16 engine power state, percent (0-100); NaN for the GHV
float64 throttle                # throttle actually applied by the plant, 1 (0-1)
