# E03 (section 3.6.2): 5 deg alpha doublet about trim (+5 on [13, 19) s, -5 on [19, 25) s,
# 30 s; timing our choice) with a +z force pulse at 17 s for 1 s on the positive half (+z raises
# alpha, eq. (1.32)). The text's 1250 lbf changes alpha-dot by 3.4e-5 rad/s on this 200,000 lb
# vehicle; the equivalent used here, 6.5e6 lbf (alpha-dot +0.18 rad/s), is sized so that the
# tracking law leaves the set (alpha > 13.5 deg).
# Outer law: the BFSC position-level law (Kp = diag(1, 2), rho_alpha = 2, rho_beta = 3). Seed 1.
# Measured (ghv sim): alpha max 13.46 deg (inside).
/**:
  ros__parameters:
    assumed.uncertainty_seed: 1
    assumed.min_relative: 0.2

plant:
  ros__parameters:
    duration_s: 30.0
    unstart_enabled: false
    disturbance_pulses: "z force 17.0 1.0 6.5e6"

reference:
  ros__parameters:
    alpha.shape: doublet
    alpha.amplitude_deg: 5.0
    alpha.start_s: 13.0
    alpha.width_s: 6.0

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
