# E2 (sections 2.5 / 3.6): the 6 deg alpha doublet, tracking outer law; as e02_tracking_alpha10.yaml with
# alpha.amplitude_deg 6 (the constraint box and gains are the text's).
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
    alpha.amplitude_deg: 6.0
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
