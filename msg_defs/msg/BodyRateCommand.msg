# Desired body rates from the position-level NDI, input of the velocity-level NDI
# (section 1.4: x_v,des). Units: rad/s and rad/s^2.

std_msgs/Header header

float64 p                       # desired roll rate, rad/s
float64 q                       # desired pitch rate, rad/s
float64 r                       # desired yaw rate, rad/s
float64 p_dot                   # its time derivative where the law supplies it, rad/s^2 (else 0)
float64 q_dot                   # rad/s^2
float64 r_dot                   # rad/s^2
