# Control-surface and throttle command from the velocity-level NDI (and the VT PID).
# The plant holds the last command it received (zero-order hold).
# GHV surfaces, in order: right elevon, left elevon, right ruddervator, left ruddervator
# (delta_f_r, delta_f_l, delta_t_r, delta_t_l). F-16: elevator, aileron, rudder.

std_msgs/Header header          # stamp: simulated time the command was computed for

string[] names                  # surface names, same length as deflection
float64[] deflection            # commanded deflection, rad (positive per the vehicle's convention)
float64 throttle                # commanded throttle, 1 (0-1); NaN keeps the last throttle
