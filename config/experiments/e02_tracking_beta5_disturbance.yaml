# E02 (sections 2.5 and 3.6.2): 5 deg beta doublet (+5 on [4, 13) s, -5 on [13, 22) s, 28 s;
# timing our choice) with a -y force pulse at 20 s for 1 s on the negative half. The text's
# 2000 lbf changes beta-dot by 5.5e-5 rad/s on this 200,000 lb vehicle; the equivalent used
# here, 1.1e6 lbf (beta-dot -0.03 rad/s), is sized so that the tracking law passes the HIFiRE
# unstart value -5.4 deg.
# Outer law: the unconstrained tracking position-level law (the comparison case). Seed 1.
# Measured (ghv sim): beta min -5.44 deg (past the unstart value -5.4 deg).
/**:
  ros__parameters:
    assumed.uncertainty_seed: 1
    assumed.min_relative: 0.2

plant:
  ros__parameters:
    duration_s: 28.0
    unstart_enabled: false
    disturbance_pulses: "y force 20.0 1.0 -1.1e6"

reference:
  ros__parameters:
    beta.shape: doublet
    beta.amplitude_deg: 5.0
    beta.start_s: 4.0
    beta.width_s: 9.0

position_ndi:
  ros__parameters:
    law: tracking
    k_diag: [1.0, 4.0]
    gamma_w: 1.0e-4
    output_rate_limit_dps: [0.0, 2.0]   # desired beta-dot limit (ours, see position_ndi.py)

velocity_ndi:
  ros__parameters:
    ruddervator_differential_limit_deg: 28.28   # |d_tr - d_tl| (ours, see velocity_ndi.py)
