# E03 (section 3.6.1): 6 deg beta doublet (+6 on [1, 9) s, -6 on [9, 17) s,
# 22 s; the timing is our choice: the 2 deg/s beta-dot limit needs 8-s halves) with
# the BFSC position-level law (Kp = diag(1, 2), rho_alpha = 2, rho_beta = 3)
# and the tracking velocity-level law; constraint set [alpha_max alpha_min delta_alpha beta_max
# beta_min delta_beta] = [13 -4 0.5 4 -4 0.5] deg; no unstart model (section 2.5.1). Full state
# feedback, assumed model perturbed per Table 5.1 (seed 1). Layer on config/default.yaml.
# Measured (ghv sim): beta -4.35 to 4.35 deg; limit cycle of 0.6 deg p-p, 1.25 Hz in the transition band
# [4, 4.5] deg, surfaces at +-30 deg: total variation of the surface commands 4134 deg (SMSC 1022).
# Cause: there (3.16) presents an output gain Kb + (ym_dot + Kb ym) dF'*/dbeta of 35-41 1/s
# (BFSC.loop_gain), above what this beta loop carries; see e03_bfsc_beta_wide_band.yaml.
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
    beta.amplitude_deg: 6.0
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
