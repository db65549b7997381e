"""Vectorised (ensemble) evaluation of the assumed GHV models, rows = ensemble members.

The EnKF of (4.133)-(4.137) propagates N members through the filter's model; the assumed
models of :mod:`ghv_ros.models.ghv.assumed_model` evaluate one state at a time with scalar
``math`` calls, which for N = 100 members costs a Python loop per step. The classes here
evaluate the *same equations* on arrays of shape (N, n) with numpy:

* :class:`LongitudinalBatch`: ẋ = f̂(x) + ĝ(x) u of (4.12)-(4.14), (4.18)-(4.20), (4.46),
  (4.49) for x = [VT ft/s, θ rad, α rad, q rad/s] (4.1), same as
  :meth:`AssumedModelLongitudinal.f_hat` + ``g_hat @ δ``;
* :class:`SixDofBatch`: ẋ = f̂(x) + ĝ(x) u of (1.43)-(1.45) with (5.4)-(5.9) for the 9-state
  x = [VT, φ, θ, ψ, β, α, p, q, r] (1.24), same as :meth:`AssumedModel6Dof.xdot`.

The altitude (which sets ρ and g) is one scalar per call, shared by all members: the
filter state of (4.1)/(1.24) has no altitude, and the dissertation takes q̄'s atmosphere as
known (Assumptions 4.2.2/5.2.2). The tests check both classes equal to the scalar models.
"""

from __future__ import annotations

import numpy as np

from ghv_ros.models.atmosphere import us76
from ghv_ros.models.ghv.assumed_model import AssumedCoefficients
from ghv_ros.models.ghv.state import (ALPHA, BETA, LON_ALPHA, LON_Q, LON_THETA, LON_VT,
                                      N_FLIGHT_STATES, P, PHI, PSI, Q, R, THETA, VT)
from ghv_ros.models.ghv.vehicle import EARTH_RADIUS_FT, G0_FPS2, GhvVehicle

__all__ = ["LongitudinalBatch", "SixDofBatch", "gravity_fps2"]


def gravity_fps2(h_ft: float) -> float:
    """Inverse-square gravity g0 (Re/(Re + h))², ft/s² (as the assumed and truth models)."""
    return G0_FPS2 * (EARTH_RADIUS_FT / (EARTH_RADIUS_FT + h_ft)) ** 2


def _poly(coefs, z, z2=None, z3=None):
    """Σ coefs[k] z^k elementwise, k <= 3, with the powers z², z³ shared between calls."""
    out = coefs[0] + coefs[1] * z
    if len(coefs) > 2:
        out = out + coefs[2] * (z * z if z2 is None else z2)
    if len(coefs) > 3:
        out = out + coefs[3] * (z * z * z if z3 is None else z3)
    if len(coefs) > 4:
        raise ValueError("polynomials of the assumed model have degree <= 3")
    return out


class _Common:
    def __init__(self, coeffs: AssumedCoefficients, vehicle: GhvVehicle | None):
        if not isinstance(coeffs, AssumedCoefficients):
            raise ValueError(f"coeffs must be AssumedCoefficients, got {type(coeffs).__name__}")
        self.coeffs = coeffs
        self.vehicle = GhvVehicle() if vehicle is None else vehicle
        self.mass = self.vehicle.mass_slug
        self.S = self.vehicle.S_ft2
        self._h_cache = (None, 0.0, 0.0)

    def condition(self, h_ft: float) -> tuple[float, float]:
        """(ρ slug/ft³, g ft/s²) at altitude h_ft (cached: the altitude changes slowly)."""
        if self._h_cache[0] != h_ft:
            self._h_cache = (h_ft, us76(h_ft).rho, gravity_fps2(h_ft))
        return self._h_cache[1], self._h_cache[2]

    def thrust(self, throttle: float, qbar: np.ndarray) -> np.ndarray:
        """Thrust magnitude along body x, lbf, per member (GhvVehicle.thrust_lbf)."""
        th = min(max(float(throttle), 0.0), 1.0)
        return np.minimum(th * self.vehicle.ct_max_ft2 * qbar, self.vehicle.thrust_max_lbf)


class LongitudinalBatch(_Common):
    """ẋ of the assumed longitudinal model (4.12)-(4.13) for an ensemble.

    Parameters
    ----------
    coeffs : AssumedCoefficients
        Estimated coefficients (uses CL, CD, Cm, Cmq, C̄m,δ, H[1], Iy).
    vehicle : GhvVehicle, optional
        Known mass, geometry, thrust model (thrust point for M_T).
    """

    n_states = 4
    state_names = ("VT_fps", "theta_rad", "alpha_rad", "q_rps")

    def __init__(self, coeffs: AssumedCoefficients, vehicle: GhvVehicle | None = None):
        super().__init__(coeffs, vehicle)
        if not coeffs.Iy > 0:
            raise ValueError(f"Iy = {coeffs.Iy!r} must be > 0 slug·ft²")
        # Pitch moment of thrust along x applied at r_T: (r_T × [T, 0, 0])_y = z_T·T.
        self._zt = float(self.vehicle.thrust_point_ft[2])

    def xdot(self, x: np.ndarray, surfaces: np.ndarray, throttle: float,
             h_ft: float) -> np.ndarray:
        """ẋ = f̂(x) + ĝ(x) δ, shape (N, 4).

        Parameters
        ----------
        x : ndarray, shape (N, 4)
            Members [VT ft/s, θ rad, α rad, q rad/s]; VT > 0.
        surfaces : ndarray, shape (4,)
            δ = [δf,r, δf,l, δt,r, δt,l], rad.
        throttle : float
            δth in [0, 1] (clipped as the thrust model does).
        h_ft : float
            Altitude for ρ and g, ft.
        """
        c = self.coeffs
        v = self.vehicle
        vt, theta, alpha, q = x[:, LON_VT], x[:, LON_THETA], x[:, LON_ALPHA], x[:, LON_Q]
        rho, g = self.condition(h_ft)
        qbar = 0.5 * rho * vt * vt
        qs = qbar * self.S
        t = self.thrust(throttle, qbar)
        m = self.mass
        gam = theta - alpha
        sa, ca = np.sin(alpha), np.cos(alpha)
        out = np.empty_like(x)
        a2 = alpha * alpha
        a3 = a2 * alpha
        out[:, LON_VT] = t * ca / m - _poly(c.CD, alpha, a2) * qs / m - g * np.sin(gam)  # (4.3)
        out[:, LON_THETA] = q  # (4.4)
        # (4.5)
        out[:, LON_ALPHA] = (-_poly(c.CL, alpha) * qs + m * g * np.cos(gam) - t * sa) / (m * vt) + q
        # (4.44)-(4.46), (4.49): Cq0 + q̄Sc̄/Iy (Σ_{k>=1} Cmk α^k + c̄/(2VT) Cmq q) + gq u
        cm = _poly(c.Cm, alpha, a2, a3) + c.Cm_delta_bar + v.c_ft / (2.0 * vt) * c.Cmq * q
        out[:, LON_Q] = (self._zt * t + qs * v.c_ft * cm + qs * float(c.H[1] @ surfaces)) / c.Iy
        return out


class SixDofBatch(_Common):
    """ẋ of the assumed 6-DOF model (1.43)-(1.45) for an ensemble, 9-state x (1.24).

    Parameters
    ----------
    coeffs : AssumedCoefficients
    vehicle : GhvVehicle, optional
    """

    n_states = 9
    state_names = ("VT_fps", "phi_rad", "theta_rad", "psi_rad", "beta_rad", "alpha_rad",
                   "p_rps", "q_rps", "r_rps")

    def __init__(self, coeffs: AssumedCoefficients, vehicle: GhvVehicle | None = None):
        super().__init__(coeffs, vehicle)
        i_hat = coeffs.inertia_matrix
        if not np.all(np.linalg.eigvalsh(i_hat) > 0):
            raise ValueError("the assumed inertia matrix must be positive definite")
        self._i_hat = i_hat
        self._i_inv = np.linalg.inv(i_hat)
        self._rt = np.asarray(self.vehicle.thrust_point_ft, dtype=float)

    def xdot(self, x: np.ndarray, surfaces: np.ndarray, throttle: float,
             h_ft: float) -> np.ndarray:
        """ẋ = f̂(x) + ĝ(x) δ, shape (N, 9).

        Parameters
        ----------
        x : ndarray, shape (N, 9)
            Members [VT ft/s, φ, θ, ψ, β, α rad, p, q, r rad/s]; VT > 0.
        surfaces : ndarray, shape (4,)
            δ, rad.
        throttle : float
            δth.
        h_ft : float
            Altitude for ρ and g, ft.
        """
        c = self.coeffs
        v = self.vehicle
        m = self.mass
        # Work on contiguous rows (n, N): fewer strided reads for small N.
        vt, phi, theta, _, beta, alpha, p, q, r = np.ascontiguousarray(x.T)
        rho, g = self.condition(h_ft)
        qbar = (0.5 * rho) * vt * vt
        qs = qbar * self.S
        t = self.thrust(throttle, qbar)  # F_T = [t, 0, 0]
        sa, ca, sb, cb = np.sin(alpha), np.cos(alpha), np.sin(beta), np.cos(beta)
        sp, cp, st, ct = np.sin(phi), np.cos(phi), np.sin(theta), np.cos(theta)
        a2, b2 = alpha * alpha, beta * beta
        a3, b3 = a2 * alpha, b2 * beta
        side = qs * _poly(c.CY, beta)
        inv_mv = 1.0 / (m * vt)
        cpct = cp * ct
        out = np.empty((N_FLIGHT_STATES, x.shape[0]))
        # (1.30) with g1 of (1.34)
        out[VT] = (t * ca * cb + side * sb - qs * _poly(c.CD, alpha, a2)) / m + g * (
            -ca * cb * st + sb * sp * ct + sa * cb * cpct)
        # (1.31) Φ̇ = AΦ xr
        sq_cr = sp * q + cp * r
        out[PHI] = p + (st / ct) * sq_cr
        out[THETA] = cp * q - sp * r
        out[PSI] = sq_cr / ct
        # (1.32) with g2, g3 of (1.35)-(1.36) and the projections of
        # AssumedModel6Dof.force_terms (thrust along body x)
        out[BETA] = (side * cb + (m * g) * (ca * sb * st + cb * sp * ct - sa * sb * cpct)
                  - t * ca * sb) * inv_mv + sa * p - ca * r
        out[ALPHA] = ((-qs * _poly(c.CL, alpha) + (m * g) * (sa * st + ca * cpct) - t * sa)
                  * inv_mv / cb + q - (sb / cb) * (ca * p + sa * r))
        # (1.33), (1.40)-(1.42): ẋr = Î⁻¹(−ω×Îω + M_T + q̄S(Ĝ + H δ))
        ih = self._i_hat
        ix_p = ih[0, 0] * p + ih[0, 2] * r
        iy_q = ih[1, 1] * q
        iz_r = ih[2, 0] * p + ih[2, 2] * r
        hd = c.H @ surfaces  # (3,) ft
        half_v = 0.5 / vt
        m_l = qs * (v.b_ft * (_poly(c.Cl, beta, b2, b3) + (v.b_ft * c.Clp) * half_v * p) + hd[0]) \
            - (q * iz_r - r * iy_q)
        m_m = qs * (v.c_ft * (_poly(c.Cm, alpha, a2, a3) + (v.c_ft * c.Cmq) * half_v * q
                              + c.Cm_delta_bar) + hd[1]) - (r * ix_p - p * iz_r)
        m_n = qs * (v.b_ft * (_poly(c.Cn, beta, b2, b3) + (v.b_ft * c.Cnr) * half_v * r) + hd[2]) \
            - (p * iy_q - q * ix_p)
        # M_T = r_T × [t, 0, 0] = [0, z_T t, −y_T t]
        if self._rt[2] != 0.0:
            m_m = m_m + self._rt[2] * t
        if self._rt[1] != 0.0:
            m_n = m_n - self._rt[1] * t
        ii = self._i_inv
        out[P] = ii[0, 0] * m_l + ii[0, 2] * m_n
        out[Q] = ii[1, 1] * m_m
        out[R] = ii[2, 0] * m_l + ii[2, 2] * m_n
        return out.T
