"""Where each state sits in the GHV state vectors: the one definition of their layouts.

6-DOF (``six_dof.Ghv6Dof``), x shape (12,): the dissertation's x = [VT, Φ, xa, xr]
(eqs. (1.24)-(1.27)), xa = [β, α], xr = [p, q, r], plus flat-Earth position::

    index  0   1  2  3  4  5  6  7  8  9      10    11
    state  VT  φ  θ  ψ  β  α  p  q  r  north  east  h
    unit   ft/s  rad ...      rad/s     ft    ft    ft (altitude, positive up)

Longitudinal (``longitudinal.GhvLongitudinal``), x shape (5,): eq. (4.1)'s [VT, θ, α, q] in its
order, plus the altitude h (ft). The longitudinal observer's and EnKF's state x̂ = [V̂T, θ̂, α̂,
q̂] (4.68) is its first four (``LON_FLIGHT_STATES``), same indices.

Use the names, never the numbers: ``x[ALPHA]``, ``xs[:, BETA]``, ``x[BODY_RATES]``. The numba
kernels read them as compile-time constants, so named and literal indices compile alike.
"""

# -- 6-DOF ------------------------------------------------------------------------------------
VT, PHI, THETA, PSI, BETA, ALPHA, P, Q, R, NORTH, EAST, H = range(12)
N_STATES = 12
#: Euler angles φ, θ, ψ (Φ of eq. (1.26)), rad
EULER = slice(PHI, PSI + 1)
#: xa = [β, α] (eq. (1.27)), rad
AERO_ANGLES = slice(BETA, ALPHA + 1)
#: xr = [p, q, r] (eq. (1.27)), rad/s
BODY_RATES = slice(P, R + 1)
#: The states an NDI stage reads from an estimate: VT through r. The 6-DOF observer's and
#: EnKF's state x̂ = [VT, Φ, xa, xr] (5.69) is this part of the layout, same indices.
FLIGHT_STATES = slice(VT, R + 1)
N_FLIGHT_STATES = R + 1

#: Name and unit of each state (model vocabulary).
STATE_NAMES = ("VT_fps", "phi_rad", "theta_rad", "psi_rad", "beta_rad", "alpha_rad", "p_rps",
               "q_rps", "r_rps", "north_ft", "east_ft", "h_ft")
#: The field of ``ghv_msgs/VehicleState`` and ``StateEstimate`` that carries each state.
STATE_FIELDS = ("airspeed", "phi", "theta", "psi", "beta", "alpha", "p", "q", "r", "north", "east",
                "altitude")

# -- longitudinal -----------------------------------------------------------------------------
LON_VT, LON_THETA, LON_ALPHA, LON_Q, LON_H = range(5)
LON_N_STATES = 5
LON_FLIGHT_STATES = slice(LON_VT, LON_Q + 1)
LON_STATE_NAMES = ("VT_fps", "theta_rad", "alpha_rad", "q_rps", "h_ft")
#: The 6-DOF index of each longitudinal state (the longitudinal plant reports a 6-DOF vector).
LON_IN_SIX_DOF = (VT, THETA, ALPHA, Q, H)
