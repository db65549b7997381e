# Default parameters of the node graph (ROS format: node_name: ros__parameters: ...).
# The /** section is read by every node: the clock mode and the rate of every stage, so that each
# consumer knows its producers' periods (latency semantics: ghv_ros/components/schedule.py).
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

plant:
  ros__parameters:
    use_sim_time: false          # the plant is the source of /clock
    vehicle: ghv6dof
    mach: 6.0
    altitude_ft: 80000.0
    dt_s: 0.001
    delay_s: 0.01
    rate_factor: 1.0
    duration_s: 10.0
    # No controller in the graph yet: hold the trim command and keep the plant in step with the
    # estimator and the unstart monitor (the last stages that run).
    lockstep_wait_for: [estimate/state, inlet/status]

reference:
  ros__parameters:
    command_type: angles_aero
    channel: alpha
    shape: doublet
    amplitude_deg: 4.0
    start_s: 1.0
    width_s: 2.0

sensors:
  ros__parameters:
    measured: [airspeed, attitude, rates]
    std_airspeed_fps: 7.07
    std_attitude_deg: 0.0
    std_rates_dps: 0.1
    seed: 1

estimator:
  ros__parameters:
    estimator: truth
