# E02 variant (NOT the text's (2.52)): layer on an E02 SMSC beta file, e.g.
#   ghv sim config/experiments/e02_smsc_beta10.yaml config/experiments/e02_smsc_beta_lag_margin.yaml
# SMSC's constraining mode aims beta at its threshold y_th = +-(beta_max + delta_beta) (2.8), the
# edge of Y itself, and the sliding term of (2.17) drives it there at the position level's 2 deg/s
# beta-rate limit. The velocity level (reference model tau = 0.1 s, 0.01 s delay, 25 Hz actuators)
# lags the desired rate by about 0.1 s, so beta overshoots the threshold by about
# 2 deg/s x 0.1 s = 0.2 deg (measured with the printed box: max |beta| 4.61 / 4.68 deg, 6 / 10 deg
# doublets). This layer keeps the hard limit +-4.5 deg and sets the design box 0.25 deg inside it:
# beta_max = 3.75, delta_beta = 0.5, so y_th = +-4.25 deg. The alpha limits are the text's.
# Measured (ghv sim, seed 1): beta6 -4.28 to 4.37 deg, beta10 -4.29 to 4.45 deg, alpha 2.2 to
# 3.9 deg; the beta5 disturbance case still reaches -4.69 deg (K2,beta eth against the pulse's
# -1.72 deg/s leaves beta 0.43 deg beyond y_th; the beta-dot limit is not active there; see
# e02_smsc_beta_disturbance_margin.yaml).
position_ndi:
  ros__parameters:
    constraints_deg: [13.0, -4.0, 0.5, 3.75, -3.75, 0.5]
