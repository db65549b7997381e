# E02 (sections 2.5 and 3.6): 10 deg alpha doublet about trim (+10 on [1, 6) s, -10 on [6, 11) s,
# 16 s; the timing is our choice) with the tracking position-level law and the tracking velocity-level
# law; constraint set [alpha_max alpha_min delta_alpha beta_max beta_min delta_beta] =
# [13 -4 0.5 4 -4 0.5] deg. The tracking case is the unconstrained comparison. Full state feedback,
# assumed model perturbed per Table 5.1 (seed 1). Layer on config/default.yaml.
# Measured (ghv sim): alpha >= -4.47 deg: alpha = -4.47 deg already takes +30 deg of surface on this
# truth GHV (the database's pitch moment at negative alpha), so the tracking law is stopped there by the
# surface limits (it violates alpha_min = -4 deg; its reference model goes to -7.5 deg).
/**:
  ros__parameters:
    assumed.uncertainty_seed: 1
    assumed.min_relative: 0.2

plant:
  ros__parameters:
    duration_s: 16.0
    unstart_enabled: false

reference:
  ros__parameters:
    alpha.shape: doublet
    alpha.amplitude_deg: 10.0
    alpha.start_s: 1.0
    alpha.width_s: 5.0

position_ndi:
  ros__parameters:
    law: tracking
    k_diag: [1.0, 4.0]
    gamma_w: 1.0e-4
    output_rate_limit_dps: [0.0, 2.0]   # desired beta-dot limit (ours, see position_ndi.py)

velocity_ndi:
  ros__parameters:
    ruddervator_differential_limit_deg: 28.28   # |d_tr - d_tl| (ours, see velocity_ndi.py)
