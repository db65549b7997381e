# Exogenous force and moment applied at the centre of mass, body axes.
# Units: lbf and lbf*ft.

std_msgs/Header header

float64 force_x                 # lbf
float64 force_y                 # lbf
float64 force_z                 # lbf (positive down: +z)
float64 moment_x                # lbf*ft
float64 moment_y                # lbf*ft
float64 moment_z                # lbf*ft
