"""Compiled fast path of the E7 closed loop with the section 5.4 observer (the E8 episode).

One E8 Monte Carlo episode (``montecarlo_episodes.run_e8_episode``, Tables 5.2-5.9) is the
E7 loop of :func:`ghv_ros.sim.observer_loops.simulate`: the fused 6-DOF truth plant, sensors,
the 6-DOF observer (5.68)-(5.125) (:class:`~ghv_ros.estimation.six_dof_observer.SixDofObserver`)
and the observer-based NDI law (5.24)-(5.67)
(:class:`~ghv_ros.control.observer_based_ndi_6dof.ObserverBasedNDI6Dof`) with the VT PID,
4,000 samples of T = 10 ms. Composed from those Python components a sample costs about
3 ms (cProfile of a 10 s episode: 57 % observer, 14 % of the episode being its
per-sample Hurwitz diagnostics; 34 % law; 3 % plant), i.e. 6-14 s per 40 s episode. Here
the same per-sample sequence runs in one compiled kernel, as
:mod:`ghv_ros.sim.observer_loop_kernel` does for E6 (whose helpers it shares: the power
table, gravity, the RK4 sub-step rule, the doublet corners, the sensor channel map). The
diagnostics that do not feed back (Hurwitz eigenvalues of HO, the observer's closing
η̄ evaluation, the law's ``last`` dict) are not computed.

The readable components stay the reference; the kernel repeats their floating-point
operations in the same order (the rules of :mod:`~ghv_ros.sim.observer_loop_kernel`:
constants read from the reference objects, the same association, ``x ** k`` with the
exponent read at run time, matrix products through ``np.dot`` on the same arrays, so BLAS
and LAPACK — ``np.linalg.solve`` of AΦ⁻¹ (5.31) and of the right inverse ĝr⁺ (5.41) —
round the same). Two places need more:

* the aero-angle bound (5.101)-(5.105) of the law advances with ``np.exp`` of a 2-vector,
  which numpy evaluates with its SIMD exponential (on this machine it differs from the C
  ``exp`` in the last bit for ~5 % of arguments drawn in [−0.5, 0.5], measured): the
  kernel calls numpy's ``np.exp`` on the same 2-vector through ``numba.objmode`` (a few
  µs per sample);
* the projection of Ŵ (5.65) tests ‖Ŵj‖ of the strided columns, whose BLAS dot product
  numpy sums in another order than a contiguous one: those numbers only choose a branch
  (inside the projection layer or not, inside Ω1 or not), and the kernel takes the same
  branch unless a column sits within rounding of its bound (w_bound = 1e4; measured: the
  column norms of Ŵ′ end two 40 s E8 episodes at 1e-7 to 3e-5).

``test/test_observer_loop_kernel_6dof.py`` compares the metrics and error signals with
``simulate`` bit for bit.

What the kernel keeps: per sample the eleven error signals of the E8 metrics (α̂ − α,
β̂ − β, eΦ = Φd − Φ, er = xr,m − xr and the law's own er), 11 × 4,000 floats. No
trajectory. Divergence as in :mod:`~ghv_ros.sim.observer_loop_kernel`.

Scope (:func:`unsupported_reason`): E7, estimator "observer", plant "six_dof", case
"doublet", no ``component`` overrides (the sensors measure every observer channel, so the
observer's path for a missing channel is not repeated). Other loops run the reference.
Without numba the kernel runs as plain Python with the same numbers.

Units: ft, s, rad inside; the metrics in deg (deg/s).
"""

from __future__ import annotations

import math

import numpy as np

from ghv_ros.analysis.metrics import ise
from ghv_ros.estimation.observer_gains import MAX_RK4_SUBSTEPS
from ghv_ros.estimation.six_dof_observer import SixDofObserver, _signed
from ghv_ros.models import _jit
from ghv_ros.models._jit import njit
from ghv_ros.models.atmosphere import us76_kernel
from ghv_ros.models.ghv.plant_loop import plant_loop_kernel
from ghv_ros.models.ghv.state import ALPHA, BETA, EULER, P, PHI, VT
from ghv_ros.models.ghv.state import H as X_H  # the kernel's H is the assumed model's matrix
from ghv_ros.scenarios.profiles import Doublet, RampedDoublet
from ghv_ros.sim import observer_loops as ol
from ghv_ros.sim.observer_loop_kernel import (_NU_MODES, _POW, SENSOR_CHANNELS, _STATE_OF_CHANNEL,
                                              _gravity, _profile_points, _pymax, _pymin,
                                              _rk4_substeps, _rms, _thrust, unsupported_for)

__all__ = ["unsupported_reason", "run_summary", "run_signals", "summary_metrics", "SUMMARY_KEYS"]

DEG = math.pi / 180.0
#: the metrics :func:`run_summary` returns (those of ``LoopResult.metrics`` the E8 tables use)
SUMMARY_KEYS = ("n_samples", "diverged", "diverged_at_s", "alpha_rms", "ise_alpha", "ise_beta",
                "ise_phi", "ise_theta", "ise_psi", "ise_p", "ise_q", "ise_r", "ise_p_meas",
                "ise_q_meas", "ise_r_meas")
_SIG_NAMES = ("alpha", "beta", "phi", "theta", "psi", "p", "q", "r", "p_meas", "q_meas",
              "r_meas")

_FLOATS = (
    "period_s", "lim45", "thr_trim", "vt_cmd",
    # vehicle (known exactly) and assumed coefficients
    "S", "b", "cbar", "mass", "ct_max", "thrust_max", "xt", "yt", "zt",
    "CL0", "CL1", "CD0", "CD1", "CD2", "CY0", "CY1",
    "Cl0", "Cl1", "Cl2", "Cl3", "Cm0", "Cm1", "Cm2", "Cm3", "Cn0", "Cn1", "Cn2", "Cn3",
    "Clp", "Cmq", "Cnr", "Cmdb",
    # observer: γ, x̂a(0), Xa(0), (5.120)-(5.121) constants, (5.101)-(5.105) constants
    "o_gamma", "o_b0", "o_a0", "o_X0", "o_X1", "o_g00", "o_dCD1", "o_CD2p",
    "o_kl2", "o_kl3", "o_km2", "o_km3", "o_kn2", "o_kn3", "o_dgbar",
    "o_vtmin2", "o_m_vtmin", "o_amax0", "o_amax1", "o_cy0", "o_cl0", "o_dbeta", "o_w",
    # law: Φ command, reference model ym(0), γ, Δḡr, AeroAngleBound, projection, limit
    "l_dt", "l_gamma_tv", "l_dgbar", "l_cbl0", "l_cbl1", "l_cbm0", "l_cbm1", "l_cbn0",
    "l_cbn1", "ab_kb", "ab_ka", "ab_cy0", "ab_cl0", "ab_vtmin2", "ab_vtmin", "ab_m", "ab_S",
    "ab_dt", "ab_dbeta", "ab_X0", "ab_X1", "w_onep", "w_eps", "surf_lim",
    # VT PID
    "pid_kp", "pid_ki", "pid_kd", "pid_ts", "pid_min", "pid_max", "pid_trim", "pid_tau",
)
_INTS = ("n", "n_plant", "n_delay", "nu_mode", "law_est", "o_n_min", "o_n_max", "has_lim")
SETTINGS_DTYPE = np.dtype([(n, np.float64) for n in _FLOATS] + [(n, np.int64) for n in _INTS])
_P_K, _P_STOPPED = 0, 1


# -- numpy's exponential (module docstring) -------------------------------------------------
def _np_exp2_py(a0, a1, out):
    """``np.exp`` of the 2-vector [a0, a1] into ``out`` (numpy's own loop)."""
    e = np.exp(np.array([a0, a1]))
    out[0] = e[0]
    out[1] = e[1]


if _jit.NUMBA_AVAILABLE:  # pragma: no branch - whichever environment runs the tests
    _numba = _jit._numba

    @_numba.njit(cache=True)
    def _np_exp2(a0, a1, out):
        with _numba.objmode(e0="float64", e1="float64"):
            e = np.exp(np.array([a0, a1]))
            e0, e1 = float(e[0]), float(e[1])
        out[0] = e0
        out[1] = e1
else:  # pragma: no cover
    _np_exp2 = _np_exp2_py


# -- scalar pieces, each the reference's expression ------------------------------------------
@njit
def _profile(ramped, tp, vp, t):
    """(value, rate) of a doublet profile (RampedDoublet / Doublet, ``command``), rad, rad/s."""
    if ramped == 0:
        return 0.0, 0.0
    if ramped == 1:
        v = _ramped_value(tp, vp, t)
        return v, (_ramped_value(tp, vp, t + 1e-6) - v) / 1e-6
    s = t - tp[0]  # step Doublet: tp = [start, width], vp[0] = amplitude
    if 0.0 <= s < tp[1]:
        return vp[0], 0.0
    if tp[1] <= s < 2.0 * tp[1]:
        return -vp[0], 0.0
    return 0.0, 0.0


@njit
def _ramped_value(tp, vp, t):
    """``RampedDoublet.__call__``."""
    if t <= tp[0] or t >= tp[5]:
        return 0.0
    for i in range(5):
        if tp[i] <= t < tp[i + 1]:
            return vp[i] + (vp[i + 1] - vp[i]) * (t - tp[i]) / (tp[i + 1] - tp[i])
    return 0.0


@njit
def _batch_row(c, ih, ii, hd, rho, g, t_th, vt, phi, theta, beta, alpha, p, q, r, out):
    """``SixDofBatch.xdot`` for one member (thrust magnitude ``t_th``, H δ = ``hd``)."""
    m = c.mass
    qbar = (0.5 * rho) * vt * vt
    qs = qbar * c.S
    t = _pymin(t_th * c.ct_max * qbar, c.thrust_max)
    sa, ca, sb, cb = math.sin(alpha), math.cos(alpha), math.sin(beta), math.cos(beta)
    sp, cp, st, ct = math.sin(phi), math.cos(phi), math.sin(theta), math.cos(theta)
    a2, b2 = alpha * alpha, beta * beta
    a3, b3 = a2 * alpha, b2 * beta
    side = qs * (c.CY0 + c.CY1 * beta)
    inv_mv = 1.0 / (m * vt)
    cpct = cp * ct
    cd = c.CD0 + c.CD1 * alpha
    cd = cd + c.CD2 * a2
    out[0] = (t * ca * cb + side * sb - qs * cd) / m + g * (
        -ca * cb * st + sb * sp * ct + sa * cb * cpct)
    sq_cr = sp * q + cp * r
    out[1] = p + (st / ct) * sq_cr
    out[2] = cp * q - sp * r
    out[3] = sq_cr / ct
    out[4] = (side * cb + (m * g) * (ca * sb * st + cb * sp * ct - sa * sb * cpct)
              - t * ca * sb) * inv_mv + sa * p - ca * r
    out[5] = ((-qs * (c.CL0 + c.CL1 * alpha) + (m * g) * (sa * st + ca * cpct) - t * sa)
              * inv_mv / cb + q - (sb / cb) * (ca * p + sa * r))
    ix_p = ih[0, 0] * p + ih[0, 2] * r
    iy_q = ih[1, 1] * q
    iz_r = ih[2, 0] * p + ih[2, 2] * r
    half_v = 0.5 / vt
    pl = c.Cl0 + c.Cl1 * beta
    pl = pl + c.Cl2 * b2
    pl = pl + c.Cl3 * b3
    pm = c.Cm0 + c.Cm1 * alpha
    pm = pm + c.Cm2 * a2
    pm = pm + c.Cm3 * a3
    pn = c.Cn0 + c.Cn1 * beta
    pn = pn + c.Cn2 * b2
    pn = pn + c.Cn3 * b3
    m_l = qs * (c.b * (pl + (c.b * c.Clp) * half_v * p) + hd[0]) - (q * iz_r - r * iy_q)
    m_m = qs * (c.cbar * (pm + (c.cbar * c.Cmq) * half_v * q + c.Cmdb) + hd[1]) - (
        r * ix_p - p * iz_r)
    m_n = qs * (c.b * (pn + (c.b * c.Cnr) * half_v * r) + hd[2]) - (p * iy_q - q * ix_p)
    if c.zt != 0.0:
        m_m = m_m + c.zt * t
    if c.yt != 0.0:
        m_n = m_n - c.yt * t
    out[6] = ii[0, 0] * m_l + ii[0, 2] * m_n
    out[7] = ii[1, 1] * m_m
    out[8] = ii[2, 0] * m_l + ii[2, 2] * m_n


@njit
def _poly3(c1, c2, c3, x, pw):
    """``sum(C[i] * x ** i for i in (1, 2, 3))`` (Python's sum starts at 0)."""
    s = 0.0 + c1 * x ** pw[0]
    s = s + c2 * x ** pw[1]
    return s + c3 * x ** pw[2]


@njit
def _observer_rhs(c, pw, gains, oih, oii, oilow, ih, ii, hd, z, y, nu, nu2, rho, g, thr,
                  innov, rowo, out):
    """``SixDofObserver._rhs`` with every channel measured and no controller terms:
    d/dt [x̂ (9), Xa (2)] into ``out``; returns (H_VT1, H_r1)."""
    xb0, xb1 = _pymax(z[9], 0.0), _pymax(z[10], 0.0)
    innov[0] = y[0] - z[0]
    for j in range(3):
        innov[1 + j] = y[1 + j] - z[1 + j]
        innov[4 + j] = y[4 + j] - z[6 + j]
    corr = np.dot(gains, innov)
    vt = y[0]
    qbar = 0.5 * rho * vt * vt
    # _eta_bars (5.120)-(5.121)
    m = c.mass
    qs = qbar * c.S
    beta_h, alpha_h = z[4], z[5]
    eta_vt = qs / m * (c.o_dCD1 * xb1 + c.o_CD2p * xb1 * xb1 - c.CD2 * alpha_h * alpha_h)
    ab, aa = abs(beta_h), abs(alpha_h)
    s = np.empty(3)
    s[0] = 0.0 + c.o_kl2 * (ab ** pw[1] + xb0 ** pw[1])
    s[1] = 0.0 + c.o_km2 * (aa ** pw[1] + xb1 ** pw[1])
    s[2] = 0.0 + c.o_kn2 * (ab ** pw[1] + xb0 ** pw[1])
    s[0] = s[0] + c.o_kl3 * (ab ** pw[2] + xb0 ** pw[2])
    s[1] = s[1] + c.o_km3 * (aa ** pw[2] + xb1 ** pw[2])
    s[2] = s[2] + c.o_kn3 * (ab ** pw[2] + xb0 ** pw[2])
    poly = np.empty(3)
    poly[0] = c.b * _poly3(c.Cl1, c.Cl2, c.Cl3, beta_h, pw)
    poly[1] = c.cbar * _poly3(c.Cm1, c.Cm2, c.Cm3, alpha_h, pw)
    poly[2] = c.b * _poly3(c.Cn1, c.Cn2, c.Cn3, beta_h, pw)
    xr = y[4:7]
    iw = np.dot(oih, xr)
    gyro = np.empty(3)
    gyro[0] = -(xr[1] * iw[2] - xr[2] * iw[1])
    gyro[1] = -(xr[2] * iw[0] - xr[0] * iw[2])
    gyro[2] = -(xr[0] * iw[1] - xr[1] * iw[0])
    qss = np.empty(3)
    qsp = np.empty(3)
    for j in range(3):
        qss[j] = qs * s[j]
        qsp[j] = qs * poly[j]
    t1 = np.dot(oilow, qss)
    t2 = np.dot(oii, gyro)
    t3 = np.dot(oii, qsp)
    eta_r = np.empty(3)
    for j in range(3):
        eta_r[j] = abs(t1[j]) + c.o_dgbar * abs(t2[j] - t3[j] + nu2[j])
    gam = c.o_gamma
    h_vt1 = -gam * eta_vt * eta_vt  # (5.123)
    er2 = np.dot(eta_r, eta_r)
    h_r1 = -2.5 * gam * er2  # (5.124)
    # SixDofBatch.xdot rows: 0 at [VT, Φ̂, x̂a, x̂r], 1 at [VT, Φ, x̂a, x̂r], 2 at xc
    thr_c = _pymin(_pymax(thr, 0.0), 1.0)
    _batch_row(c, ih, ii, hd, rho, g, thr_c, vt, z[1], z[2], beta_h, alpha_h, z[6], z[7],
               z[8], rowo[0])
    _batch_row(c, ih, ii, hd, rho, g, thr_c, vt, y[1], y[2], beta_h, alpha_h, z[6], z[7],
               z[8], rowo[1])
    _batch_row(c, ih, ii, hd, rho, g, thr_c, vt, y[1], y[2], beta_h, alpha_h, y[4], y[5],
               y[6], rowo[2])
    out[0] = rowo[0, 0] + corr[0] + h_vt1 * (z[0] - vt)  # (5.72)
    for j in range(1, 6):
        out[j] = rowo[1, j] + corr[j]  # (5.78), (5.82)
    for j in range(3):
        pred = rowo[2, 6 + j] - nu[j]
        out[6 + j] = pred + corr[6 + j] + h_r1 * (z[6 + j] - y[4 + j])  # (5.87)
    # _xa_bound_dot (5.101)-(5.105)
    f_norm = _thrust(c, thr, qbar)
    qbar_min = 0.5 * rho * c.o_vtmin2
    k = qbar_min * c.S / c.o_m_vtmin
    mv = m * vt
    f0 = (qbar * c.S * c.o_cy0 + m * g + f_norm) / mv
    f1 = c.o_dbeta * (qbar * c.S * c.o_cl0 + m * g + f_norm) / mv
    a0, a1, a2 = abs(y[4]), abs(y[5]), abs(y[6])
    out[9] = c.o_amax0 * k * xb0 + (f0 + (a0 + a2))
    out[10] = c.o_amax1 * k * xb1 + (f1 + (c.o_w * a0 + a1 + c.o_w * a2))
    return h_vt1, h_r1


@njit
def _cross(a, b, out):
    """``np.cross`` of 3-vectors."""
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]


@njit
def _right_inverse(A, v):
    """``inversion.right_inverse`` for m > p: Aᵀ (A Aᵀ)⁻¹ v."""
    return np.dot(A.T, np.linalg.solve(np.dot(A, A.T), v))


@njit
def _loop_kernel(c, pw, gains, oih, oii, oilow, ih, ii, H, lih, lii, llow, mii, idiag,
                 kphi, rlim, kr, am, bm, rphi, rgd, ym0, gamma_w, wmax, rate_map, att0, profs,
                 tps, vps, noise, std, bias, surf0, coef, slot, p_alpha, p_mach, p_clbv, bounds,
                 prm, lp, phi, gam, act_n_sub, x, exo, pulses, act_pos, act_rate, fifo, p_ints,
                 flags, sig, progress):
    """The loop of ``observer_loops.simulate`` for E7 with the observer (module docstring).

    In/out: ``x`` and the plant arrays (advanced in place), ``sig`` (11, n) the error
    signals per sample, ``progress`` [sample, stopped]."""
    n, n_plant, nd, nu_mode, law_est = c.n, c.n_plant, c.n_delay, c.nu_mode, c.law_est == 1
    T, lim = c.period_s, c.lim45
    S = c.S
    h_s = np.empty((nd + 1, 4))
    h_thr = np.empty(nd + 1)
    h_nu = np.zeros((nd + 1, 3))
    h_nu2 = np.zeros((nd + 1, 3))
    for i in range(nd + 1):
        h_s[i, :] = surf0
        h_thr[i] = c.thr_trim
    ym = np.empty(std.size)
    y = np.empty(7)
    innov = np.empty(7)
    z = np.empty(11)
    zs = np.empty(11)
    k1 = np.empty(11)
    k2 = np.empty(11)
    k3 = np.empty(11)
    k4 = np.empty(11)
    rowo = np.empty((3, 9))
    surf = np.empty(4)
    nu_o = np.zeros(3)
    nu2_o = np.zeros(3)
    cmd = np.empty(4)
    w = np.zeros((17, 3))
    bvec = np.empty(17)
    xr = np.empty(3)
    tmp3 = np.empty(3)
    tmp3b = np.empty(3)
    ftv = np.zeros(3)
    rvec = np.empty(3)
    e_r = np.empty(3)
    demand = np.empty(3)
    v_hold = np.empty(3)
    v_acc = np.empty(3)
    u = np.empty(4)
    ee = np.empty(2)
    kk = np.empty(2)
    vv = np.empty(2)
    xab = np.array([c.ab_X0, c.ab_X1])
    offset = np.zeros(3)
    ref_y = ym0.copy()
    phi_star = np.empty(3)
    phi_star_dot = np.empty(3)
    t_prev = 0.0
    pid_i, pid_d, vt_prev = 0.0, 0.0, 0.0
    for k in range(n):
        progress[_P_K] = k
        t = k * T
        finite = True
        for i in range(12):
            finite = finite and math.isfinite(x[i])
        if not (finite and 1000.0 < x[VT] < 20000.0 and -10_000.0 < x[X_H] < 250_000.0
                and not (abs(x[ALPHA]) > lim or abs(x[BETA]) > lim)):
            progress[_P_STOPPED] = 1
            return
        for j in range(std.size):
            ym[j] = x[_STATE_OF_CHANNEL[j]] + bias[j] + std[j] * noise[k, j]
        for j in range(7):
            y[j] = ym[j]
        h_m = ym[7]
        for j in range(4):
            surf[j] = h_s[0, j]
        thr_a = h_thr[nd]
        for j in range(3):
            nu_o[j] = h_nu[0, j] if nu_mode != 0 else 0.0
            nu2_o[j] = h_nu2[0, j] if nu_mode != 0 else 0.0
        ok = math.isfinite(thr_a)
        for j in range(4):
            ok = ok and math.isfinite(surf[j])
        if not ok:
            progress[_P_STOPPED] = 1
            return
        # -- SixDofObserver.step ----------------------------------------------------------
        rho = us76_kernel(h_m)[0]
        g = _gravity(h_m, pw)
        if k == 0:
            z[0], z[1], z[2], z[3] = y[0], y[1], y[2], y[3]
            z[4], z[5] = c.o_b0, c.o_a0
            z[6], z[7], z[8] = y[4], y[5], y[6]
            z[9], z[10] = c.o_X0, c.o_X1  # (5.102)
        else:
            hd = np.dot(H, surf)
            h_vt1, h_r1 = _observer_rhs(c, pw, gains, oih, oii, oilow, ih, ii, hd, z, y,
                                        nu_o, nu2_o, rho, g, thr_a, innov, rowo, k1)
            n_rk = _rk4_substeps(t - t_prev, c.o_n_min,
                                 _pymax(abs(h_vt1 - c.o_g00), abs(h_r1) + 20.0), c.o_n_max)
            dt = (t - t_prev) / n_rk
            for i in range(n_rk):
                if i:
                    _observer_rhs(c, pw, gains, oih, oii, oilow, ih, ii, hd, z, y, nu_o, nu2_o,
                                  rho, g, thr_a, innov, rowo, k1)
                for j in range(11):
                    zs[j] = z[j] + 0.5 * dt * k1[j]
                _observer_rhs(c, pw, gains, oih, oii, oilow, ih, ii, hd, zs, y, nu_o, nu2_o,
                              rho, g, thr_a, innov, rowo, k2)
                for j in range(11):
                    zs[j] = z[j] + 0.5 * dt * k2[j]
                _observer_rhs(c, pw, gains, oih, oii, oilow, ih, ii, hd, zs, y, nu_o, nu2_o,
                              rho, g, thr_a, innov, rowo, k3)
                for j in range(11):
                    zs[j] = z[j] + dt * k3[j]
                _observer_rhs(c, pw, gains, oih, oii, oilow, ih, ii, hd, zs, y, nu_o, nu2_o,
                              rho, g, thr_a, innov, rowo, k4)
                for j in range(11):
                    z[j] = z[j] + dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
        t_prev = t
        ok = True
        for j in range(9):
            ok = ok and math.isfinite(z[j])
        if not (ok and abs(z[5]) < lim and abs(z[4]) < lim):
            progress[_P_STOPPED] = 1
            return
        beta_h, alpha_h = z[4], z[5]
        vt_m = y[0]
        for j in range(3):
            xr[j] = z[6 + j] if law_est else y[4 + j]
        if not vt_m > 0.0:  # AssumedModel6Dof._check
            progress[_P_STOPPED] = 1
            return
        # -- ObserverBasedNdiComponent.step: command, VT PID, law ---------------------------
        for j in range(3):
            v_off, r_off = _profile(profs[j], tps[j], vps[j], t)
            phi_star[j] = att0[j] + v_off
            phi_star_dot[j] = r_off
        error = c.vt_cmd - vt_m
        if k > 0:
            pid_d = (c.pid_tau * pid_d - c.pid_kd * (vt_m - vt_prev)) / (c.pid_tau + c.pid_ts)
        vt_prev = vt_m
        unsat = c.pid_trim + c.pid_kp * error + pid_i + pid_d
        throttle = _pymin(_pymax(unsat, c.pid_min), c.pid_max)
        pushing_out = (unsat > c.pid_max and error > 0) or (unsat < c.pid_min and error < 0)
        if not pushing_out:
            pid_i += c.pid_ki * c.pid_ts * error
            pid_i = _pymin(_pymax(pid_i, c.pid_min - c.pid_trim), c.pid_max - c.pid_trim)
        # EulerRateCommand.step (5.31)-(5.34) at the measured Φ
        ph, th = y[1], y[2]
        sp, cp, tt, sec = math.sin(ph), math.cos(ph), math.tan(th), 1.0 / math.cos(th)
        a_phi = np.empty((3, 3))
        a_phi[0, 0], a_phi[0, 1], a_phi[0, 2] = 1.0, tt * sp, tt * cp
        a_phi[1, 0], a_phi[1, 1], a_phi[1, 2] = 0.0, cp, -sp
        a_phi[2, 0], a_phi[2, 1], a_phi[2, 2] = 0.0, sp * sec, cp * sec
        phi_d = np.empty(3)
        e_phi = np.empty(3)
        for j in range(3):
            phi_d[j] = phi_star[j] + offset[j]
            e_phi[j] = phi_d[j] - y[1 + j]
            rvec[j] = phi_star_dot[j] + kphi[j] * e_phi[j]
        dem = np.linalg.solve(a_phi, rvec)
        x_rd = np.empty(3)
        for j in range(3):
            sat = abs(dem[j]) > rlim[j]
            x_rd[j] = _pymin(_pymax(dem[j], -rlim[j]), rlim[j])
            pdd = -kphi[j] * e_phi[j] if sat else phi_star_dot[j]
            offset[j] = offset[j] + c.l_dt * (pdd - phi_star_dot[j])
        # ObserverBasedRateLaw.step at xc = [VT, Φ, x̂a, xr, h]
        qbar = 0.5 * rho * vt_m * vt_m
        ft = _thrust(c, throttle, qbar)
        ftv[0] = ft
        rt = np.array([c.xt, c.yt, c.zt])
        mt = np.empty(3)
        _cross(rt, ftv, mt)
        xm = ref_y.copy()  # ReferenceModel.step (5.24)
        xm_dot = np.dot(am, xm) + np.dot(bm, x_rd)
        ref_y = np.dot(rphi, xm) + np.dot(rgd, x_rd)
        for j in range(3):
            e_r[j] = xm[j] - xr[j]  # (5.25)
        qs = qbar * S  # rate_basis (5.57)
        for j in range(3):
            bvec[j] = mt[j]
        bvec[3] = qs
        p_, q_, r_ = xr[0], xr[1], xr[2]
        f2 = qs / (2.0 * vt_m)
        bvec[4], bvec[5], bvec[6] = f2 * p_, f2 * q_, f2 * r_
        bvec[7], bvec[8], bvec[9], bvec[10] = p_ * q_, q_ * r_, p_ * r_, p_ * p_ - r_ * r_
        bvec[11], bvec[12] = qs * beta_h, qs * alpha_h
        bvec[13], bvec[14] = qs * beta_h ** pw[1], qs * alpha_h ** pw[1]
        bvec[15], bvec[16] = qs * beta_h ** pw[2], qs * alpha_h ** pw[2]
        nu = np.dot(w.T, bvec) / idiag  # (5.60)
        nu2 = np.dot(w[7:].T, bvec[7:]) / idiag  # (5.62)
        rho_l = 2.0 * qbar / (vt_m * vt_m)
        # AeroAngleBound.step (5.101)-(5.105)
        x_now0, x_now1 = xab[0], xab[1]
        scale = 0.5 * rho_l * c.ab_vtmin2 * c.ab_S / (c.ab_m * c.ab_vtmin)
        kk[0], kk[1] = scale * c.ab_kb, scale * c.ab_ka
        common = c.ab_m * g + math.sqrt(np.dot(ftv, ftv))
        fb0 = (qbar * c.ab_S * c.ab_cy0 + common) / (c.ab_m * vt_m)
        fb1 = c.ab_dbeta * (qbar * c.ab_S * c.ab_cl0 + common) / (c.ab_m * vt_m)
        for j in range(3):
            tmp3[j] = abs(xr[j])
        rm = np.dot(rate_map, tmp3)
        vv[0], vv[1] = fb0 + rm[0], fb1 + rm[1]
        _np_exp2(-kk[0] * c.ab_dt, -kk[1] * c.ab_dt, ee)
        xab[0] = ee[0] * xab[0] + (1.0 - ee[0]) / kk[0] * vv[0]
        xab[1] = ee[1] * xab[1] + (1.0 - ee[1]) / kk[1] * vv[1]
        # eta_bar (5.121)
        ab = beta_h ** pw[1] + x_now0 ** pw[1]
        tb_l = 0.0 + c.l_cbl0 * abs(ab)
        tb_n = 0.0 + c.l_cbn0 * abs(ab)
        tb_m = 0.0 + c.l_cbm0 * abs(alpha_h ** pw[1] + x_now1 ** pw[1])
        ab3 = beta_h ** pw[2] + x_now0 ** pw[2]
        tb_l = tb_l + c.l_cbl1 * abs(ab3)
        tb_n = tb_n + c.l_cbn1 * abs(ab3)
        tb_m = tb_m + c.l_cbm1 * abs(alpha_h ** pw[2] + x_now1 ** pw[2])
        tmp3[0], tmp3[1], tmp3[2] = qs * (c.b * tb_l), qs * (c.cbar * tb_m), qs * (c.b * tb_n)
        first = np.dot(llow, tmp3)
        iw = np.dot(lih, xr)
        _cross(xr, iw, tmp3b)
        for j in range(3):
            tmp3b[j] = -tmp3b[j]
        gyro = np.dot(lii, tmp3b)
        tmp3[0] = qs * (c.b * _poly3(c.Cl1, c.Cl2, c.Cl3, beta_h, pw))
        tmp3[1] = qs * (c.cbar * _poly3(c.Cm1, c.Cm2, c.Cm3, alpha_h, pw))
        tmp3[2] = qs * (c.b * _poly3(c.Cn1, c.Cn2, c.Cn3, beta_h, pw))
        pterm = np.dot(lii, tmp3)
        eta = np.empty(3)
        for j in range(3):
            eta[j] = first[j] + c.l_dgbar * abs(-gyro[j] - pterm[j] + nu2[j])
        k_r1 = 5.0 * c.l_gamma_tv * np.dot(eta, eta)  # (5.125)
        # velocity_level: f_v (5.42), g_v (1.53)
        iw = np.dot(ih, xr)
        _cross(xr, iw, tmp3b)
        hv = c.b / (2.0 * vt_m)
        cv = c.cbar / (2.0 * vt_m)
        pl = c.Cl3 + beta_h * 0.0
        pl = c.Cl2 + pl * beta_h
        pl = c.Cl1 + pl * beta_h
        pl = c.Cl0 + pl * beta_h
        pm = c.Cm3 + alpha_h * 0.0
        pm = c.Cm2 + pm * alpha_h
        pm = c.Cm1 + pm * alpha_h
        pm = c.Cm0 + pm * alpha_h
        pn = c.Cn3 + beta_h * 0.0
        pn = c.Cn2 + pn * beta_h
        pn = c.Cn1 + pn * beta_h
        pn = c.Cn0 + pn * beta_h
        mv0 = c.b * (pl + hv * c.Clp * p_)
        mv1 = c.cbar * (pm + cv * c.Cmq * q_ + c.Cmdb)
        mv2 = c.b * (pn + hv * c.Cnr * r_)
        qss = qbar * S
        tmp3[0] = -tmp3b[0] + mt[0] + qss * mv0
        tmp3[1] = -tmp3b[1] + mt[1] + qss * mv1
        tmp3[2] = -tmp3b[2] + mt[2] + qss * mv2
        f_v = np.dot(mii, tmp3)
        g_v = np.dot(mii, qss * H)
        for j in range(3):
            demand[j] = xm_dot[j] + (kr[j] + k_r1) * e_r[j]
            demand[j] = demand[j] + e_phi[j]
        v_hold[0] = nu[0] - f_v[0] + demand[0] * 0.0
        v_hold[1] = nu[1] - f_v[1] + demand[1] * 1.0
        v_hold[2] = nu[2] - f_v[2] + demand[2] * 0.0
        v_acc[0], v_acc[1], v_acc[2] = demand[0] * 1.0, demand[1] * 0.0, demand[2] * 1.0
        u_hold = _right_inverse(g_v, v_hold)
        u_acc = _right_inverse(g_v, v_acc)
        lam = 1.0
        if c.has_lim == 1:  # largest_feasible_scale
            lim_s = c.surf_lim
            outside = False
            for j in range(4):
                outside = outside or abs(u_hold[j]) > lim_s
            if outside:
                lam = 0.0
            else:
                for j in range(4):
                    acc = u_acc[j]
                    if acc != 0.0:
                        room = (lim_s - u_hold[j]) if acc > 0.0 else (-lim_s - u_hold[j])
                        lam = _pymin(lam, room / acc)
                lam = _pymax(0.0, lam)
        for j in range(4):
            u[j] = u_hold[j] + lam * u_acc[j]
            if c.has_lim == 1:
                u[j] = _pymin(_pymax(u[j], -c.surf_lim), c.surf_lim)
        if lam >= 1.0:  # (5.65), normalised columns; euler_projection_step
            for j in range(3):
                o = 2.0 * (z[6 + j] - xr[j])
                tmp3[j] = (e_r[j] + o) / idiag[j]
            w_new = np.empty((17, 3))
            for j in range(3):
                yw = np.empty(17)
                wc = np.empty(17)
                for i in range(17):
                    yw[i] = bvec[i] * tmp3[j]
                    wc[i] = w[i, j]
                gy = np.dot(gamma_w, yw)
                tm2 = wmax[j] * wmax[j]
                hval = (np.dot(c.w_onep * wc, wc) - tm2) / (c.w_eps * tm2)
                rate = gy
                if not hval <= 0.0:
                    grad = 2.0 * c.w_onep * wc / (c.w_eps * wmax[j] ** pw[1])
                    outward = np.dot(grad, gy)
                    if not outward <= 0.0:
                        g_grad = np.dot(gamma_w, grad)
                        rate = gy - g_grad * (outward * hval / np.dot(grad, g_grad))
                for i in range(17):
                    w_new[i, j] = w[i, j] + c.l_dt * rate[i]
            for j in range(3):
                wc = np.empty(17)
                for i in range(17):
                    wc[i] = w_new[i, j]
                norm = math.sqrt(np.dot(wc, wc))
                if norm > wmax[j]:
                    f = wmax[j] / norm
                    for i in range(17):
                        w_new[i, j] *= f
            w = w_new
        # -- simulate: the rows of the E8 metrics, the history, the plant --------------------
        sig[0, k] = alpha_h - x[ALPHA]
        sig[1, k] = beta_h - x[BETA]
        for j in range(3):
            sig[2 + j, k] = phi_d[j] - x[PHI + j]  # eΦ (5.26)
            sig[5 + j, k] = xm[j] - x[P + j]       # er (5.25), truth rates
            sig[8 + j, k] = e_r[j]                 # the law's er
        for i in range(nd):
            h_s[i, :] = h_s[i + 1, :]
            h_thr[i] = h_thr[i + 1]
            h_nu[i, :] = h_nu[i + 1, :]
            h_nu2[i, :] = h_nu2[i + 1, :]
        h_s[nd, :] = u
        h_thr[nd] = throttle
        for j in range(3):
            h_nu[nd, j] = (nu[j] - nu2[j]) if nu_mode == 2 else nu[j]
            h_nu2[nd, j] = nu2[j]
        ok = True
        for j in range(4):
            ok = ok and math.isfinite(u[j])
            cmd[j] = u[j]
        if not ok:
            progress[_P_STOPPED] = 1
            return
        plant_loop_kernel(coef, slot, p_alpha, p_mach, p_clbv, bounds, prm, lp, phi, gam,
                          act_n_sub, x, cmd, _pymin(_pymax(throttle, 0.0), 1.0), exo, pulses,
                          act_pos, act_rate, fifo, p_ints, flags, n_plant)
    progress[_P_K] = n


# -- Python side ----------------------------------------------------------------------------
def unsupported_reason(p) -> str | None:
    """Why the kernel cannot fly the loop of ``p`` (LoopParams), or None if it can."""
    return unsupported_for(p, "E7")


def _settings(p, comp, est, n: int, n_plant: int):
    """The kernel's settings record (:data:`SETTINGS_DTYPE`), read from the reference objects
    ``simulate`` builds."""
    obs = est.est
    cfg = obs.config
    law = comp.law
    rl = law.rate_law
    cf = rl.assumed.coeffs
    v = rl.assumed.known.vehicle
    d = obs._d
    ab = rl.angle_bound
    wb = rl.estimates.w_bounds
    pid = comp.pid
    if len({b.epsilon for b in wb}) != 1:
        raise ValueError("the Ŵ columns must share ε")
    val = {
        "period_s": comp.period_s, "lim45": 45 * DEG, "thr_trim": float(comp.trim.u[4]),
        "vt_cmd": comp.vt_cmd_fps,
        "S": v.S_ft2, "b": v.b_ft, "cbar": v.c_ft, "mass": v.mass_slug, "ct_max": v.ct_max_ft2,
        "thrust_max": v.thrust_max_lbf, "xt": float(v.thrust_point_ft[0]),
        "yt": float(v.thrust_point_ft[1]), "zt": float(v.thrust_point_ft[2]),
        "CL0": cf.CL[0], "CL1": cf.CL[1], "CD0": cf.CD[0], "CD1": cf.CD[1], "CD2": cf.CD[2],
        "CY0": cf.CY[0], "CY1": cf.CY[1],
        "Cl0": cf.Cl[0], "Cl1": cf.Cl[1], "Cl2": cf.Cl[2], "Cl3": cf.Cl[3],
        "Cm0": cf.Cm[0], "Cm1": cf.Cm[1], "Cm2": cf.Cm[2], "Cm3": cf.Cm[3],
        "Cn0": cf.Cn[0], "Cn1": cf.Cn[1], "Cn2": cf.Cn[2], "Cn3": cf.Cn[3],
        "Clp": cf.Clp, "Cmq": cf.Cmq, "Cnr": cf.Cnr, "Cmdb": cf.Cm_delta_bar,
        "o_gamma": cfg.gamma, "o_b0": float(cfg.xa0_rad[0]), "o_a0": float(cfg.xa0_rad[1]),
        "o_g00": obs.gains[0, 0], "o_dCD1": d.get("CD1", 0.0),
        "o_CD2p": cf.CD[2] + d.get("CD2", 0.0),
        "o_kl2": obs._b * abs(_signed(cf.Cl[2], d.get("Cl2", 0.0))),
        "o_kl3": obs._b * abs(_signed(cf.Cl[3], d.get("Cl3", 0.0))),
        "o_km2": obs._cbar * abs(_signed(cf.Cm[2], d.get("Cm2", 0.0))),
        "o_km3": obs._cbar * abs(_signed(cf.Cm[3], d.get("Cm3", 0.0))),
        "o_kn2": obs._b * abs(_signed(cf.Cn[2], d.get("Cn2", 0.0))),
        "o_kn3": obs._b * abs(_signed(cf.Cn[3], d.get("Cn3", 0.0))),
        "o_dgbar": cfg.delta_g_bar, "o_vtmin2": cfg.vt_min_fps ** 2,
        "o_m_vtmin": obs._m * cfg.vt_min_fps,
        "o_amax0": -abs(cf.CY[1] + d.get("CY1", 0.0)) / cfg.d_beta,
        "o_amax1": -abs(cf.CL[1] - d.get("CL1", 0.0)),
        "o_cy0": abs(_signed(cf.CY[0], d.get("CY0", 0.0)) + cfg.eps_bar_Y),
        "o_cl0": abs(_signed(cf.CL[0], d.get("CL0", 0.0)) + cfg.eps_bar_L),
        "o_dbeta": cfg.d_beta, "o_w": 1.0 / math.sqrt(cfg.d_beta ** 2 - 1.0),
        "l_dt": rl.dt, "l_gamma_tv": rl.gamma_tv, "l_dgbar": rl.delta_g_bar,
        "l_cbl0": rl.coef_bound["Cl"][0], "l_cbl1": rl.coef_bound["Cl"][1],
        "l_cbm0": rl.coef_bound["Cm"][0], "l_cbm1": rl.coef_bound["Cm"][1],
        "l_cbn0": rl.coef_bound["Cn"][0], "l_cbn1": rl.coef_bound["Cn"][1],
        "ab_kb": ab.k_beta, "ab_ka": ab.k_alpha, "ab_cy0": ab.cy0, "ab_cl0": ab.cl0,
        "ab_vtmin2": ab.vt_min ** 2, "ab_vtmin": ab.vt_min, "ab_m": ab.m, "ab_S": ab.S,
        "ab_dt": ab.dt, "ab_dbeta": ab.d_beta, "ab_X0": ab.X[0], "ab_X1": ab.X[1],
        "w_onep": 1.0 + wb[0].epsilon, "w_eps": wb[0].epsilon,
        "surf_lim": 0.0 if rl.surface_limit is None else rl.surface_limit,
        "pid_kp": pid.kp, "pid_ki": pid.ki, "pid_kd": pid.kd, "pid_ts": pid.sample_time_s,
        "pid_min": pid.throttle_min, "pid_max": pid.throttle_max,
        "pid_trim": pid.throttle_trim, "pid_tau": pid.derivative_filter_s,
    }
    xb0 = np.abs(np.asarray(cfg.xa0_rad, dtype=float)) + np.asarray(cfg.xa_tilde0_max_rad)
    val.update({"o_X0": float(xb0[0]), "o_X1": float(xb0[1])})
    val.update({"n": n, "n_plant": n_plant, "n_delay": est.config.input_delay_samples,
                "nu_mode": _NU_MODES[est.config.use_nu],
                "law_est": int(p.law_rates == "estimated"),
                "o_n_min": int(cfg.n_substeps), "o_n_max": MAX_RK4_SUBSTEPS,
                "has_lim": int(rl.surface_limit is not None)})
    if set(val) != set(SETTINGS_DTYPE.names):
        raise AssertionError(f"settings layout: {sorted(set(SETTINGS_DTYPE.names) ^ set(val))}")
    rec = np.zeros(1, dtype=SETTINGS_DTYPE)
    for name in SETTINGS_DTYPE.names:
        rec[name] = val[name]
    return rec.view(np.recarray)[0]


def _profile_code(prof) -> tuple[int, np.ndarray, np.ndarray]:
    """(kind 0 none / 1 RampedDoublet / 2 Doublet, times, values) of one axis profile."""
    if prof is None:
        return 0, np.zeros(6), np.zeros(6)
    if isinstance(prof, RampedDoublet):
        tp, vp = _profile_points(prof)
        return 1, tp, vp
    if type(prof) is Doublet:
        return 2, np.array([prof.start, prof.width, 0, 0, 0, 0.0]), \
            np.array([prof.amplitude, 0, 0, 0, 0, 0.0])
    raise ValueError(f"profile {type(prof).__name__}: RampedDoublet or Doublet only")


def _c(a) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=float)


def run_summary(p) -> dict:
    """Fly the loop of ``p`` (LoopParams, :func:`unsupported_reason` None) in the kernel and
    return :data:`SUMMARY_KEYS` of its metrics, equal to ``run_loop(p).metrics()``'s."""
    return summary_metrics(*run_signals(p))


def run_signals(p) -> tuple[np.ndarray, float, float | None]:
    """Fly the loop of ``p`` in the kernel: (the error signals (11, k) — α̂ − α, β̂ − β, eφ,
    eθ, eψ, ep, eq, er, the law's ep, eq, er; rad, rad/s — of the k samples flown, T s, the
    divergence time s or None)."""
    reason = unsupported_reason(p)
    if reason is not None:
        raise ValueError(f"the compiled E7 observer loop cannot fly this run: {reason}")
    comp = ol._component(p)
    cc = comp.config
    tr = comp.trim
    fp = ol.loop_plant(p, tr)  # FusedGhvPlant: the kernel requires the 6-DOF plant
    sensors = ol._sensor_model(p, six=True)
    if sensors.channels != SENSOR_CHANNELS:
        raise ValueError(f"sensor channels {sensors.channels}, expected {SENSOR_CHANNELS}")
    est = ol._estimator(p, comp, fp.x)
    obs = est.est
    if not isinstance(obs, SixDofObserver):
        raise ValueError("the estimator is not the 6-DOF observer")
    T = comp.period_s
    n = int(round(p.tf_s / T))
    n_sub = int(round(T / ol.PLANT_DT))
    c = _settings(p, comp, est, n, n_sub)
    codes = [_profile_code(pr) for pr in (cc.roll_profile, cc.pitch_profile, cc.yaw_profile)]
    profs = np.array([k for k, _, _ in codes], dtype=np.int64)
    tps = np.array([tp for _, tp, _ in codes])
    vps = np.array([vp for _, _, vp in codes])
    noise = sensors.rng.standard_normal((n, len(sensors.channels)))
    mdl, act = fp.model, fp.actuators
    law = comp.law
    rl = law.rate_law
    ref = rl.reference
    am = rl.assumed
    sig = np.full((11, n), np.nan)
    progress = np.zeros(2, dtype=np.int64)
    stopped = False
    try:
        _loop_kernel(c, _POW, _c(obs.gains), _c(obs._i_hat), _c(obs._i_inv), _c(obs._i_low_inv),
                     _c(obs._batch._i_hat), _c(obs._batch._i_inv), _c(obs.assumed.coeffs.H),
                     _c(rl.i_hat), _c(rl.i_hat_inv), _c(rl.i_low_inv), _c(am._i_inv),
                     _c(rl.i_diag), _c(law.command.k_phi), _c(law.command.rate_limit),
                     _c(rl.Kr), _c(ref.Am), _c(ref.Bm), _c(ref.Phi), _c(ref.Gamma_d),
                     _c(ref.ym), _c(rl.estimates.gamma_w),
                     np.array([b.theta_max for b in rl.estimates.w_bounds]),
                     _c(rl.angle_bound.rate_map), _c(tr.x[EULER]), profs, tps, vps, noise,
                     _c(sensors._std), _c(sensors._bias), _c(tr.u[:4]), *mdl._tables,
                     mdl._prm, fp._lp, fp._phi, fp._gam, fp._n_sub, fp.x, mdl._exo, fp._pulses,
                     act.position, act.rate, fp._fifo, fp._ints, fp._flags, sig, progress)
        stopped = bool(progress[_P_STOPPED])
    except (ValueError, ArithmeticError, np.linalg.LinAlgError):  # what simulate catches
        stopped = True
    k = int(progress[_P_K]) if stopped else n
    return sig[:, :k], T, (k * T if stopped else None)


def summary_metrics(sig: np.ndarray, T: float, diverged_at_s: float | None) -> dict:
    """:data:`SUMMARY_KEYS` from the kernel's error signals (rad, rad/s; shape (11, k)),
    with the expressions of ``LoopResult.metrics``."""
    k = sig.shape[1]
    out = {"n_samples": k, "diverged": diverged_at_s is not None,
           "diverged_at_s": diverged_at_s}
    if k == 0:
        return out
    t = np.arange(k) * T  # the sample instants, as LoopResult.t
    for i, name in enumerate(_SIG_NAMES):
        e = sig[i] / DEG
        if name == "alpha":
            out["alpha_rms"] = _rms(e)
        out[f"ise_{name}"] = ise(t, e)
    return out
