# E03 (section 3.6.1): 10 deg beta doublet (+10 on [1, 9) s, -10 on [9, 17) s,
# 22 s; the timing is our choice: the 2 deg/s beta-dot limit needs 8-s halves) with
# the BFSC position-level law (Kp = diag(1, 2), rho_alpha = 2, rho_beta = 3)
# and the tracking velocity-level law; constraint set [alpha_max alpha_min delta_alpha beta_max
# beta_min delta_beta] = [13 -4 0.5 4 -4 0.5] deg; no unstart model (section 2.5.1). Full state
# feedback, assumed model perturbed per Table 5.1 (seed 1). Layer on config/default.yaml.
# Measured (ghv sim): beta -4.45 to 4.45 deg; limit cycle in the transition band as in the 6 deg case
# (in-band output gain of (3.16) 35 1/s at the hold equilibrium, up to 68 1/s): total variation
# of the surface commands 4184 deg (SMSC 1306).
/**:
  ros__parameters:
    assumed.uncertainty_seed: 1
    assumed.min_relative: 0.2

plant:
  ros__parameters:
    duration_s: 22.0
    unstart_enabled: false

reference:
  ros__parameters:
    beta.shape: doublet
    beta.amplitude_deg: 10.0
    beta.start_s: 1.0
    beta.width_s: 8.0

position_ndi:
  ros__parameters:
    law: bfsc
    k_diag: [1.0, 2.0]
    gamma_w: 1.0e-4
    constraints_deg: [13.0, -4.0, 0.5, 4.0, -4.0, 0.5]
    rho_alpha: 2.0
    rho_beta: 3.0
    output_rate_limit_dps: [0.0, 2.0]   # desired beta-dot limit (ours, see position_ndi.py)

velocity_ndi:
  ros__parameters:
    ruddervator_differential_limit_deg: 28.28   # |d_tr - d_tl| (ours, see velocity_ndi.py)
