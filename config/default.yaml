# Default parameters of the node graph (ROS format: node_name: ros__parameters: ...).
# Angles in degrees only where the name says _deg; rates in Hz; times in s.
reference:
  ros__parameters:
    rate_hz: 50.0
    command_type: angles_aero
    channel: alpha
    shape: doublet
    amplitude_deg: 4.0
    start_s: 1.0
    width_s: 2.0

plant:
  ros__parameters:
    rate_hz: 1000.0

sensors:
  ros__parameters:
    rate_hz: 100.0

estimator:
  ros__parameters:
    rate_hz: 100.0

position_ndi:
  ros__parameters:
    rate_hz: 100.0

velocity_ndi:
  ros__parameters:
    rate_hz: 100.0

unstart_monitor:
  ros__parameters:
    rate_hz: 100.0
