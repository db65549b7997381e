# E1 (dissertation section 1.4.1): baseline tracking NDI adaptive control on both levels, full
# state feedback, GHV at Mach 6, 80,000 ft. 4 deg alpha doublet about trim (+4 on [1, 5) s,
# -4 on [5, 9) s), then a 2 deg beta doublet (+2 on [11, 15) s, -2 on [15, 19) s). The doublet
# timing is not printed in the text; this is our choice. Assumed model: least-squares fit at trim
# perturbed per Table 5.1 (>= 20 %), seed 1. Layer on config/default.yaml.
/**:
  ros__parameters:
    assumed.uncertainty_seed: 1
    assumed.min_relative: 0.2

plant:
  ros__parameters:
    duration_s: 24.0

reference:
  ros__parameters:
    alpha.shape: doublet
    alpha.amplitude_deg: 4.0
    alpha.start_s: 1.0
    alpha.width_s: 4.0
    beta.shape: doublet
    beta.amplitude_deg: 2.0
    beta.start_s: 11.0
    beta.width_s: 4.0

position_ndi:
  ros__parameters:
    law: tracking
    k_diag: [1.0, 4.0]
    gamma_w: 1.0e-4

velocity_ndi:
  ros__parameters:
    kv_diag: [7.5, 7.5, 7.5]
    gamma_lambda: 1.0e-5
    gamma_w_blocks: [1.0e-5, 1.0e-3]
    lambda0: 1.1
