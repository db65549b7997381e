# E02 variant (NOT the text's (2.8)-(2.9)): layer on an E02 SMSC file, e.g.
#   ghv sim config/experiments/e02_smsc_alpha5_disturbance.yaml config/experiments/e02_smsc_inward_target.yaml
# As printed, once y passes ymax + delta (the modulation's dependency on the true output, the
# disturbance safeguard of (2.9)) the mode M = I tracks y_th = ymax + delta, the edge of Y, even
# where ym lies well inside. In the alpha disturbance case (ym = 7.4 deg, K2 = K1 = 1 1/s) it
# then asks alpha-dot = 1 1/s x (13.5 - alpha), about -0.4 deg/s, where the tracking law asks
# -6 deg/s, and holds alpha at 13.5-13.9 deg until ym leaves at 19 s. With
# smsc_beyond_target: inward the constraining mode aims at ym wherever ym lies inside y_th
# (control/smsc.inward_target), so it pulls back at least as hard as the tracking mode;
# everywhere else the law is unchanged (the beta doublets, the beta disturbance case and the
# alpha doublets give the same samples: ym is then at or beyond y_th).
# Measured (ghv sim, seed 1): alpha disturbance case alpha max 13.86 deg (printed 13.99; tracking
# 13.86), time beyond 13.5 deg 0.16 s (printed 1.29 s), total variation 567 deg (printed 1209).
position_ndi:
  ros__parameters:
    smsc_beyond_target: inward
