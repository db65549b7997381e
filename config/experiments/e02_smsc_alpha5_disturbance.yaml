# E2 (section 2.5.2): SMSC outer law, 5 deg alpha doublet about trim (+5 on [9, 15) s, -5 on
# [15, 21) s; timing our choice) with a 1250 lbf +z force pulse at 17 s for 1 s. On this truth GHV
# (200,000 lb) the pulse changes alpha-dot by only ~4e-5 rad/s (see issue notes). Seed 1.
/**:
  ros__parameters:
    assumed.uncertainty_seed: 1
    assumed.min_relative: 0.2

plant:
  ros__parameters:
    duration_s: 26.0
    unstart_enabled: false
    disturbance_pulses: "z force 17.0 1.0 1250.0"

reference:
  ros__parameters:
    alpha.shape: doublet
    alpha.amplitude_deg: 5.0
    alpha.start_s: 9.0
    alpha.width_s: 6.0

position_ndi:
  ros__parameters:
    law: smsc
    k_diag: [1.0, 4.0]
    k2_diag: [1.0, 4.0]
    gamma_w: 1.0e-4
    constraints_deg: [13.0, -4.0, 0.5, 4.0, -4.0, 0.5]
    eps_th_deg: 0.05
    eps_m: 0.2
