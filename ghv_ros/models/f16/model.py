"""Stevens & Lewis F-16 six-degree-of-freedom model (textbook subroutine ``F``, Appendix A).

Flat, non-rotating earth; body axes x forward, y right, z down; 3-2-1 Euler angles; altitude
positive up. 13 states and 4 inputs::

    x = [VT ft/s, alpha rad, beta rad, phi rad, theta rad, psi rad,
         P rad/s, Q rad/s, R rad/s, north ft, east ft, h ft, pow percent]
    u = [throttle (0..1), elevator rad, aileron rad, rudder rad]

**Units of the surfaces.** The textbook takes the surface deflections in degrees. This class
takes them in radians (the project convention) and converts with the exact 180/pi before the
table lookups; ``controls_from_deg`` converts a book-style control vector. Angle of attack and
sideslip are converted to degrees with the book's 57.29578, as the textbook code does.

The inputs are *not* saturated here: the textbook model has no limits (its published pull-up
trim uses throttle 1.023). Limits and surface dynamics are in ``actuators.F16Actuators``.

Equations (Stevens & Lewis, Section 3.5 / Appendix A; coefficient build-up of
``aero_tables.json``):

* force equations in body axes with u, v, w from VT, alpha, beta, then
  ``VTdot = (u udot + v vdot + w wdot)/VT``, ``alphadot = (u wdot - w udot)/(u^2 + w^2)``,
  ``betadot = (VT vdot - v VTdot) cos(beta)/(u^2 + w^2)``;
* Euler-angle kinematics;
* moment equations with the constants c1..c9 and engine angular momentum hx::

      Pdot = (c1 R + c2 P) Q + c3 L + c4 (N + hx Q)
      Qdot = (c5 P - c7 hx) R + c6 (R^2 - P^2) + c7 M
      Rdot = (c8 P - c2 R) Q + c4 L + c9 (N + hx Q)

* navigation equations (north, east, altitude rates) and the engine power lag.

By default c1..c9 are the published rounded set (``vehicle.json``), which is what reproduces
Table 3.5-2 to 1e-6; ``moment_constants="exact"`` computes them from the inertias instead.

Speed: the derivative is one scalar function of Python floats (no numpy inside), built as a
closure over precomputed table cells; ``step_rk4_seq`` is a written-out RK4 on it. With
``backend="numba"`` the same function is compiled (see ``benchmarks/bench_f16.py``).
"""

from __future__ import annotations

import math

import numpy as np

from ghv_ros.models.f16.state import H, POW, STATE_NAMES, VT

from .._jit import NUMBA_AVAILABLE
from .atmosphere import Atmosphere
from .engine import Engine
from .tables import AeroTables, bilinear_cells, linear_cells, load_json

INPUT_NAMES = ("throttle", "elevator_rad", "aileron_rad", "rudder_rad")

RAD2DEG_BOOK = 57.29578  # the textbook's conversion for alpha and beta
DEG2RAD = math.pi / 180.0
RAD2DEG = 180.0 / math.pi

XCG_RANGE = (0.0, 1.0)
BACKENDS = ("python", "numba", "auto")

# Compiled (numba) functions per set of closure constants: built once per process and
# configuration, however many models are built; compiled once per configuration and source
# version and then loaded from numba's disk cache (``_cached_closure``).
_NUMBA_CACHE: dict = {}


def _cached_closure(func, role: str, key: tuple):
    """``numba.njit(cache=True)`` of the closure ``func``, with the same cache key in every process.

    numba keys a cached closure on a hash of its cells' contents. The cells of ``core`` and
    ``rk4`` hold the compiled ``f``, whose pickled form carries the dispatcher's id, random per
    process, so every process would miss the disk cache and compile the three functions again
    (about 10 s). An id derived from ``role`` and the model's constants ``key`` makes the hash
    the same in every process (numba 0.68's ``Dispatcher._set_uuid``); where that does not
    exist, the functions are compiled in each process, with the same results.
    """
    import hashlib

    import numba

    disp = numba.njit(cache=True)(func)
    try:
        disp._set_uuid(f"ghv_ros.f16.{role}.{hashlib.sha256(repr(key).encode()).hexdigest()[:20]}")
    except (AttributeError, AssertionError):  # another numba: per-process compilation
        pass
    return disp


def _floats(v) -> tuple:
    """A tuple of Python floats from an array or sequence (the core works on floats)."""
    return tuple(v.tolist()) if isinstance(v, np.ndarray) else tuple(float(a) for a in v)


def moment_constants_from_inertia(Jxx: float, Jyy: float, Jzz: float, Jxz: float) -> tuple:
    """Textbook constants c1..c9 of the moment equations from the inertias (slug ft^2).

    ``Gamma = Jxx Jzz - Jxz^2``; c1 = ((Jyy - Jzz) Jzz - Jxz^2)/Gamma, c2 = (Jxx - Jyy + Jzz)
    Jxz/Gamma, c3 = Jzz/Gamma, c4 = Jxz/Gamma, c5 = (Jzz - Jxx)/Jyy, c6 = Jxz/Jyy,
    c7 = 1/Jyy, c8 = (Jxx (Jxx - Jyy) + Jxz^2)/Gamma, c9 = Jxx/Gamma (Stevens & Lewis eq. 1.8-17,
    the form quoted in ``vehicle.json``).
    """
    for name, v in (("Jxx", Jxx), ("Jyy", Jyy), ("Jzz", Jzz)):
        if not v > 0.0:
            raise ValueError(f"{name} must be > 0 slug ft^2, got {v}")
    gam = Jxx * Jzz - Jxz * Jxz
    if not gam > 0.0:
        raise ValueError(f"Jxx*Jzz - Jxz^2 must be > 0, got {gam} (Jxz = {Jxz})")
    return (
        ((Jyy - Jzz) * Jzz - Jxz * Jxz) / gam,
        (Jxx - Jyy + Jzz) * Jxz / gam,
        Jzz / gam,
        Jxz / gam,
        (Jzz - Jxx) / Jyy,
        Jxz / Jyy,
        1.0 / Jyy,
        (Jxx * (Jxx - Jyy) + Jxz * Jxz) / gam,
        Jxx / gam,
    )


def controls_from_deg(throttle: float, elevator_deg: float, aileron_deg: float,
                      rudder_deg: float) -> np.ndarray:
    """Model input vector (radians) from a textbook control vector (degrees)."""
    return np.array([throttle, elevator_deg * DEG2RAD, aileron_deg * DEG2RAD, rudder_deg * DEG2RAD])


class F16Model:
    """Stevens & Lewis F-16 plant with the shared integrator interface.

    Parameters
    ----------
    xcg : float
        Centre-of-gravity position, fraction of the mean aerodynamic chord (0 < xcg < 1);
        the data refer to ``xcgr = 0.35``.
    moment_constants : {"published", "exact"}
        ``"published"``: the rounded c1..c9 of the textbook (default, reproduces the
        published check cases); ``"exact"``: computed from Jxx, Jyy, Jzz, Jxz.
    backend : {"python", "numba", "auto"}
        ``"python"`` (default): the derivative is plain Python float arithmetic (numpy and
        scipy only). ``"numba"``: the very same function compiled with numba (optional
        dependency, tested with 0.68.1; compiled at the first construction per
        configuration, about 12 s, and loaded from numba's disk cache after that, about 1 s
        per process), about 18x faster per RK4 step. ``"auto"``: numba when
        available and not disabled by ``GHV_ROS_NO_NUMBA`` (see ``ghv_ros.models._jit``).

    Attributes
    ----------
    state_names, input_names : tuple of str
        Names with units of ``x`` (13) and ``u`` (4), in order.
    mass_slug, weight_lbf, g_fps2, S_ft2, b_ft, cbar_ft, xcgr, hx : float
        Vehicle constants from ``vehicle.json``.
    inertia : dict
        Jxx, Jyy, Jzz, Jxz in slug ft^2.
    c : tuple of 9 floats
        The moment-equation constants in use.
    """

    state_names = STATE_NAMES
    input_names = INPUT_NAMES

    def __init__(self, xcg: float = 0.35, moment_constants: str = "published",
                 backend: str = "python"):
        xcg = float(xcg)
        if not XCG_RANGE[0] < xcg < XCG_RANGE[1]:
            raise ValueError(f"xcg must be in ({XCG_RANGE[0]}, {XCG_RANGE[1]}) (fraction of cbar), got {xcg}")
        if moment_constants not in ("published", "exact"):
            raise ValueError(
                f"moment_constants must be 'published' or 'exact', got {moment_constants!r}"
            )
        if backend not in BACKENDS:
            raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")
        if backend == "auto":
            backend = "numba" if NUMBA_AVAILABLE else "python"
        veh = load_json("vehicle.json")
        self.xcg = xcg
        self.S_ft2 = float(veh["geometry"]["S_ft2"]["value"])
        self.b_ft = float(veh["geometry"]["b_ft"]["value"])
        self.cbar_ft = float(veh["geometry"]["cbar_ft"]["value"])
        self.rm = float(veh["mass"]["rm_per_slug"]["value"])
        self.mass_slug = 1.0 / self.rm
        self.g_fps2 = float(veh["mass"]["g_ft_per_s2"]["value"])
        self.weight_lbf = self.g_fps2 * self.mass_slug
        self.xcgr = float(veh["center_of_gravity"]["xcgr"]["value"])
        self.hx = float(veh["engine_angular_momentum"]["hx_slug_ft2_per_s"]["value"])
        inr = veh["inertia_slug_ft2"]
        self.inertia = {k: float(inr[k]) for k in ("Jxx", "Jyy", "Jzz", "Jxz")}
        if moment_constants == "published":
            pc = veh["moment_equation_constants"]["published_rounded"]
            self.c = tuple(float(pc[f"c{i}"]) for i in range(1, 10))
        else:
            self.c = moment_constants_from_inertia(**self.inertia)
        self.moment_constants = moment_constants
        self.tables = AeroTables()
        self.atmosphere = Atmosphere()
        self.engine = Engine()
        self.backend = backend
        self._core, self._rk4 = self._build_backend(backend)

    # ------------------------------------------------------------------ public API
    def derivatives(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """State derivative, shape (13,), for state ``x`` (13,) and input ``u`` (4,), radians.

        ``t`` is unused (the model is time invariant); it is part of the shared interface.
        """
        return np.array(self._core(_floats(x), _floats(u))[:13])

    def derivatives_seq(self, x, u) -> tuple:
        """Same as ``derivatives`` on sequences of floats, returns a 13-tuple (no numpy)."""
        if self.backend == "numba":  # numba specialises on element types: pass floats only
            return self._core(_floats(x), _floats(u))[:13]
        return self._core(tuple(x), tuple(u))[:13]

    def aero_coefficients(self, x, u) -> tuple:
        """Total body-axis coefficients ``(CXT, CYT, CZT, CLT, CMT, CNT)`` about the c.g.

        Moments include the c.g. shift; rates enter through the damping derivatives; ``u``
        in radians. Non-dimensional. ``CLT`` is the rolling-moment coefficient.
        """
        return self._core(_floats(x), _floats(u))[13:]

    def thrust_lbf(self, x) -> float:
        """Engine thrust (lbf) at state ``x`` (uses VT, h and the power state)."""
        mach, _ = self.atmosphere.adc(float(x[VT]), float(x[H]))
        return self.engine.thrust(float(x[POW]), float(x[H]), mach)

    def step_rk4(self, x: np.ndarray, u: np.ndarray, dt: float) -> np.ndarray:
        """One RK4 step of ``dt`` s with ``u`` held; the arithmetic of
        ``integrators.rk4_step`` done on scalars for speed. Returns the new state (13,)."""
        return np.array(self._rk4(_floats(x), _floats(u), float(dt)))

    def step_rk4_seq(self, x: tuple, u: tuple, dt: float) -> tuple:
        """``step_rk4`` on tuples of floats, returning a 13-tuple (fastest path)."""
        return self._rk4(x, u, dt)

    # ------------------------------------------------------------------ the core
    def _build_f(self):
        """Build the scalar derivative function as a closure over local constants.

        Why it looks like this: it is the inner loop of every simulation. All aerodynamic
        tables share the alpha axis, so each axis index is computed once per call; tables on
        the same pair of axes are evaluated from one precomputed cell tuple
        (``tables.bilinear_cells``); everything is Python-float arithmetic with ``math``.
        """
        T = self.tables
        a_ax, e_ax, ab_ax, b_ax = T.alpha_axis, T.el_axis, T.abs_beta_axis, T.beta_axis
        a0, ainv, akmax = a_ax.x0, a_ax.inv_dx, a_ax.kmax
        e0, einv, ekmax = e_ax.x0, e_ax.inv_dx, e_ax.kmax
        ab0, abinv, abkmax = ab_ax.x0, ab_ax.inv_dx, ab_ax.kmax
        b0, binv, bkmax = b_ax.x0, b_ax.inv_dx, b_ax.kmax
        na = a_ax.n - 1  # cells per row of the alpha-column tables
        # (elevator, alpha): CX, CM
        CELL_EA = tuple(bilinear_cells(T.cx_table, T.cm_table))
        # (|beta|, alpha): CL, CN
        CELL_BA = tuple(bilinear_cells(T.cl_table, T.cn_table))
        # (beta, alpha): DLDA, DLDR, DNDA, DNDR
        CELL_SA = tuple(bilinear_cells(T.dlda, T.dldr, T.dnda, T.dndr))
        # alpha: CZ_alpha and the nine damping derivatives
        CELL_A = tuple(linear_cells(T.cz_alpha, *T.damp_tables))
        cyb, cya, cyr = T.cy_beta, T.cy_ail, T.cy_rdr

        A = self.atmosphere
        rho0, lapse, T0, Tst, htrop, rexp, gR = (A.rho0, A.tfac_lapse, A.T0, A.T_strat,
                                                  A.h_trop, A.rho_exp, A.gamma_R)
        E = self.engine
        tbrk, tlo, thi, toff = E.break_throttle, E.slope_low, E.slope_high, E.offset_high
        m_ax, h_ax = E.idle.row_axis, E.idle.col_axis
        m0, minv, mkmax = m_ax.x0, m_ax.inv_dx, m_ax.kmax
        h0, hinv, hkmax = h_ax.x0, h_ax.inv_dx, h_ax.kmax
        nh = h_ax.n - 1
        # (mach, altitude): idle, military, maximum thrust
        CELL_MH = tuple(bilinear_cells(E.idle, E.military, E.maximum))

        S, B, CBAR = self.S_ft2, self.b_ft, self.cbar_ft
        RM, GD, HX = self.rm, self.g_fps2, self.hx
        dxcg = self.xcgr - self.xcg
        dxcg_cb = dxcg * CBAR / B
        C1, C2, C3, C4, C5, C6, C7, C8, C9 = self.c
        C7HX = C7 * HX
        R2D = RAD2DEG
        R2DB = RAD2DEG_BOOK
        cya_r = cya * R2D
        cyr_r = cyr * R2D
        ail_r = R2D / 20.0   # dail = ail_deg/20
        rdr_r = R2D / 30.0   # drdr = rdr_deg/30
        sin, cos, sqrt = math.sin, math.cos, math.sqrt
        hrho0 = 0.5 * rho0

        def f(vt, alpha, beta, phi, theta, psi, p, q, r, alt, pw, thtl, el, ail, rdr):
            """(13 state derivatives, CXT, CYT, CZT, CLT, CMT, CNT) as one tuple of 19 floats.

            North and east do not enter the equations, so they are not arguments.
            """
            el_d = el * R2D

            # --- air data (ADC)
            tfac = 1.0 - lapse * alt
            temp = T0 * tfac if alt < htrop else Tst
            qbar = hrho0 * tfac ** rexp * vt * vt
            mach = vt / sqrt(gR * temp)

            # --- engine: TGEAR, PDOT, THRUST
            cpow = tlo * thtl if thtl <= tbrk else thi * thtl + toff
            if cpow >= 50.0:
                if pw >= 50.0:
                    powdot = 5.0 * (cpow - pw)
                else:
                    dp = 60.0 - pw
                    powdot = (1.0 if dp <= 25.0 else (0.1 if dp >= 50.0 else 1.9 - 0.036 * dp)) * dp
            elif pw >= 50.0:
                powdot = 5.0 * (40.0 - pw)
            else:
                dp = cpow - pw  # rtau(dp) of the textbook, written out
                powdot = (1.0 if dp <= 25.0 else (0.1 if dp >= 50.0 else 1.9 - 0.036 * dp)) * dp
            s = (mach - m0) * minv
            i = int(s)
            i = 0 if i < 0 else (mkmax if i > mkmax else i)
            fi = s - i
            s = (alt - h0) * hinv
            j = int(s)
            j = 0 if j < 0 else (hkmax if j > hkmax else j)
            fj = s - j
            (ia, ib, ic, id_, ma, mb, mc, md, xa, xb, xc, xd) = CELL_MH[i * nh + j]
            tmil = ma + fi * mb + fj * (mc + fi * md)
            if pw < 50.0:
                tidl = ia + fi * ib + fj * (ic + fi * id_)
                thrust = tidl + (tmil - tidl) * pw * 0.02
            else:
                tmax = xa + fi * xb + fj * (xc + fi * xd)
                thrust = tmil + (tmax - tmil) * (pw - 50.0) * 0.02

            # --- aerodynamic coefficients (table inputs in degrees)
            beta_d = beta * R2DB
            s = (alpha * R2DB - a0) * ainv
            ka = int(s)
            ka = 0 if ka < 0 else (akmax if ka > akmax else ka)
            fa = s - ka
            s = (el_d - e0) * einv
            k = int(s)
            k = 0 if k < 0 else (ekmax if k > ekmax else k)
            f = s - k
            (xa, xb, xc, xd, ma, mb, mc, md) = CELL_EA[k * na + ka]
            cxt = xa + f * xb + fa * (xc + f * xd)
            cm = ma + f * mb + fa * (mc + f * md)
            # CL and CN are tabulated against |beta| and are odd in beta
            babs = -beta_d if beta_d < 0.0 else beta_d
            s = (babs - ab0) * abinv
            k = int(s)
            k = 0 if k < 0 else (abkmax if k > abkmax else k)
            f = s - k
            (la, lb, lc, ld, na_, nb, nc, nd) = CELL_BA[k * na + ka]
            cl = la + f * lb + fa * (lc + f * ld)
            cn = na_ + f * nb + fa * (nc + f * nd)
            if beta_d < 0.0:
                cl = -cl
                cn = -cn
            s = (beta_d - b0) * binv
            k = int(s)
            k = 0 if k < 0 else (bkmax if k > bkmax else k)
            f = s - k
            (a1, b1, c1_, d1, a2, b2, c2_, d2, a3, b3, c3_, d3, a4, b4, c4_, d4) = CELL_SA[k * na + ka]
            dlda = a1 + f * b1 + fa * (c1_ + f * d1)
            dldr = a2 + f * b2 + fa * (c2_ + f * d2)
            dnda = a3 + f * b3 + fa * (c3_ + f * d3)
            dndr = a4 + f * b4 + fa * (c4_ + f * d4)
            (cz0, czs, xq0, xqs, yr0, yrs, yp0, yps, zq0, zqs, lr0, lrs, lp0, lps,
             mq0, mqs, nr0, nrs, np0, nps) = CELL_A[ka]
            bb = beta_d / 57.3
            czt = (cz0 + fa * czs) * (1.0 - bb * bb) - 0.19 * el_d / 25.0
            cyt = cyb * beta_d + cya_r * ail + cyr_r * rdr
            dail = ail * ail_r
            drdr = rdr * rdr_r

            # rate damping: CXq CYr CYp CZq Clr Clp Cmq Cnr Cnp
            hv = 0.5 / vt
            cq = CBAR * q * hv
            b2v = B * hv
            cxt += cq * (xq0 + fa * xqs)
            cyt += b2v * ((yr0 + fa * yrs) * r + (yp0 + fa * yps) * p)
            czt += cq * (zq0 + fa * zqs)
            clt = (cl + dlda * dail + dldr * drdr
                   + b2v * ((lr0 + fa * lrs) * r + (lp0 + fa * lps) * p))
            cmt = cm + cq * (mq0 + fa * mqs) + czt * dxcg
            cnt = (cn + dnda * dail + dndr * drdr
                   + b2v * ((nr0 + fa * nrs) * r + (np0 + fa * nps) * p)
                   - cyt * dxcg_cb)

            # --- force equations (body axes)
            cbta = cos(beta)
            U = vt * cos(alpha) * cbta
            V = vt * sin(beta)
            W = vt * sin(alpha) * cbta
            sth = sin(theta)
            cth = cos(theta)
            sph = sin(phi)
            cph = cos(phi)
            sps = sin(psi)
            cps = cos(psi)
            qs = qbar * S
            qsb = qs * B
            rmqs = RM * qs
            gcth = GD * cth
            qsph = q * sph
            udot = r * V - q * W - GD * sth + RM * (qs * cxt + thrust)
            vdot = p * W - r * U + gcth * sph + rmqs * cyt
            wdot = q * U - p * V + gcth * cph + rmqs * czt
            dum = U * U + W * W
            vtdot = (U * udot + V * vdot + W * wdot) / vt
            alphadot = (U * wdot - W * udot) / dum
            betadot = (vt * vdot - V * vtdot) * cbta / dum

            # --- moment equations
            roll = qsb * clt
            yawq = qsb * cnt + q * HX
            pdot = (C1 * r + C2 * p) * q + C3 * roll + C4 * yawq
            qdot = (C5 * p - C7HX) * r + C6 * (r * r - p * p) + C7 * qs * CBAR * cmt
            rdot = (C8 * p - C2 * r) * q + C4 * roll + C9 * yawq

            # --- kinematics (3-2-1 Euler angles) and navigation (north, east, altitude)
            t1 = sph * cps
            t2 = cph * sth
            t3 = sph * sps
            ucth = U * cth
            qr_ = qsph + r * cph
            return (vtdot, alphadot, betadot,
                    p + (sth / cth) * qr_, q * cph - r * sph, qr_ / cth,
                    pdot, qdot, rdot,
                    ucth * cps + V * (t1 * sth - cph * sps) + W * (t2 * cps + t3),
                    ucth * sps + V * (t3 * sth + cph * cps) + W * (t2 * sps - t1),
                    U * sth - (V * sph + W * cph) * cth,
                    powdot, cxt, cyt, czt, clt, cmt, cnt)

        return f

    def _build_backend(self, backend: str):
        """Derivative and RK4 functions for ``backend`` ("python" or "numba")."""
        f = self._build_f()
        if backend == "numba":
            if not NUMBA_AVAILABLE:
                raise ValueError("backend='numba' needs the numba package (pip install "
                                 "numba==0.68.1) and GHV_ROS_NO_NUMBA unset")
            key = (self.xcg, self.c, self.hx, self.rm, self.g_fps2, self.xcgr)
            if key not in _NUMBA_CACHE:
                fj = _cached_closure(f, "f", key)
                core = _cached_closure(_make_core(fj), "core", key)
                rk4 = _cached_closure(_make_rk4(fj), "rk4", key)
                # compile now for the argument types used later (tuples of floats)
                x0 = (500.0, 0.1, 0.0, 0.0, 0.1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 50.0)
                u0 = (0.5, 0.0, 0.0, 0.0)
                core(x0, u0)
                rk4(x0, u0, 1e-3)
                _NUMBA_CACHE[key] = (core, rk4)
            return _NUMBA_CACHE[key]
        return _make_core(f), _make_rk4(f)


def _make_core(f):
    """``core(x, u)``: the 19-tuple of ``f`` from a 13-state and a 4-input sequence."""

    def core(x, u):
        vt, alpha, beta, phi, theta, psi, p, q, r, _n, _e, alt, pw = x
        thtl, el, ail, rdr = u
        return f(vt, alpha, beta, phi, theta, psi, p, q, r, alt, pw, thtl, el, ail, rdr)

    return core


def _make_rk4(f):
    """``rk4(x, u, dt)``: one classical RK4 step on scalars (u held); returns a 13-tuple.

    Written out so that the stage states never become lists (speed); the arithmetic is the
    one of ``integrators.rk4_step``. The last six entries of each ``f`` tuple (aerodynamic
    coefficients) are not used.
    """

    def rk4(x, u, dt):
        x0, x1, x2, x3, x4, x5, x6, x7, x8, x9, x10, x11, x12 = x
        thtl, el, ail, rdr = u
        h = 0.5 * dt
        (a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10, a11, a12,
         _1, _2, _3, _4, _5, _6) = f(x0, x1, x2, x3, x4, x5, x6, x7, x8, x11, x12,
                                     thtl, el, ail, rdr)
        (b0, b1, b2, b3, b4, b5, b6, b7, b8, b9, b10, b11, b12,
         _1, _2, _3, _4, _5, _6) = f(x0 + h * a0, x1 + h * a1, x2 + h * a2, x3 + h * a3,
                                     x4 + h * a4, x5 + h * a5, x6 + h * a6, x7 + h * a7,
                                     x8 + h * a8, x11 + h * a11, x12 + h * a12,
                                     thtl, el, ail, rdr)
        (c0, c1, c2, c3, c4, c5, c6, c7, c8, c9, c10, c11, c12,
         _1, _2, _3, _4, _5, _6) = f(x0 + h * b0, x1 + h * b1, x2 + h * b2, x3 + h * b3,
                                     x4 + h * b4, x5 + h * b5, x6 + h * b6, x7 + h * b7,
                                     x8 + h * b8, x11 + h * b11, x12 + h * b12,
                                     thtl, el, ail, rdr)
        (d0, d1, d2, d3, d4, d5, d6, d7, d8, d9, d10, d11, d12,
         _1, _2, _3, _4, _5, _6) = f(x0 + dt * c0, x1 + dt * c1, x2 + dt * c2, x3 + dt * c3,
                                     x4 + dt * c4, x5 + dt * c5, x6 + dt * c6, x7 + dt * c7,
                                     x8 + dt * c8, x11 + dt * c11, x12 + dt * c12,
                                     thtl, el, ail, rdr)
        g = dt / 6.0
        return (x0 + g * (a0 + 2.0 * (b0 + c0) + d0), x1 + g * (a1 + 2.0 * (b1 + c1) + d1),
                x2 + g * (a2 + 2.0 * (b2 + c2) + d2), x3 + g * (a3 + 2.0 * (b3 + c3) + d3),
                x4 + g * (a4 + 2.0 * (b4 + c4) + d4), x5 + g * (a5 + 2.0 * (b5 + c5) + d5),
                x6 + g * (a6 + 2.0 * (b6 + c6) + d6), x7 + g * (a7 + 2.0 * (b7 + c7) + d7),
                x8 + g * (a8 + 2.0 * (b8 + c8) + d8), x9 + g * (a9 + 2.0 * (b9 + c9) + d9),
                x10 + g * (a10 + 2.0 * (b10 + c10) + d10),
                x11 + g * (a11 + 2.0 * (b11 + c11) + d11),
                x12 + g * (a12 + 2.0 * (b12 + c12) + d12))

    return rk4
