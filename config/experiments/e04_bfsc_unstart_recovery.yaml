# E4 (section 3.7), recovery: BFSC outer law with the inlet unstart model. alpha and beta ramp together
# from trim to alpha_trim - 5.8 deg (~ -4 deg) and beta = 1.8 deg over 3 s from t = 2 s, hold 12 s,
# ramp back (our design: Fig. 3.13 is not readable; a larger |beta| cannot be held on this truth
# GHV), with a -1e7 lbf*ft pitch-moment pulse at 10.8 s (the text's 2500 lbf force does not unstart this 200,000 lb vehicle), unstart, recovery bounding functions while unstarted, restart. Seed 1.
/**:
  ros__parameters:
    assumed.uncertainty_seed: 1
    assumed.min_relative: 0.2

plant:
  ros__parameters:
    duration_s: 22.0
    unstart_enabled: true
    disturbance_pulses: "y moment 10.8 1.0 -1.0e7"

reference:
  ros__parameters:
    alpha.shape: ramp_hold_return
    alpha.amplitude_deg: -5.8
    alpha.start_s: 2.0
    alpha.ramp_s: 3.0
    alpha.hold_s: 12.0
    beta.shape: ramp_hold_return
    beta.amplitude_deg: 1.8
    beta.start_s: 2.0
    beta.ramp_s: 3.0
    beta.hold_s: 12.0

position_ndi:
  ros__parameters:
    law: bfsc
    k_diag: [1.0, 2.0]
    gamma_w: 1.0e-4
    constraints_deg: [13.0, -4.0, 0.5, 4.0, -4.0, 0.5]
    rho_alpha: 2.0
    rho_beta: 3.0
    recovery: true
    recovery_constraints_deg: [3.4, -1.0, 0.5, 1.0, -1.0, 0.5]
    recovery_rho: [2.0, 2.0, 2.35, 2.35]
