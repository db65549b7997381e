"""Where each state sits in the F-16 state vector (Stevens, Lewis & Johnson's 13-state model):
the one definition of its layout.

x shape (13,)::

    index  0   1  2  3  4  5  6  7  8  9      10    11  12
    state  VT  α  β  φ  θ  ψ  P  Q  R  north  east  h   pow
    unit   ft/s  rad ...         rad/s     ft    ft    ft  percent (engine power)

Use the names, never the numbers: ``x[ALPHA]``, ``x[BODY_RATES]``.
"""

VT, ALPHA, BETA, PHI, THETA, PSI, P, Q, R, NORTH, EAST, H, POW = range(13)
N_STATES = 13
#: Body rates P, Q, R, rad/s
BODY_RATES = slice(P, R + 1)

#: Name and unit of each state.
STATE_NAMES = ("VT_ft_s", "alpha_rad", "beta_rad", "phi_rad", "theta_rad", "psi_rad",
               "p_rad_s", "q_rad_s", "r_rad_s", "north_ft", "east_ft", "h_ft", "power_pct")
