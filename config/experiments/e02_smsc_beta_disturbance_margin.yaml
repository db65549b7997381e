# E02 variant (NOT the text's (2.52)): layer on an E02 SMSC beta file, e.g.
#   ghv sim config/experiments/e02_smsc_beta5_disturbance.yaml config/experiments/e02_smsc_beta_disturbance_margin.yaml
# Mechanism of the beta disturbance case (measured, ghv sim): the -y pulse gives
# beta-dot d = F/(m VT) = -1.72 deg/s for 1 s. SMSC is then in its constraining mode (m = 1) with
# a still reference (ym = -5 deg, ym-dot = 0), where the sliding gain KSC (2.17) = -|ym-dot| is 0
# and only K2,beta eth acts: beta settles where K2 eth = |d|, i.e. |d| / K2 = 1.72 / 4 = 0.43 deg
# beyond y_th (measured -4.94 deg with y_th = -4.5; -4.69 with the lag-margin layer's y_th =
# -4.25). Neither the 2 deg/s beta-dot limit (the desired rate peaks at 1.77 deg/s) nor surface
# saturation (allocation scale 1, surfaces <= 13 deg) is active.
# A design box that keeps the hard limit +-4.5 deg under a KNOWN disturbance bound (the
# assumption of section 3.7.1, "a known bound on any external disturbances"): y_th = 4.5 -
# (lag margin 0.25, e02_smsc_beta_lag_margin.yaml) - |d| / K2 (0.43) = 3.8 deg, i.e.
# beta_max = 3.3, delta_beta = 0.5. The alpha limits are the text's.
# Measured (ghv sim, seed 1): beta5 disturbance -4.24 / 3.93 deg, total variation 1135 deg;
# beta6 -3.85 / 3.96 deg (1157 deg), beta10 -3.86 / 4.00 deg (1424 deg); alpha 2.2-3.9 deg.
# Cost: the doublets hold |beta| near 3.9 deg instead of 4.4-4.6.
position_ndi:
  ros__parameters:
    constraints_deg: [13.0, -4.0, 0.5, 3.3, -3.3, 0.5]
