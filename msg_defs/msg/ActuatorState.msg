# State of the surface actuators inside the plant (after the input delay and actuator dynamics).
# Units: rad, rad/s.

std_msgs/Header header

string[] names                  # surface names
float64[] position              # actual deflection, rad
float64[] rate                  # deflection rate, rad/s
float64[] commanded             # command reaching the actuator after the input delay, rad
bool[] position_limited         # at its position limit this step
bool[] rate_limited             # at its rate limit this step
float64 throttle                # applied throttle, 1
