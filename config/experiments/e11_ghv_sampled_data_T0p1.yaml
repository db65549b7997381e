# E11 (section 7.6): GHV 6-DOF body-rate tracking (p, q, r) with the sampled-data law (7.13), (7.31)-(7.34), AB2, G = I3, Gamma_Theta = (1, 1, 1) (7.54), basis (2.50),
# at T = 0.1 s (the velocity stage's rate), the plant holding each command for T
# (zero-order hold). Mach 6, 80,000 ft trim; VT held by the PID on throttle sampled at T. Plant as the
# text's E11: no input time delay, no inlet unstart model, "direct" surfaces (the "digital control
# signal" of 7.6: 250 Hz, +-30 deg, 10,000 deg/s; stages/plant.py ACTUATOR_MODELS). Assumed
# model fitted at trim and perturbed per Table 5.1, seed 1 (assumed.uncertainty_seed).
# Command: +-5 deg/s roll-rate doublet on [1, 5) s and a 0.5 deg/s pitch-rate step
# on [4, 7) s: the E10 shape scaled to the GHV at Mach 6. Command limits +-30 deg and |dt,r - dt,l| <=
# 28.28 deg. Only the nodes this
# experiment uses are started.
/**:
  ros__parameters:
    graph.velocity_ndi_rate_hz: 10.0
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
    law: sampled_data
    sampled_data.vehicle: ghv
    # (7.54): G = I3, Gamma_Theta = (1, 1, 1), AB2, basis (2.50)
    sampled_data.G: 1.0
    sampled_data.gamma_theta: [1.0, 1.0, 1.0]
    sampled_data.lmm: ab2
    # the E1/E2 baseline velocity level for the continuous law and the reference model of both:
    # dy/dt = -10 y + 10 [pd qd rd], Kv = 7.5 I3, Gamma_W,v = blkdiag(1e-5 I7, 1e-3 I10),
    # Gamma_Lambda,v = 1e-5 I4, Lambda_v(0) = 1.1 I4, W(0) = 0
    sampled_data.reference_bandwidth_rad_s: 10.0
    sampled_data.K: 7.5
    sampled_data.gamma_w: [1.0e-5, 1.0e-5, 1.0e-5, 1.0e-5, 1.0e-5, 1.0e-5, 1.0e-5,
                           1.0e-3, 1.0e-3, 1.0e-3, 1.0e-3, 1.0e-3, 1.0e-3, 1.0e-3, 1.0e-3, 1.0e-3, 1.0e-3]
    sampled_data.w_bound: 1000.0
    sampled_data.gamma_lambda: 1.0e-5
    sampled_data.lambda0: 1.1
    # the surface stops (without them some uncertainty draws wind the law up at 0.01 s) and the
    # two-loop velocity level's ruddervator differential limit
    sampled_data.command_limits_deg: [30.0]
    sampled_data.differential_limit_deg: 28.28
    assumed.uncertainty_seed: 1
