# E02 variant (NOT the text's (2.52) box nor its K2 = diag(1, 4)): layer on the E02 SMSC alpha
# disturbance file:
#   ghv sim config/default.yaml config/experiments/e02_smsc_alpha5_disturbance.yaml \
#           config/experiments/e02_smsc_alpha_disturbance_margin.yaml
# Why (measured, docs/results.md "The disturbance cases"): the +z pulse gives alpha-dot = +10 deg/s
# for 1 s. SMSC is in its tracking mode while alpha rises (ym = 7.4 deg is inside the box, m = 0),
# so as printed it is the tracking law until alpha reaches ymax + delta = 13.5 deg, and its
# constraining mode can then only pull back (2.9): any SMSC design that keeps the hard limit must
# act before it. This layer is that design for a KNOWN disturbance bound (section 3.7.1):
#   * a design box alpha_max = 12.0 deg (threshold 12.5 deg, 1 deg inside the hard 13.5 deg);
#   * K2,alpha = 4 1/s, the beta channel's K2 (with K2,alpha = 1 the constraining mode pulls back
#     no harder than the tracking law: 13.86 deg whatever the box);
#   * smsc_beyond_target: inward (e02_smsc_inward_target.yaml): the constraining mode aims at ym
#     when ym is inside (without it K2 = 4 holds alpha at the edge: 14.49 deg).
# Measured (ghv sim, seed 1): alpha max 13.03 deg (printed 14.00, tracking 13.86), 0.26 s above
# 12.5 deg, total variation of the surface commands 1033 deg (printed 1217).
position_ndi:
  ros__parameters:
    constraints_deg: [12.0, -4.0, 0.5, 4.0, -4.0, 0.5]
    k2_diag: [4.0, 4.0]
    smsc_beyond_target: inward
