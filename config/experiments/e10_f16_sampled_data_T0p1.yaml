# E10 (section 7.5): F-16 body-rate tracking (p, q, r) with the sampled-data law at T = 0.1 s (the
# velocity stage's rate), the plant holding each command for T (zero-order hold). Trim VT = 750
# ft/s, h = 20,000 ft, xcg = 0.25 c-bar, throttle at trim; assumed polynomial model of 7.5.1 with
# inertia errors +10, +20, +20, +5 slug ft^2; AB2; Gamma_Theta = (0.01, 1, 1); G = 10 I3. Command:
# +-20 deg/s roll-rate doublet on [1, 5) s and a 5 deg/s pitch-rate step on [4, 7) s (the figures
# are lost; our reading of 7.5.2). Only the nodes this experiment uses are started.
/**:
  ros__parameters:
    graph.velocity_ndi_rate_hz: 10.0
    f16.vt_fps: 750.0
    f16.altitude_ft: 20000.0
    f16.xcg: 0.25

launcher:
  ros__parameters:
    nodes: [plant, sensors, estimator, velocity_ndi, reference]

plant:
  ros__parameters:
    vehicle: f16
    duration_s: 10.0

reference:
  ros__parameters:
    command_type: body_rates
    add_trim_alpha: false
    p.shape: doublet
    p.amplitude_deg: 20.0
    p.start_s: 1.0
    p.width_s: 2.0
    q.shape: step
    q.amplitude_deg: 5.0
    q.start_s: 4.0
    q.end_s: 7.0

velocity_ndi:
  ros__parameters:
    law: sampled_data
    sampled_data.vehicle: f16
    # (7.53): G = 10 I3, Gamma_Theta = (0.01, 1, 1), AB2
    sampled_data.G: 10.0
    sampled_data.gamma_theta: [0.01, 1.0, 1.0]
    sampled_data.lmm: ab2
    # Not printed, chosen here: reference model dym/dt = -2.5 ym + 2.5 r for both laws (one
    # sample of 0.4 s is one time constant, a y* the slow sampling can follow); the continuous
    # law keeps the section 1.4 baseline velocity gain K = 7.5 I3 (1/s), Gamma_W = 1 I16 (the
    # F-16 basis is O(1)), W column bound 100, Gamma_Lambda = 0.01 I3, Lambda(0) = I.
    sampled_data.reference_bandwidth_rad_s: 2.5
    sampled_data.K: 7.5
    sampled_data.gamma_w: [1.0]
    sampled_data.w_bound: 100.0
    sampled_data.gamma_lambda: 0.01
    sampled_data.lambda0: 1.0
    # the F-16 surface stops: aileron 21.5, elevator 25, rudder 30 deg (the law's order)
    sampled_data.command_limits_deg: [21.5, 25.0, 30.0]
