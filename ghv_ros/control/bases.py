"""Basis functions b(x) of the adaptive laws: GHV position level (2.49), velocity level
(2.50)-(2.51), and the F-16 rate basis of section 7.5.1.

All angles in rad, rates in rad/s, q̄ in lbf/ft², VT in ft/s, thrust moments in ft·lbf. The
ordering of each vector is that of the dissertation, so the block-diagonal gains of E2
(ΓW,v = blkdiag(1e-5·I7, 1e-3·I10)) line up with the entries.
"""

from __future__ import annotations

import numpy as np

#: lengths of the bases (ΓW,p = 1e-4·I5 and ΓW,v of (2.55) fix them)
POSITION_BASIS_SIZE = 5
VELOCITY_BASIS_SIZE = 17
F16_RATE_BASIS_SIZE = 16


def position_level_basis(qbar: float, VT: float, alpha: float, beta: float) -> np.ndarray:
    """bp(x) (2.49) = [q̄/(VT cosβ), q̄α/(VT cosβ), q̄α²/(VT cosβ), q̄/VT, q̄β/VT].

    Parameters
    ----------
    qbar : float
        Dynamic pressure q̄, lbf/ft².
    VT : float
        True airspeed, ft/s (> 0).
    alpha, beta : float
        Angle of attack and sideslip, rad.

    Returns
    -------
    ndarray, shape (5,)
        Units lbf·s/ft³ (times rad for the α, β terms), as the lift/side-force terms
        of fp(x) (1.50) scale with q̄/VT.
    """
    lift_scale = qbar / (VT * np.cos(beta))
    side_scale = qbar / VT
    return np.array([lift_scale, lift_scale * alpha, lift_scale * alpha**2,
                     side_scale, side_scale * beta])


def output_powers(alpha: float, beta: float, i: int) -> np.ndarray:
    """y_p^(i) = [αⁱ βⁱ] (2.51), shape (2,)."""
    return np.array([alpha**i, beta**i])


def velocity_level_basis(MT, qbar: float, VT: float, p: float, q: float, r: float,
                         alpha: float, beta: float) -> np.ndarray:
    """bv(x) (2.50) = [MTᵀ, q̄, (q̄/VT)xvᵀ, pq, qr, pr, p²−r², q̄ypᵀ, q̄yp⁽²⁾ᵀ, q̄yp⁽³⁾ᵀ]ᵀ.

    Parameters
    ----------
    MT : array_like, shape (3,)
        Thrust moment about the body axes, ft·lbf.
    qbar : float
        Dynamic pressure, lbf/ft².
    VT : float
        True airspeed, ft/s (> 0).
    p, q, r : float
        Body rates xv = [p q r], rad/s.
    alpha, beta : float
        yp = [α β] (2.46), rad.

    Returns
    -------
    ndarray, shape (17,)
        First 7 entries (thrust moment, q̄, damping) and last 10 (inertial coupling and the
        α/β polynomial of the moment coefficients), matching the two blocks of (2.55).
    """
    MT = np.asarray(MT, dtype=float).reshape(3)
    xv = np.array([p, q, r])
    yp = np.array([alpha, beta])
    return np.concatenate([
        MT,
        [qbar],
        (qbar / VT) * xv,
        [p * q, q * r, p * r, p**2 - r**2],
        qbar * yp,
        qbar * output_powers(alpha, beta, 2),
        qbar * output_powers(alpha, beta, 3),
    ])


def f16_rate_basis(VT: float, alpha: float, beta: float, p: float, q: float, r: float,
                   b_span: float, c_bar: float) -> np.ndarray:
    """F-16 basis b(x(nT)) of section 7.5.1 (16 entries).

    [β, b p/(2VT), b r/(2VT), 1, α, c̄q/(2VT), c̄αq/(2VT), c̄α²q/(2VT), c̄α³q/(2VT), α⁴, β², β³,
    pr, pq, qr, r²−p²], angles rad, rates rad/s, b_span and c_bar in ft.
    """
    hb = b_span / (2.0 * VT)
    hc = c_bar / (2.0 * VT)
    return np.array([beta, hb * p, hb * r, 1.0, alpha, hc * q, hc * alpha * q,
                     hc * alpha**2 * q, hc * alpha**3 * q, alpha**4, beta**2, beta**3,
                     p * r, p * q, q * r, r**2 - p**2])
