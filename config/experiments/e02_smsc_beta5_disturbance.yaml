# E02 (section 2.5.2): 5 deg beta doublet (+5 on [4, 13) s, -5 on [13, 22) s, 28 s;
# timing our choice) with a -y force pulse at 20 s for 1 s on the negative half. The text's
# 2000 lbf changes beta-dot by 5.5e-5 rad/s on this 200,000 lb vehicle; the equivalent used
# here, 1.1e6 lbf (beta-dot -0.03 rad/s), is sized so that the tracking law passes the HIFiRE
# unstart value -5.4 deg.
# Outer law: the SMSC position-level law (K1 = K2 = diag(1, 4), eps_th = 0.05 deg, eps_m = 0.2). Seed 1.
# Measured (ghv sim): beta min -4.94 deg; total variation of the surface commands 861 deg.
# Mechanism: K2,beta eth = 4 eth against the pulse's beta-dot of -1.72 deg/s leaves beta 0.43 deg
# beyond y_th (KSC (2.17) is 0 with a still reference); layer e02_smsc_beta_disturbance_margin.yaml
# (our box, y_th = 3.8 deg): -4.24 deg.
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
    law: smsc
    k_diag: [1.0, 4.0]
    k2_diag: [1.0, 4.0]
    gamma_w: 1.0e-4
    constraints_deg: [13.0, -4.0, 0.5, 4.0, -4.0, 0.5]
    eps_th_deg: 0.05
    eps_m: 0.2
    output_rate_limit_dps: [0.0, 2.0]   # desired beta-dot limit (ours, see position_ndi.py)

velocity_ndi:
  ros__parameters:
    ruddervator_differential_limit_deg: 28.28   # |d_tr - d_tl| (ours, see velocity_ndi.py)
