# E11 (section 7.6): T = 0.01 s, the continuous zoh law on the GHV's p, q, r (the first
# comparison of section 7.6; then T = 0.05, 0.1, 0.15 s in the other e11 files).
/**:
  ros__parameters:
    graph.velocity_ndi_rate_hz: 100.0
    flight.mach: 6.0
    flight.altitude_ft: 80000.0

launcher:
  ros__parameters:
    nodes: [plant, sensors, estimator, velocity_ndi, reference]

plant:
  ros__parameters:
    vehicle: ghv6dof
    duration_s: 10.0
    delay_s: 0.0
    unstart_enabled: false
    actuators: direct

reference:
  ros__parameters:
    command_type: body_rates
    add_trim_alpha: false
    p.shape: doublet
    p.amplitude_deg: 5.0
    p.start_s: 1.0
    p.width_s: 2.0
    q.shape: step
    q.amplitude_deg: 0.5
    q.start_s: 4.0
    q.end_s: 7.0

velocity_ndi:
  ros__parameters:
    law: continuous_zoh
    preset: e11
    assumed.uncertainty_seed: 1
