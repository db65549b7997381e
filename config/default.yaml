# Base parameters of the node graph (ROS format: node_name: ros__parameters: ...). Experiment
# files in config/experiments/ are layered on top of this one (later files win).
# The /** section is read by every node: clock mode, stage rates (each consumer knows its
# producers' periods: ghv_ros/runtime/schedule.py), flight condition, assumed-model seed.
# Units: rates in Hz, times in s, angles in degrees only where the name says _deg.
/**:
  ros__parameters:
    use_sim_time: true
    graph.clock_mode: lockstep
    graph.plant_rate_hz: 100.0
    graph.sensors_rate_hz: 100.0
    graph.estimator_rate_hz: 100.0
    graph.position_ndi_rate_hz: 100.0
    graph.velocity_ndi_rate_hz: 100.0
    graph.unstart_monitor_rate_hz: 100.0
    graph.reference_rate_hz: 100.0
    flight.mach: 6.0
    flight.altitude_ft: 80000.0

plant:
  ros__parameters:
    use_sim_time: false          # the plant is the source of /clock
    vehicle: ghv6dof
    dt_s: 0.001
    delay_s: 0.01
    rate_factor: 1.0
    duration_s: 10.0
    lockstep_wait_for: [control/surface_command]

reference:
  ros__parameters:
    command_type: angles_aero
    add_trim_alpha: true

sensors:
  ros__parameters:
    measured: [airspeed, attitude, rates]
    std_airspeed_fps: 7.07
    std_rates_dps: 0.1
    seed: 1

estimator:
  ros__parameters:
    estimator: truth
