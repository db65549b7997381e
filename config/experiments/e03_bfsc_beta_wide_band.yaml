# E03 variant (NOT the text's (3.57)): layer on an E03 beta file, e.g.
#   ghv sim config/experiments/e03_bfsc_beta6.yaml config/experiments/e03_bfsc_beta_wide_band.yaml
# The beta transition band is widened from delta_beta = 0.5 to 1.5 deg and beta_max lowered from
# 4 to 3 deg, so that the box Y = beta_max + delta_beta = +-4.5 deg is unchanged. With the printed
# band, (3.16) presents an output gain Kb + (ym_dot + Kb ym) dF'*/dbeta of 35-68 1/s inside
# [4, 4.5] deg (control/bfsc.py, BFSC.loop_gain), above what this vehicle's beta loop carries
# (~35 1/s small-signal, ~20 1/s once beta arrives at the 2 deg/s limit), and BFSC limit-cycles.
# The wide band brings it to <= 14 1/s.
# Measured (ghv sim): beta6 -3.60 to 3.56 deg, total variation 778 deg (SMSC 1022, BFSC as printed
# 4134); beta10 -3.92 to 3.88 deg, 840 deg (SMSC 1306, printed 4184); beta5 disturbance min
# -3.64 deg, 923 deg (SMSC 861, printed 4971); alpha 2.3 to 3.9 deg in all three.
position_ndi:
  ros__parameters:
    constraints_deg: [13.0, -4.0, 0.5, 3.0, -3.0, 1.5]
