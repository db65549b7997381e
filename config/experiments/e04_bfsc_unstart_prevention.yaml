# E4 (section 3.7), prevention: BFSC outer law with the inlet unstart model. A -5e6 lbf*ft (nose-down)
# pitch-moment pulse at 10.8 s for 1 s (half the recovery pulse; the text's 500 lbf +z force changes
# alpha-dot by 1.4e-5 rad/s on this 200,000 lb vehicle) brings (alpha, beta) near the outer ellipse:
# no unstart. alpha and beta ramp together
# from trim to alpha_trim - 5.8 deg (~ -3.4 deg) and beta = 2.5 deg over 3 s from t = 2 s, hold 12 s,
# ramp back (our design: Fig. 3.13 is not readable; at alpha = -3.4 deg the outer ellipse ends at
# |beta| = 3.4 deg, and beyond beta ~ 2.6 deg the BFSC box corner alpha = -4.5 deg is outside it).
# Seed 1. Measured numbers: docs/results.md, E4.
# Measured (ghv sim): alpha >= -4.22 deg, outer-ellipse value <= 0.94, no unstart.
/**:
  ros__parameters:
    assumed.uncertainty_seed: 1
    assumed.min_relative: 0.2

plant:
  ros__parameters:
    duration_s: 22.0
    unstart_enabled: true
    disturbance_pulses: "y moment 10.8 1.0 -5.0e6"

reference:
  ros__parameters:
    alpha.shape: ramp_hold_return
    alpha.amplitude_deg: -5.8
    alpha.start_s: 2.0
    alpha.ramp_s: 3.0
    alpha.hold_s: 12.0
    beta.shape: ramp_hold_return
    beta.amplitude_deg: 2.5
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
    recovery: false
    recovery_constraints_deg: [3.4, -1.0, 0.5, 1.0, -1.0, 0.5]
    recovery_rho: [2.0, 2.0, 2.35, 2.35]
    output_rate_limit_dps: [0.0, 2.0]   # desired beta-dot limit (ours, see position_ndi.py)

velocity_ndi:
  ros__parameters:
    ruddervator_differential_limit_deg: 28.28   # |d_tr - d_tl| (ours, see velocity_ndi.py)
