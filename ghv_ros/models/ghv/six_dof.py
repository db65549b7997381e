"""GHV six-degree-of-freedom truth plant (dissertation section 1.4, eqs. (1.30)-(1.36)).

State x, shape (12,): ``[VT ft/s, φ, θ, ψ rad, β, α rad, p, q, r rad/s, north ft, east ft,
h ft]``, i.e. the dissertation's ``x = [VT, Φ, xa, xr]`` (eqs. (1.24)-(1.27)) with
``xa = [β, α]``, plus flat-Earth NED position (altitude h positive up).
Input u, shape (5,): ``[δf,r, δf,l, δt,r, δt,l rad, δth]`` (the four surfaces of eq. (1.29),
positive trailing edge down, then the throttle of eq. (1.28), 0..1; see ``vehicle.py``).

Equations
---------
With the body-axis non-aerodynamic force F = F_T + F_ext = (Fx, Fy, Fz) (thrust plus any
exogenous force at the c.g.), lift L and drag D in wind axes and the side force Y along body
y (eqs. (1.37)-(1.39); (1.32) projects Y with cos β, i.e. treats it as a body-axis force), the
wind-axis force components are

    Xw = −D + Y sinβ + Fx cosα cosβ + Fy sinβ + Fz sinα cosβ
    Yw = Y cosβ − Fx cosα sinβ + Fy cosβ − Fz sinα sinβ
    Zw = −L − Fx sinα + Fz cosα

and

    V̇T = Xw/m + g1                                                     (1.30)
    Φ̇  = [[1, tanθ sinφ, tanθ cosφ], [0, cosφ, −sinφ], [0, sinφ secθ, cosφ secθ]]·xr (1.31)
    β̇  = (Yw + m g2)/(m VT) + p sinα − r cosα                          (1.32)
    α̇  = (Zw + m g3)/(m VT cosβ) + q − tanβ (p cosα + r sinα)           (1.32)
    ẋr = I⁻¹ (M − ω × Iω),  M = q̄S[b Cl, c̄ Cm, b Cn] + M_T + M_ext       (1.33)

with g1, g2, g3 of eqs. (1.34)-(1.36), g = g0·(Re/(Re + h))², I of eq. (1.33) (with Ixz),
and ṅ, ė, ḣ from the body velocity VT·(cosα cosβ, sinβ, sinα cosβ) rotated to NED by the
3-2-1 Euler angles.

Deviations from the printed equations, both exact-kinematics corrections that vanish for the
dissertation's thrust along body x at β = 0: (1.30) keeps only FT cosα cosβ − D (here the
Y sinβ, Fy sinβ and Fz sinα cosβ projections are kept, needed for the exogenous forces of
E2/E4), and (1.32) prints "(FTx cosα − FTz sinα) sinβ" where the projection of F on the
wind y axis gives "(FTx cosα + FTz sinα) sinβ". The dissertation's AFRL model uses a
rotating spherical Earth; this plant uses a flat, non-rotating Earth with inverse-square
gravity (a 40 s run at Mach 6 covers 45 miles).

Disturbance signs: a +z (down) force adds Fz cosα/(m VT cosβ) to α̇ (the (1.32) term
"+FTz cosα"), i.e. it *raises* α; a −y force gives β̇ < 0. Section 3.7.3 says its +z pulse
was meant to make α "more negative"; that contradicts its own (1.32), which this plant
follows; apply −z to reproduce that intent.

Aerodynamics: the full Mach- and α-dependent winged-cone polynomials (``aero.py``), moments
transferred to the c.g.; no linearisation. Atmosphere: US76 (``atmosphere.py``).
Inlet unstart (section 3.7.1): while ``inlet_unstarted`` is true the thrust is zero and the
drag is multiplied by ``vehicle.unstart_drag_factor``. The flag and the exogenous force and
moment are held constant over an integration step (zero-order hold, like u).

Speed: the whole right-hand side and a fused RK4 loop are compiled with numba when it is
available (``_jit.py``); :meth:`Ghv6Dof.rk4_steps` is the fast path for the simulator,
:meth:`Ghv6Dof.derivatives` the plant interface of ``integrators.py``.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from ghv_ros.models._jit import njit
from ghv_ros.models.atmosphere import us76, us76_kernel
from ghv_ros.models.ghv.aero import N_SLOTS, N_WORK, GhvAero, aero_kernel
from ghv_ros.models.ghv.state import (ALPHA, BETA, EAST, H, NORTH, P, PHI, PSI, Q, R, STATE_NAMES,
                                      THETA, VT)
from ghv_ros.models.ghv.vehicle import EARTH_RADIUS_FT, G0_FPS2, GhvVehicle

INPUT_NAMES = ("delta_fr_rad", "delta_fl_rad", "delta_tr_rad", "delta_tl_rad", "throttle")

# Layout of the parameter vector passed to the kernels.
_P_MASS, _P_IXX, _P_IYY, _P_IZZ, _P_IXZ = 0, 1, 2, 3, 4
_P_S, _P_B, _P_C, _P_XCG, _P_COSG, _P_SING = 5, 6, 7, 8, 9, 10
_P_CT, _P_TMAX, _P_RTX, _P_RTY, _P_RTZ, _P_KD = 11, 12, 13, 14, 15, 16
_P_G0, _P_RE, _P_GEN = 17, 18, 19
N_PARAMS = 20

# Layout of the diagnostic vector filled by the kernel.
DIAG_NAMES = (
    "mach", "qbar_psf", "rho_slug_ft3", "a_fps", "g_fps2", "thrust_lbf",
    "CL", "CD", "CY", "Cl", "Cm", "Cn",
    "L_lbf", "D_lbf", "Y_lbf",
    "Fx_body_lbf", "Fy_body_lbf", "Fz_body_lbf",
    "L_body_lbf_ft", "M_body_lbf_ft", "N_body_lbf_ft",
    "MTx_lbf_ft", "MTy_lbf_ft", "MTz_lbf_ft",
)  # fmt: skip
N_DIAG = len(DIAG_NAMES)
N_BUF = 30 + N_SLOTS + N_WORK
"""Scratch size of :func:`ghv_rhs`."""


@njit
def ghv_rhs(coef, slot, p_alpha, p_mach, p_clbv, bounds, prm, x, u, f_ext, m_ext, unstarted,
            xdot, diag, buf):
    """Right-hand side of the GHV 6-DOF equations into ``xdot`` (12,); forces in ``diag``.

    ``prm`` is the parameter vector (see ``Ghv6Dof._params``), ``f_ext`` (3,) lbf and
    ``m_ext`` (3,) lbf·ft the exogenous body-axis force and moment at the c.g.,
    ``unstarted`` 1.0 when the inlet is unstarted, 0.0 otherwise; ``buf`` (N_BUF,) is
    scratch space (kept by the caller so the inner loop does not allocate).
    """
    vt = x[VT]
    phi = x[PHI]
    theta = x[THETA]
    psi = x[PSI]
    beta = x[BETA]
    alpha = x[ALPHA]
    p = x[P]
    q = x[Q]
    r = x[R]
    h = x[H]
    rho, _, _, a_snd = us76_kernel(h)
    mach = vt / a_snd
    qbar = 0.5 * rho * vt * vt
    out = buf[0:6]
    jac = buf[6:30].reshape((6, 4))
    aero_kernel(coef, slot, p_alpha, p_mach, p_clbv, bounds, mach, alpha, beta, p, q, r, vt,
                u[0], u[1], u[2], u[3], prm[_P_COSG], prm[_P_SING], prm[_P_XCG], False, prm[_P_GEN] > 0.5, out, jac,
                buf[30:30 + N_SLOTS], buf[30 + N_SLOTS:30 + N_SLOTS + N_WORK])
    qs = qbar * prm[_P_S]
    lift = qs * out[0]
    drag = qs * out[1]
    side = qs * out[2]
    thrust = 0.0
    if unstarted > 0.5:
        drag *= prm[_P_KD]
    else:
        th = min(max(u[4], 0.0), 1.0)
        thrust = min(th * prm[_P_CT] * qbar, prm[_P_TMAX])
    # Non-aerodynamic body force: thrust along body x plus the exogenous force.
    fx = thrust + f_ext[0]
    fy = f_ext[1]
    fz = f_ext[2]
    # Thrust moment M_T = r_T × F_T with F_T = (T, 0, 0).
    mtx = 0.0
    mty = prm[_P_RTZ] * thrust
    mtz = -prm[_P_RTY] * thrust
    sa = math.sin(alpha)
    ca = math.cos(alpha)
    sb = math.sin(beta)
    cb = math.cos(beta)
    sp = math.sin(phi)
    cp = math.cos(phi)
    st = math.sin(theta)
    ct = math.cos(theta)
    ss = math.sin(psi)
    cs = math.cos(psi)
    m = prm[_P_MASS]
    ratio = prm[_P_RE] / (prm[_P_RE] + h)
    g = prm[_P_G0] * ratio * ratio
    g1 = g * (-ca * cb * st + sb * sp * ct + sa * cb * cp * ct)  # (1.34)
    g2 = g * (ca * sb * st + cb * sp * ct - sa * sb * cp * ct)  # (1.35)
    g3 = g * (sa * st + ca * cp * ct)  # (1.36)
    xw = -drag + side * sb + fx * ca * cb + fy * sb + fz * sa * cb
    yw = side * cb - fx * ca * sb + fy * cb - fz * sa * sb
    zw = -lift - fx * sa + fz * ca
    xdot[VT] = xw / m + g1  # (1.30)
    tt = st / ct
    xdot[PHI] = p + tt * (sp * q + cp * r)  # (1.31)
    xdot[THETA] = cp * q - sp * r
    xdot[PSI] = (sp * q + cp * r) / ct
    xdot[BETA] = (yw / m + g2) / vt + p * sa - r * ca  # (1.32)
    xdot[ALPHA] = (zw / m + g3) / (vt * cb) + q - (sb / cb) * (p * ca + r * sa)
    # Moment equations (1.33): I ω̇ = M − ω × Iω.
    ixx = prm[_P_IXX]
    iyy = prm[_P_IYY]
    izz = prm[_P_IZZ]
    ixz = prm[_P_IXZ]
    mx = qs * prm[_P_B] * out[3] + mtx + m_ext[0]
    my = qs * prm[_P_C] * out[4] + mty + m_ext[1]
    mz = qs * prm[_P_B] * out[5] + mtz + m_ext[2]
    cx = -ixz * p * q + (izz - iyy) * q * r
    cy = (ixx - izz) * p * r + ixz * (p * p - r * r)
    cz = ixz * q * r + (iyy - ixx) * p * q
    rx = mx - cx
    ry = my - cy
    rz = mz - cz
    det = ixx * izz - ixz * ixz
    xdot[P] = (izz * rx + ixz * rz) / det
    xdot[Q] = ry / iyy
    xdot[R] = (ixz * rx + ixx * rz) / det
    # Navigation: body velocity rotated to NED (3-2-1 Euler angles), h = −down.
    ub = vt * ca * cb
    vb = vt * sb
    wb = vt * sa * cb
    xdot[NORTH] = (ct * cs * ub + (sp * st * cs - cp * ss) * vb + (cp * st * cs + sp * ss) * wb)
    xdot[EAST] = (ct * ss * ub + (sp * st * ss + cp * cs) * vb + (cp * st * ss - sp * cs) * wb)
    xdot[H] = st * ub - sp * ct * vb - cp * ct * wb
    # Diagnostics (cheap, filled every call).
    diag[0] = mach
    diag[1] = qbar
    diag[2] = rho
    diag[3] = a_snd
    diag[4] = g
    diag[5] = thrust
    for i in range(6):
        diag[6 + i] = out[i]
    diag[12] = lift
    diag[13] = drag
    diag[14] = side
    # Total body-axis force (aero + thrust + exogenous): aero = −D x_w − L z_w + Y y_b.
    diag[15] = -drag * ca * cb + lift * sa + fx
    diag[16] = -drag * sb + side + fy
    diag[17] = -drag * sa * cb - lift * ca + fz
    diag[18] = mx
    diag[19] = my
    diag[20] = mz
    diag[21] = mtx
    diag[22] = mty
    diag[23] = mtz


@njit
def rk4_step_into(coef, slot, p_alpha, p_mach, p_clbv, bounds, prm, x, u, f_ext, m_ext,
                  unstarted, dt, k1, k2, k3, k4, xt, diag, buf):
    """One classical RK4 step of :func:`ghv_rhs`, updating ``x`` (12,) in place; k1..k4, xt
    (12,), diag (N_DIAG,), buf (N_BUF,) are scratch."""
    n = 12
    ghv_rhs(coef, slot, p_alpha, p_mach, p_clbv, bounds, prm, x, u, f_ext, m_ext,
            unstarted, k1, diag, buf)
    for i in range(n):
        xt[i] = x[i] + 0.5 * dt * k1[i]
    ghv_rhs(coef, slot, p_alpha, p_mach, p_clbv, bounds, prm, xt, u, f_ext, m_ext,
            unstarted, k2, diag, buf)
    for i in range(n):
        xt[i] = x[i] + 0.5 * dt * k2[i]
    ghv_rhs(coef, slot, p_alpha, p_mach, p_clbv, bounds, prm, xt, u, f_ext, m_ext,
            unstarted, k3, diag, buf)
    for i in range(n):
        xt[i] = x[i] + dt * k3[i]
    ghv_rhs(coef, slot, p_alpha, p_mach, p_clbv, bounds, prm, xt, u, f_ext, m_ext,
            unstarted, k4, diag, buf)
    for i in range(n):
        x[i] = x[i] + (dt / 6.0) * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])


@njit
def ghv_rk4(coef, slot, p_alpha, p_mach, p_clbv, bounds, prm, x0, u, f_ext, m_ext,
            unstarted, dt, n_steps, x_out):
    """``n_steps`` classical RK4 steps of :func:`ghv_rhs` with u, f_ext, m_ext and the
    unstart flag held (zero-order hold); final state into ``x_out`` (12,)."""
    x = x0.copy()
    k1 = np.empty(12)
    k2 = np.empty(12)
    k3 = np.empty(12)
    k4 = np.empty(12)
    xt = np.empty(12)
    diag = np.empty(N_DIAG)
    buf = np.empty(N_BUF)
    for _ in range(n_steps):
        rk4_step_into(coef, slot, p_alpha, p_mach, p_clbv, bounds, prm, x, u, f_ext, m_ext,
                      unstarted, dt, k1, k2, k3, k4, xt, diag, buf)
    for i in range(12):
        x_out[i] = x[i]


# The generated ``paper`` code does not read the term arrays; these constants stand in for
# them so the fast kernel below has fewer arguments (each array argument costs about 0.1 µs
# of call overhead from Python, comparable with one RK4 step).
_NO_COEF = np.zeros(1)
_NO_INT = np.zeros(1, dtype=np.int64)
_NO_BOUNDS = np.zeros(9, dtype=np.int64)


@njit
def ghv_rk4_generated(prm, x0, u, exo, unstarted, dt, n_steps, x_out):
    """:func:`ghv_rk4` for the generated ``paper`` aerodynamics (``prm[_P_GEN] = 1``);
    ``exo`` (6,) = [exogenous force (lbf), exogenous moment (lbf·ft)]."""
    ghv_rk4(_NO_COEF, _NO_INT, _NO_INT, _NO_INT, _NO_INT, _NO_BOUNDS, prm, x0, u, exo[0:3],
            exo[3:6], unstarted, dt, n_steps, x_out)


class ForcesAndMoments(NamedTuple):
    """Forces and moments at one state (see ``DIAG_NAMES`` for units)."""

    mach: float
    qbar_psf: float
    thrust_lbf: float
    coefficients: np.ndarray
    """[CL, CD, CY, Cl, Cm, Cn], moments about the c.g."""
    lift_drag_side_lbf: np.ndarray
    """[L, D, Y], lbf (L, D wind axes; Y body y)."""
    force_body_lbf: np.ndarray
    """Total body-axis force (aero + thrust + exogenous, no gravity), lbf."""
    moment_body_lbf_ft: np.ndarray
    """Total body-axis moment about the c.g. (aero + thrust + exogenous), lbf·ft."""
    thrust_moment_lbf_ft: np.ndarray
    """M_T, lbf·ft."""
    diag: np.ndarray
    """Everything above in the order of ``DIAG_NAMES``."""


class Ghv6Dof:
    """GHV 6-DOF truth plant with the interface of ``ghv_ros.models.integrators``.

    Parameters
    ----------
    vehicle : GhvVehicle, optional
        Mass, inertia, c.g., engine and ruddervator geometry (default ``GhvVehicle()``).
    aero_variant : str
        Database variant, default ``"paper"``.

    The vehicle constants are copied into the compiled parameter vector at construction:
    build a new plant to change them. Outside the US76 altitude range the right-hand side
    is NaN (a diverged run), not an exception.

    Attributes
    ----------
    force_ext_lbf : ndarray, shape (3,)
        Exogenous body-axis force at the c.g., lbf (added to ``disturbance(t)``).
    moment_ext_lbf_ft : ndarray, shape (3,)
        Exogenous body-axis moment, lbf·ft.
    disturbance : callable or None
        ``disturbance(t) -> (force (3,), moment (3,))`` evaluated at the derivative time
        (e.g. ``ghv_ros.models.disturbances.DisturbanceSchedule``).
    inlet_unstarted : bool
        Thrust removed and drag raised while True.
    unstart_model : InletUnstartModel or None
        If set, :meth:`rk4_steps` updates ``inlet_unstarted`` from it with the state
        reached at the end of each call (the hysteresis of section 3.7.1 at the call
        rate); :meth:`derivatives` never changes the flag.
    """

    state_names = STATE_NAMES
    input_names = INPUT_NAMES

    def __init__(self, vehicle: GhvVehicle | None = None, aero_variant: str = "paper"):
        self.vehicle = GhvVehicle() if vehicle is None else vehicle
        self.aero = GhvAero(aero_variant, self.vehicle.ruddervator_dihedral_deg,
                            self.vehicle.x_cg_ft)
        self._exo = np.zeros(6)  # [force_ext_lbf, moment_ext_lbf_ft], one array for speed
        self._exo_tmp = np.zeros(6)
        self.disturbance = None
        self.inlet_unstarted = False
        self.unstart_model = None
        self._prm = self._params()
        t = self.aero.tables
        self._tables = (t.coef, t.slot, t.p_alpha, t.p_mach, t.p_clbv, t.bounds)
        self._diag = np.empty(N_DIAG)
        self._buf = np.empty(N_BUF)

    @property
    def force_ext_lbf(self) -> np.ndarray:
        """Exogenous body-axis force at the c.g., lbf, shape (3,) (a view; assignable)."""
        return self._exo[0:3]

    @force_ext_lbf.setter
    def force_ext_lbf(self, value) -> None:
        self._exo[0:3] = np.asarray(value, dtype=float).reshape(3)

    @property
    def moment_ext_lbf_ft(self) -> np.ndarray:
        """Exogenous body-axis moment, lbf·ft, shape (3,) (a view; assignable)."""
        return self._exo[3:6]

    @moment_ext_lbf_ft.setter
    def moment_ext_lbf_ft(self, value) -> None:
        self._exo[3:6] = np.asarray(value, dtype=float).reshape(3)

    def _params(self) -> np.ndarray:
        v = self.vehicle
        prm = np.empty(N_PARAMS)
        prm[_P_MASS] = v.mass_slug
        prm[_P_IXX], prm[_P_IYY], prm[_P_IZZ], prm[_P_IXZ] = v.Ixx, v.Iyy, v.Izz, v.Ixz
        prm[_P_S], prm[_P_B], prm[_P_C] = v.S_ft2, v.b_ft, v.c_ft
        prm[_P_XCG] = v.x_cg_ft
        prm[_P_COSG], prm[_P_SING] = self.aero.cos_g, self.aero.sin_g
        prm[_P_CT], prm[_P_TMAX] = v.ct_max_ft2, v.thrust_max_lbf
        prm[_P_RTX], prm[_P_RTY], prm[_P_RTZ] = v.thrust_point_ft
        prm[_P_KD] = v.unstart_drag_factor
        prm[_P_G0], prm[_P_RE] = G0_FPS2, EARTH_RADIUS_FT
        prm[_P_GEN] = 1.0 if self.aero.use_generated else 0.0
        return prm

    def _exogenous(self, t: float, force_ext=None, moment_ext=None):
        f = self.force_ext_lbf if force_ext is None else force_ext
        mo = self.moment_ext_lbf_ft if moment_ext is None else moment_ext
        if self.disturbance is not None:
            df, dm = self.disturbance(t)
            f = np.add(f, df)
            mo = np.add(mo, dm)
        f = np.ascontiguousarray(f, dtype=float).reshape(3)
        mo = np.ascontiguousarray(mo, dtype=float).reshape(3)
        return f, mo

    def defining_arrays(self, t: float = 0.0) -> tuple[np.ndarray, ...]:
        """The arrays that decide ẋ = f(t, x, u) at time t (s): the parameter vector, the aero
        tables, the exogenous force (lbf) and moment (lbf·ft) at t, and the unstart flag (1.0 /
        0.0). Two models with equal arrays have the same right-hand side at t (the trim store
        keys its entries by them, ``trim_cache.key``)."""
        force, moment = self._exogenous(t)
        return (self._prm, *self._tables, force, moment, np.array([1.0 if self.inlet_unstarted else 0.0]))

    @staticmethod
    def _check(x, u):
        if not (type(x) is np.ndarray and x.dtype == np.float64 and x.flags.c_contiguous):
            x = np.ascontiguousarray(x, dtype=float)
        if not (type(u) is np.ndarray and u.dtype == np.float64 and u.flags.c_contiguous):
            u = np.ascontiguousarray(u, dtype=float)
        if x.shape != (12,):
            raise ValueError(f"x must have shape (12,), got {x.shape}")
        if u.shape != (5,):
            raise ValueError(f"u must have shape (5,), got {u.shape}")
        return x, u

    def derivatives(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """State derivative ẋ = f(t, x, u), shape (12,) (plant interface).

        Uses ``force_ext_lbf``, ``moment_ext_lbf_ft``, ``disturbance(t)`` and
        ``inlet_unstarted``.
        """
        x, u = self._check(x, u)
        f, mo = self._exogenous(t)
        xdot = np.empty(12)
        ghv_rhs(*self._tables, self._prm, x, u, f, mo, 1.0 if self.inlet_unstarted else 0.0,
                xdot, self._diag, self._buf)
        return xdot

    def forces_and_moments(self, x: np.ndarray, u: np.ndarray, force_ext=None,
                           moment_ext=None, unstarted: bool | None = None,
                           t: float = 0.0) -> ForcesAndMoments:
        """Aerodynamic, thrust and exogenous forces and moments at state x, input u.

        ``force_ext``/``moment_ext`` (body axes, lbf, lbf·ft) and ``unstarted`` default to
        the plant's attributes; ``t`` is only used for ``disturbance(t)``.
        """
        x, u = self._check(x, u)
        f, mo = self._exogenous(t, force_ext, moment_ext)
        uns = self.inlet_unstarted if unstarted is None else unstarted
        xdot = np.empty(12)
        diag = np.empty(N_DIAG)
        ghv_rhs(*self._tables, self._prm, x, u, f, mo, 1.0 if uns else 0.0, xdot, diag,
                self._buf)
        return ForcesAndMoments(
            mach=float(diag[0]), qbar_psf=float(diag[1]), thrust_lbf=float(diag[5]),
            coefficients=diag[6:12].copy(), lift_drag_side_lbf=diag[12:15].copy(),
            force_body_lbf=diag[15:18].copy(), moment_body_lbf_ft=diag[18:21].copy(),
            thrust_moment_lbf_ft=diag[21:24].copy(), diag=diag)

    def rk4_steps(self, t: float, x: np.ndarray, u: np.ndarray, dt: float,
                  n_steps: int = 1) -> np.ndarray:
        """Advance ``n_steps`` RK4 steps of size ``dt`` (s) from (t, x) with u held.

        Exogenous inputs and the unstart flag are held over the whole call; the
        disturbance is evaluated at the middle of the interval (exact when its pulse
        edges fall on call boundaries). Same result as ``rk4_step`` of
        ``integrators.py`` repeated, in one compiled call. The fast path: about 1.5 µs
        per step inside a call plus about 2-3 µs of Python call overhead per call (see
        ``benchmarks/bench_ghv_plant.py``), so call it with several steps when possible.
        """
        if not (dt > 0.0):
            raise ValueError(f"dt = {dt!r} must be > 0 s")
        if n_steps < 1:
            raise ValueError(f"n_steps = {n_steps!r} must be >= 1")
        x, u = self._check(x, u)
        x_out = np.empty(12)
        uns = 1.0 if self.inlet_unstarted else 0.0
        if self.disturbance is None:
            exo = self._exo
        else:
            df, dm = self.disturbance(t + 0.5 * dt * n_steps)
            exo = self._exo_tmp
            exo[0:3] = df
            exo[3:6] = dm
            exo += self._exo
        if self.aero.use_generated:
            ghv_rk4_generated(self._prm, x, u, exo, uns, float(dt), int(n_steps), x_out)
        else:
            ghv_rk4(*self._tables, self._prm, x, u, exo[0:3], exo[3:6], uns, float(dt),
                    int(n_steps), x_out)
        if self.unstart_model is not None:
            self.update_unstart(x_out)
        return x_out

    def update_unstart(self, x: np.ndarray) -> bool:
        """Advance ``unstart_model`` with state x (Mach from US76 at h) and set the flag."""
        mach = x[VT] / us76(float(x[H])).a
        self.inlet_unstarted = self.unstart_model.update(mach, float(x[ALPHA]), float(x[BETA]))
        return self.inlet_unstarted
