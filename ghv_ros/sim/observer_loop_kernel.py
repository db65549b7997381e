"""Compiled fast path of the E5 closed loop with the section 4.4 observer (the E6 episode).

One E6 Monte Carlo episode (``montecarlo_episodes.run_e6_episode``, Tables 4.2-4.4) is the
E5 loop of :func:`ghv_ros.sim.observer_loops.simulate`: fused 6-DOF truth plant in symmetric
flight, sensors, the longitudinal observer (4.71)-(4.115)
(:class:`~ghv_ros.estimation.longitudinal_observer.LongitudinalObserver`) and the
observer-based NDI law (4.32)-(4.66)
(:class:`~ghv_ros.control.observer_based_ndi_longitudinal.ObserverBasedNDILongitudinal`) with
the VT PID, 4,000 samples of T = 10 ms. Composed from those Python components a sample costs
about 1 ms, nearly all interpreter overhead on 3- to 6-element arrays (cProfile of one
episode: 58 % observer, 14 % of the episode being its per-sample Hurwitz diagnostics; 27 %
law; 6 % plant), so the 750 episodes of the campaign took ~25 min on 2 cores. Here the same
per-sample sequence runs in one compiled kernel (numba, ``ghv_ros.models._jit``) that also
calls the plant's own kernel (:func:`~ghv_ros.models.ghv.plant_loop.plant_loop_kernel`).

The readable components stay the reference. The kernel repeats their floating-point
operations in the same order, so that an episode gives the same numbers bit for bit
(``test/test_observer_loop_kernel.py`` checks the metrics and the error signals against
``simulate``):

* every constant is read from the objects ``simulate`` builds (``_component``,
  ``_estimator``, the sensor model, the fused plant), nothing is derived anew;
* sums and products keep the reference's association (``a * b / c`` is ``(a * b) / c``);
* the reference's ``x ** k`` is the C ``pow`` (Python floats and numpy scalars both call it);
  numba turns a literal exponent into multiplications, which differ in the last bit, so
  the exponents are read from the array ``_POW`` at run time;
* the reference's matrix-vector and dot products (``H @ innov``, ``ΓW y``, ``w @ b``,
  ``ĝq @ ĝq``, the projection's norms) go through BLAS, which rounds with FMA: the kernel
  calls ``np.dot`` on the same arrays, which numba hands to the same BLAS routines;
* the sensor noise is drawn before the loop from the sensor model's own generator
  (``standard_normal((n, channels))`` is the sample-by-sample sequence).

A change to the numerics of those components must be repeated here: the test compares the
two loops bit for bit and fails otherwise.

What the kernel keeps: per sample the four error signals of the E6 metrics (α̂ − α,
eθ = θd − θ, eq = qm − q, the law's eq with its own rate), 4 × 4,000 floats; the metrics
are computed from them with the expressions of ``LoopResult.metrics``. No trajectory.

Divergence: the reference stops at the first sample k whose truth or estimate leaves the
checked range or in which a component raises (ValueError, ArithmeticError), and keeps
samples 0..k−1. The kernel makes the same range checks and the validations that can fail in
this loop (the applied input and the surface command finite, VT > 0) at the same places and
reports k; an exception inside the kernel is caught by the wrapper, which reads k from the
kernel's progress counter.

Scope (:func:`unsupported_reason`): E5, estimator "observer", plant "six_dof", case
"doublet" (ramped or step), no ``component`` overrides; any assumed-model scaling or
perturbation, observer gains and γ, ``estimator_nu``, ``law_rates``, noise and ``tf_s``.
Other loops run the reference. Without numba (``GHV_ROS_NO_NUMBA=1``) the kernel runs as
plain Python with the same numbers, slower than the reference.

Units: ft, s, rad inside; the metrics in deg (deg/s).
"""

from __future__ import annotations

import math

import numpy as np

from ghv_ros.analysis.metrics import ise
from ghv_ros.estimation.longitudinal_observer import LongitudinalObserver
from ghv_ros.estimation.observer_gains import MAX_RK4_SUBSTEPS
from ghv_ros.models._jit import njit
from ghv_ros.models.atmosphere import us76_kernel
from ghv_ros.models.ghv.plant_loop import plant_loop_kernel
from ghv_ros.models.ghv.state import ALPHA, BETA, H, P, PHI, PSI, Q, R, THETA, VT
from ghv_ros.models.ghv.vehicle import EARTH_RADIUS_FT, G0_FPS2
from ghv_ros.scenarios.profiles import Doublet, RampedDoublet
from ghv_ros.sim import observer_loops as ol

__all__ = ["unsupported_reason", "run_summary", "run_signals", "summary_metrics", "SUMMARY_KEYS"]

DEG = math.pi / 180.0
#: the metrics :func:`run_summary` returns (those of ``LoopResult.metrics`` the E6 tables use)
SUMMARY_KEYS = ("n_samples", "diverged", "diverged_at_s", "alpha_rms", "ise_alpha",
                "ise_theta", "ise_q", "ise_q_meas")
#: sensor channels of the E5 loop, in the sensor model's order
SENSOR_CHANNELS = ("airspeed", "phi", "theta", "psi", "p", "q", "r", "altitude")
_STATE_OF_CHANNEL = (VT, PHI, THETA, PSI, P, Q, R, H)

#: exponents of the reference's ``x ** k``, read at run time (module docstring)
_POW = np.array([1.0, 2.0, 3.0])

# -- the kernel's settings: one numpy record (numba reads its fields by name) --------------
_FLOATS = (
    "period_s", "lim45",
    # θ*d doublet (RampedDoublet or Doublet) and the trim θ it is added to
    "prof_ramped", "amp", "start", "width", "ramp", "theta_trim",
    # vehicle (known exactly)
    "S", "cbar", "mass", "ct_max", "thrust_max", "xt", "zt",
    # assumed coefficients
    "CL0", "CL1", "CD0", "CD1", "CD2", "Cm0", "Cm1", "Cm2", "Cm3", "Cmq", "Cmdb", "Iy",
    # observer: γ, α̂(0), α̃0,max, h1VT, the constant parts of (4.97), (4.110), (4.111) as the
    # reference writes them
    "o_gamma", "o_alpha0", "o_a_err0", "o_g00", "o_dCD1", "o_CD2p", "o_B2", "o_B3",
    "o_Iy_low", "o_dgbar", "o_vtmin2", "o_decay_c", "o_m_vtmin", "o_cl0",
    # law: Kq, Kθ, q̄d, T, reference model (aq, bq, Φ, Γd, qm(0)), γ, Δḡq, Îy − ΔĪy, |Ĉmk ± ΔC̄mk|,
    # AlphaBound, projection bound of Ŵ
    "l_kq", "l_ktheta", "l_qlim", "l_dt", "l_am", "l_bm", "l_phi", "l_gd", "l_ym0",
    "l_gamma_tv", "l_dgbar", "l_Iy_low", "l_cb2", "l_cb3",
    "ab_cl0b", "ab_cl1_low", "ab_vtmin2", "ab_m", "ab_S", "ab_m_vtmin", "ab_a0",
    "w_max", "w_onep", "w_eps", "w_tm2",
    # VT PID
    "pid_kp", "pid_ki", "pid_kd", "pid_ts", "pid_min", "pid_max", "pid_trim", "pid_tau",
    "vt_cmd", "thr_trim",
)
_INTS = (
    "n",          # samples
    "n_plant",    # plant steps per sample
    "n_delay",    # input delay, samples
    "nu_mode",    # the ν the observer gets: 0 none, 1 ν, 2 ν1
    "law_est",    # 1: the law uses the observer's q̂, 0: the measured q
    "o_n_min",    # RK4 sub-steps per sample, at least
    "o_n_max",    # ... and at most (MAX_RK4_SUBSTEPS)
)
SETTINGS_DTYPE = np.dtype([(n, np.float64) for n in _FLOATS] + [(n, np.int64) for n in _INTS])
_NU_MODES = {"none": 0, "nu": 1, "nu1": 2}
# progress: sample being computed, 1 if a check stopped the loop
_P_K, _P_STOPPED = 0, 1


# -- scalar pieces, each the reference's expression ------------------------------------------
@njit
def _pymax(a, b):
    """Python's ``max(a, b)``: ``b`` only if it is larger (a tie or a NaN ``a`` keeps ``a``)."""
    return b if b > a else a


@njit
def _pymin(a, b):
    """Python's ``min(a, b)``."""
    return b if b < a else a


@njit
def _gravity(h, pw):
    """g of both assumed models, ``G0_FPS2 * (EARTH_RADIUS_FT / (EARTH_RADIUS_FT + h)) ** 2``."""
    return G0_FPS2 * (EARTH_RADIUS_FT / (EARTH_RADIUS_FT + h)) ** pw[1]


@njit
def _thrust(c, throttle, qbar):
    """``GhvVehicle.thrust_lbf`` (= ``LongitudinalBatch.thrust``), lbf."""
    th = _pymin(_pymax(throttle, 0.0), 1.0)
    return _pymin(th * c.ct_max * qbar, c.thrust_max)


@njit
def _theta_offset(c, tp, vp, t):
    """The doublet's value at t (``RampedDoublet.__call__`` / ``Doublet.__call__``), rad."""
    if c.prof_ramped > 0.5:
        if t <= tp[0] or t >= tp[5]:
            return 0.0
        for i in range(5):
            if tp[i] <= t < tp[i + 1]:
                return vp[i] + (vp[i + 1] - vp[i]) * (t - tp[i]) / (tp[i + 1] - tp[i])
        return 0.0
    s = t - c.start
    if 0.0 <= s < c.width:
        return c.amp
    if c.width <= s < 2.0 * c.width:
        return -c.amp
    return 0.0


@njit
def _observer_rhs(c, gains, pw, z, y, innov, rho, g, qbar, tq, hdot, nu, nu2, out):
    """``LongitudinalObserver._rhs`` with every channel measured: d/dt [V̂T, θ̂, α̂, q̂, a]
    into ``out``; returns (H_VT1, H_q1) of (4.113)-(4.114)."""
    vt_hat, th_hat, al_hat, q_hat, a = z[0], z[1], z[2], z[3], z[4]
    vt, th, q = y[0], y[1], y[2]
    innov[0] = vt - vt_hat
    innov[1] = th - th_hat
    innov[2] = q - q_hat
    corr = np.dot(gains, innov)
    am = _pymax(a, 0.0)
    m = c.mass
    # _eta_bars(α̂, max(a, 0), q̄, ν2): η̄VT (4.110), η̄q (4.111)
    qs = qbar * c.S
    eta_vt = qs / m * (c.o_dCD1 * am + c.o_CD2p * am * am - c.CD2 * al_hat * al_hat)
    qsc = qs * c.cbar
    s = 0.0
    s += c.o_B2 * (abs(al_hat) ** pw[1] + am ** pw[1])
    s += c.o_B3 * (abs(al_hat) ** pw[2] + am ** pw[2])
    poly = c.Cm1 * al_hat ** pw[0]
    poly = poly + c.Cm2 * al_hat ** pw[1]
    poly = poly + c.Cm3 * al_hat ** pw[2]
    eta_q = qsc / c.o_Iy_low * s + c.o_dgbar * abs(-qsc / c.Iy * poly + nu2)
    gam = c.o_gamma
    h_vt1 = -gam * eta_vt * eta_vt  # (4.113)
    h_q1 = -2.5 * gam * eta_q * eta_q  # (4.114)
    # LongitudinalBatch.xdot, row 0 at [VT, θ̂, α̂, q̂] (4.71), row 1 at [VT, θ, α̂, q̂] (4.81),
    # row 2 at xc = [VT, θ, α̂, q]: f̂q + ĝq u of (4.86)
    sa, ca = math.sin(al_hat), math.cos(al_hat)
    a2 = al_hat * al_hat
    a3 = a2 * al_hat
    d00 = (tq * ca / m - (c.CD0 + c.CD1 * al_hat + c.CD2 * a2) * qs / m
           - g * math.sin(th_hat - al_hat))
    d12 = (-(c.CL0 + c.CL1 * al_hat) * qs + m * g * math.cos(th - al_hat)
           - tq * sa) / (m * vt) + q_hat
    cm = (c.Cm0 + c.Cm1 * al_hat + c.Cm2 * a2 + c.Cm3 * a3 + c.Cmdb
          + c.cbar / (2.0 * vt) * c.Cmq * q)
    d23 = (c.zt * tq + qs * c.cbar * cm + qs * hdot) / c.Iy
    out[0] = d00 + corr[0] + h_vt1 * (vt_hat - vt)  # (4.71)
    out[1] = q_hat + corr[1]  # (4.77)
    out[2] = d12 + corr[2]  # (4.81)
    out[3] = d23 - nu + corr[3] + h_q1 * (q_hat - q)  # (4.86) through the assumed model
    # _a_dot(max(a, 0), VT, q, q̄, h, δth): (4.97)-(4.99)
    qbar_min = 0.5 * rho * c.o_vtmin2
    decay = c.o_decay_c * qbar_min * c.S / c.o_m_vtmin
    f_bar = (abs(c.o_cl0) * qbar * c.S + m * g + tq) / (m * vt)
    out[4] = -decay * am + f_bar + abs(q)
    return h_vt1, h_q1


@njit
def _rk4_substeps(dt, n_min, rate, n_max):
    """``observer_gains.n_rk4_substeps``."""
    if not math.isfinite(rate):
        return n_max
    need = abs(rate) * dt / 1.0
    if need > n_max:
        return n_max
    return min(max(n_min, int(math.ceil(need)), 1), n_max)


@njit
def _project_w(w, yw, gamma_w, c, dt):
    """``euler_projection_step`` of Ŵ (one column): Π_Ω1(Ŵ + T ΓW Proj(Ŵ, y)), in place."""
    gy = np.dot(gamma_w, yw)
    hval = (np.dot(c.w_onep * w, w) - c.w_tm2) / (c.w_eps * c.w_tm2)
    rate = gy
    if not hval <= 0.0:  # as proj: "if hval <= 0: return gy" (a NaN goes on)
        grad = 2.0 * c.w_onep * w / (c.w_eps * c.w_tm2)
        outward = np.dot(grad, gy)
        if not outward <= 0.0:
            g_grad = np.dot(gamma_w, grad)
            rate = gy - g_grad * (outward * hval / np.dot(grad, g_grad))
    for i in range(w.size):
        w[i] = w[i] + dt * rate[i]
    norm = math.sqrt(np.dot(w, w))
    if norm > c.w_max:
        f = c.w_max / norm
        for i in range(w.size):
            w[i] *= f


@njit
def _loop_kernel(c, gains, gamma_w, h1, tp, vp, pw, noise, std, bias, surf0,
                 coef, slot, p_alpha, p_mach, p_clbv, bounds, prm, lp, phi, gam, act_n_sub,
                 x, exo, pulses, act_pos, act_rate, fifo, p_ints, flags, sig, progress):
    """The loop of ``observer_loops.simulate`` for E5 with the observer (module docstring).

    In/out: ``x`` and the plant arrays (advanced in place), ``sig`` (4, n) the error signals
    per sample, ``progress`` [sample, stopped]."""
    n, n_plant, nd, nu_mode, law_est = c.n, c.n_plant, c.n_delay, c.nu_mode, c.law_est == 1
    T, lim = c.period_s, c.lim45  # lim: the ±45 deg of simulate's α, β checks
    m, S, cbar, Iy = c.mass, c.S, c.cbar, c.Iy
    # AppliedInputHistory, oldest first: surfaces, throttle, ν, ν2 of the law's samples
    h_s = np.empty((nd + 1, 4))
    h_thr = np.empty(nd + 1)
    h_nu = np.zeros(nd + 1)
    h_nu2 = np.zeros(nd + 1)
    for i in range(nd + 1):
        h_s[i, :] = surf0
        h_thr[i] = c.thr_trim
    ym = np.empty(std.size)
    y = np.empty(3)
    innov = np.empty(3)
    z = np.empty(5)
    zs = np.empty(5)
    k1 = np.empty(5)
    k2 = np.empty(5)
    k3 = np.empty(5)
    k4 = np.empty(5)
    surf = np.empty(4)
    gq = np.empty(4)
    u = np.empty(4)
    cmd = np.empty(4)
    ftv = np.zeros(3)
    w = np.zeros(6)
    b = np.empty(6)
    yw = np.empty(6)
    t_prev = 0.0
    offset = 0.0          # PitchRateCommand: θd − θ*d
    qm_next = c.l_ym0     # ReferenceModel: qm at the next sample
    a_bound = c.ab_a0     # AlphaBound: a(t)
    pid_i, pid_d, vt_prev = 0.0, 0.0, 0.0
    for k in range(n):
        progress[_P_K] = k
        t = k * T
        # _check_state
        finite = True
        for i in range(12):
            finite = finite and math.isfinite(x[i])
        if not (finite and 1000.0 < x[VT] < 20000.0 and -10_000.0 < x[H] < 250_000.0
                and not (abs(x[ALPHA]) > lim or abs(x[BETA]) > lim)):
            progress[_P_STOPPED] = 1
            return
        # SensorModel.measure: x + bias + σ n
        for j in range(std.size):
            ym[j] = x[_STATE_OF_CHANNEL[j]] + bias[j] + std[j] * noise[k, j]
        # (the estimator and the law use VT, θ, q, h; φ, ψ, p, r only fill x̂, finite)
        vt_m, th_m, q_m, h_m = ym[0], ym[2], ym[5], ym[7]
        # what the estimator is given (AppliedInputHistory.applied), split_input's check
        for j in range(4):
            surf[j] = h_s[0, j]
        thr_a = h_thr[nd]
        nu_o = h_nu[0] if nu_mode != 0 else 0.0
        nu2_o = h_nu2[0] if nu_mode != 0 else 0.0
        ok = math.isfinite(thr_a)
        for j in range(4):
            ok = ok and math.isfinite(surf[j])
        if not ok:
            progress[_P_STOPPED] = 1
            return
        # -- LongitudinalObserver.step ---------------------------------------------------
        y[0], y[1], y[2] = vt_m, th_m, q_m
        rho = us76_kernel(h_m)[0]
        g = _gravity(h_m, pw)
        if k == 0:
            z[0], z[1], z[2], z[3] = y[0], y[1], c.o_alpha0, y[2]
            z[4] = abs(c.o_alpha0) + c.o_a_err0  # (4.98)
        else:
            qbar_o = 0.5 * rho * vt_m * vt_m
            tq = _thrust(c, thr_a, qbar_o)
            hdot = np.dot(h1, surf)
            h_vt1, h_q1 = _observer_rhs(c, gains, pw, z, y, innov, rho, g, qbar_o, tq, hdot,
                                        nu_o, nu2_o, k1)
            n_rk = _rk4_substeps(t - t_prev, c.o_n_min,
                                 _pymax(abs(h_vt1 - c.o_g00), abs(h_q1) + 20.0), c.o_n_max)
            dt = (t - t_prev) / n_rk
            for i in range(n_rk):
                if i:
                    _observer_rhs(c, gains, pw, z, y, innov, rho, g, qbar_o, tq, hdot, nu_o,
                                  nu2_o, k1)
                for j in range(5):
                    zs[j] = z[j] + 0.5 * dt * k1[j]
                _observer_rhs(c, gains, pw, zs, y, innov, rho, g, qbar_o, tq, hdot, nu_o,
                              nu2_o, k2)
                for j in range(5):
                    zs[j] = z[j] + 0.5 * dt * k2[j]
                _observer_rhs(c, gains, pw, zs, y, innov, rho, g, qbar_o, tq, hdot, nu_o,
                              nu2_o, k3)
                for j in range(5):
                    zs[j] = z[j] + dt * k3[j]
                _observer_rhs(c, gains, pw, zs, y, innov, rho, g, qbar_o, tq, hdot, nu_o,
                              nu2_o, k4)
                for j in range(5):
                    z[j] = z[j] + dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j])
        t_prev = t
        # the estimate x̂ (fill_full_state) and simulate's range check on it
        if not (math.isfinite(z[0]) and math.isfinite(z[1]) and math.isfinite(z[2])
                and math.isfinite(z[3]) and abs(z[2]) < lim):
            progress[_P_STOPPED] = 1
            return
        al_hat, q_hat = z[2], z[3]
        q_law = q_hat if law_est else q_m
        if not vt_m > 0.0:  # AssumedModelLongitudinal._check
            progress[_P_STOPPED] = 1
            return
        # -- ObserverBasedNdiComponent.step: command, VT PID, law ---------------------------
        v_off = _theta_offset(c, tp, vp, t)
        rate_off = 0.0
        if c.prof_ramped > 0.5:  # profile_rate: forward difference, h = 1e-6 s
            rate_off = (_theta_offset(c, tp, vp, t + 1e-6) - v_off) / 1e-6
        th_star, th_star_dot = c.theta_trim + v_off, rate_off
        # VtPid.step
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
        # ObserverBasedNDILongitudinal.step at xc = [VT, θ, α̂, q, h] (4.29)
        qbar = 0.5 * rho * vt_m * vt_m
        ft = _thrust(c, throttle, qbar)
        mt1 = c.zt * ft - c.xt * 0.0  # (r_T × [FT, 0, 0])_y as np.cross
        theta_d = th_star + offset  # PitchRateCommand.step (4.39)-(4.42)
        e_theta = theta_d - th_m
        demand = th_star_dot + c.l_ktheta * e_theta
        if demand > c.l_qlim:
            q_d, theta_d_dot = c.l_qlim, -c.l_ktheta * e_theta
        elif demand < -c.l_qlim:
            q_d, theta_d_dot = -c.l_qlim, -c.l_ktheta * e_theta
        else:
            q_d, theta_d_dot = demand, th_star_dot
        offset += c.l_dt * (theta_d_dot - th_star_dot)
        qm = qm_next  # ReferenceModel.step (4.32)
        qm_dot = c.l_am * qm + c.l_bm * q_d
        qm_next = c.l_phi * qm + c.l_gd * q_d
        e_q = qm - q_law  # (4.33)
        qsc = qbar * S * cbar  # pitch_basis (4.57) / Îy
        b[0] = mt1 / Iy
        b[1] = qsc / Iy
        b[2] = qsc * cbar * q_law / (2.0 * vt_m) / Iy
        b[3] = qsc * al_hat / Iy
        b[4] = qsc * al_hat ** pw[1] / Iy
        b[5] = qsc * al_hat ** pw[2] / Iy
        nu = np.dot(w, b)  # (4.59)
        nu2 = np.dot(w[3:], b[3:])  # (4.61)
        nu1 = nu - nu2
        rho_l = 2.0 * qbar / (vt_m * vt_m)
        ftv[0] = ft
        a_now = a_bound  # AlphaBound.step (4.96)-(4.99)
        kk = c.ab_cl1_low * 0.5 * rho_l * c.ab_vtmin2 * c.ab_S / c.ab_m_vtmin
        vv = (c.ab_cl0b * qbar * c.ab_S + c.ab_m * g + math.sqrt(np.dot(ftv, ftv))) / (
            c.ab_m * vt_m) + abs(q_law)
        e = math.exp(-kk * c.l_dt)
        a_bound = e * a_bound + (1.0 - e) / kk * vv
        # eta_bar (4.111)
        first = 0.0 + c.l_cb2 * abs(al_hat ** pw[1] + a_now ** pw[1])
        first = first + c.l_cb3 * abs(al_hat ** pw[2] + a_now ** pw[2])
        first = qsc / c.l_Iy_low * first
        poly = c.Cm1 * al_hat ** pw[0]
        poly = poly + c.Cm2 * al_hat ** pw[1]
        poly = poly + c.Cm3 * al_hat ** pw[2]
        eta = first + c.l_dgbar * abs(-qsc / Iy * poly + nu2)
        k_q1 = 5.0 * c.l_gamma_tv * eta ** pw[1]  # (4.115)
        # f̂q (4.49) with Cm_prime's Horner sum (numpy polyval)
        cq0 = (mt1 + qbar * S * cbar * (c.Cm0 + c.Cmdb)) / Iy
        pv = c.Cm3 + al_hat * 0.0
        pv = c.Cm2 + pv * al_hat
        pv = c.Cm1 + pv * al_hat
        pv = c.Cm0 + pv * al_hat
        rest = pv - c.Cm0 + cbar / (2.0 * vt_m) * c.Cmq * q_law
        f_q = cq0 + qbar * S * cbar / Iy * rest
        pseudo = -f_q + qm_dot + (c.l_kq + k_q1) * e_q + e_theta + nu
        for j in range(4):  # ĝq (4.14), u = ĝq⁺ v (4.48)
            gq[j] = qbar * S * h1[j] / Iy
        gg = np.dot(gq, gq)
        for j in range(4):
            u[j] = gq[j] * (pseudo / gg)
        obs = 2.0 * (q_hat - q_law)  # (4.64)
        for j in range(6):
            yw[j] = b[j] * (e_q + obs)
        _project_w(w, yw, gamma_w, c, c.l_dt)
        # -- simulate: the rows of the E6 metrics, the history, the plant --------------------
        sig[0, k] = al_hat - x[ALPHA]  # α̂ − α
        sig[1, k] = theta_d - x[THETA]  # eθ = θd − θ (4.34)
        sig[2, k] = qm - x[Q]          # eq = qm − q (4.33)
        sig[3, k] = e_q                # the law's eq
        for i in range(nd):
            h_s[i, :] = h_s[i + 1, :]
            h_thr[i] = h_thr[i + 1]
            h_nu[i] = h_nu[i + 1]
            h_nu2[i] = h_nu2[i + 1]
        h_s[nd, :] = u
        h_thr[nd] = throttle
        h_nu[nd] = nu1 if nu_mode == 2 else nu
        h_nu2[nd] = nu2
        ok = True  # FusedGhvPlant.set_command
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
def unsupported_for(p, experiment: str) -> str | None:
    """Why a loop kernel for ``experiment`` ("E5" here, "E7" in ``observer_loop_kernel_6dof``)
    cannot fly the loop of ``p`` (LoopParams), or None if it can: the Monte Carlo episodes only."""
    if p.experiment != experiment:
        return f"experiment {p.experiment} ({experiment} only)"
    if p.estimator != "observer":
        return f"estimator {p.estimator!r} (the nonlinear observer only)"
    if p.plant != "six_dof":
        return f"plant {p.plant!r} (the fused six_dof plant only)"
    if (p.case or "") != "doublet":
        return f"case {p.case!r} (the Monte Carlo doublet only)"
    if p.component:
        return "component overrides"
    return None


def unsupported_reason(p) -> str | None:
    """Why the kernel cannot fly the loop of ``p`` (LoopParams), or None if it can."""
    return unsupported_for(p, "E5")


def _settings(p, comp, est, n: int, n_plant: int):
    """The kernel's settings record (:data:`SETTINGS_DTYPE`), read from the reference objects
    ``simulate`` builds."""
    obs = est.est
    law = comp.law
    cf = law.assumed.coeffs
    v = law.assumed.known.vehicle
    d = obs._d
    prof = comp.config.theta_profile
    ab = law.alpha_bound
    wb = law.estimates.w_bounds[0]
    pid = comp.pid
    ref = law.reference
    val = {
        "period_s": comp.period_s, "lim45": 45 * DEG,
        "prof_ramped": 1.0 if isinstance(prof, RampedDoublet) else 0.0,
        "amp": prof.amplitude, "start": prof.start, "width": prof.width,
        "ramp": getattr(prof, "ramp", 0.0), "theta_trim": float(comp.trim.x[THETA]),
        "S": v.S_ft2, "cbar": v.c_ft, "mass": v.mass_slug, "ct_max": v.ct_max_ft2,
        "thrust_max": v.thrust_max_lbf, "xt": v.thrust_point_ft[0],
        "zt": float(v.thrust_point_ft[2]),
        "CL0": cf.CL[0], "CL1": cf.CL[1], "CD0": cf.CD[0], "CD1": cf.CD[1], "CD2": cf.CD[2],
        "Cm0": cf.Cm[0], "Cm1": cf.Cm[1], "Cm2": cf.Cm[2], "Cm3": cf.Cm[3], "Cmq": cf.Cmq,
        "Cmdb": cf.Cm_delta_bar, "Iy": cf.Iy,
        "o_gamma": obs.config.gamma, "o_alpha0": obs.config.alpha0_rad,
        "o_a_err0": obs.config.alpha_tilde0_max_rad,
        "o_g00": obs.gains[0, 0], "o_dCD1": d.get("CD1", 0.0),
        "o_CD2p": cf.CD[2] + d.get("CD2", 0.0),
        "o_B2": abs(cf.Cm[2] + d.get("Cm2", 0.0) * math.copysign(1.0, cf.Cm[2])),
        "o_B3": abs(cf.Cm[3] + d.get("Cm3", 0.0) * math.copysign(1.0, cf.Cm[3])),
        "o_Iy_low": cf.Iy - obs._dIy, "o_dgbar": obs.config.delta_g_bar,
        "o_vtmin2": obs.config.vt_min_fps ** 2, "o_decay_c": abs(cf.CL[1] - d.get("CL1", 0.0)),
        "o_m_vtmin": obs._m * obs.config.vt_min_fps,
        "o_cl0": cf.CL[0] + d.get("CL0", 0.0) * math.copysign(1.0, cf.CL[0]),
        "l_kq": law.k_q, "l_ktheta": law.command.k_theta, "l_qlim": law.command.q_limit,
        "l_dt": law.dt, "l_am": ref.Am[0, 0], "l_bm": ref.Bm[0, 0], "l_phi": ref.Phi[0, 0],
        "l_gd": ref.Gamma_d[0, 0], "l_ym0": ref.ym[0], "l_gamma_tv": law.gamma_tv,
        "l_dgbar": law.delta_g_bar, "l_Iy_low": cf.Iy - law.dIy,
        "l_cb2": law.cm_bound[0], "l_cb3": law.cm_bound[1],
        "ab_cl0b": ab.cl0_bound, "ab_cl1_low": ab.cl1_low, "ab_vtmin2": ab.vt_min ** 2,
        "ab_m": ab.m, "ab_S": ab.S, "ab_m_vtmin": ab.m * ab.vt_min, "ab_a0": ab.a,
        "w_max": wb.theta_max, "w_onep": 1.0 + wb.epsilon, "w_eps": wb.epsilon,
        "w_tm2": wb.theta_max ** 2,
        "pid_kp": pid.kp, "pid_ki": pid.ki, "pid_kd": pid.kd, "pid_ts": pid.sample_time_s,
        "pid_min": pid.throttle_min, "pid_max": pid.throttle_max,
        "pid_trim": pid.throttle_trim, "pid_tau": pid.derivative_filter_s,
        "vt_cmd": comp.vt_cmd_fps, "thr_trim": float(comp.trim.u[4]),
    }
    val.update({"n": n, "n_plant": n_plant, "n_delay": est.config.input_delay_samples,
                "nu_mode": _NU_MODES[est.config.use_nu],
                "law_est": int(p.law_rates == "estimated"),
                "o_n_min": int(obs.config.n_substeps), "o_n_max": MAX_RK4_SUBSTEPS})
    if set(val) != set(SETTINGS_DTYPE.names):
        raise AssertionError(f"settings layout: {sorted(set(SETTINGS_DTYPE.names) ^ set(val))}")
    rec = np.zeros(1, dtype=SETTINGS_DTYPE)
    for name in SETTINGS_DTYPE.names:
        rec[name] = val[name]
    return rec.view(np.recarray)[0]  # a numpy.record: fields by attribute, also in Python


def _profile_points(prof) -> tuple[np.ndarray, np.ndarray]:
    """The corner times and values of a RampedDoublet, as ``RampedDoublet.__call__`` builds
    them (zeros for a step Doublet)."""
    if not isinstance(prof, RampedDoublet):
        return np.zeros(6), np.zeros(6)
    pts = prof.corners()
    return np.array([p[0] for p in pts]), np.array([p[1] for p in pts])


def run_summary(p) -> dict:
    """Fly the loop of ``p`` (LoopParams, :func:`unsupported_reason` None) in the kernel and
    return :data:`SUMMARY_KEYS` of its metrics, equal to ``run_loop(p).metrics()``'s."""
    return summary_metrics(*run_signals(p))


def run_signals(p) -> tuple[np.ndarray, float, float | None]:
    """Fly the loop of ``p`` in the kernel: (the error signals (4, k) — α̂ − α, eθ, eq, the
    law's eq; rad, rad/s — of the k samples flown, T s, the divergence time s or None)."""
    reason = unsupported_reason(p)
    if reason is not None:
        raise ValueError(f"the compiled E5 observer loop cannot fly this run: {reason}")
    comp = ol._component(p)
    prof = comp.config.theta_profile
    if type(prof) not in (RampedDoublet, Doublet):
        raise ValueError(f"θ*d profile {type(prof).__name__}: RampedDoublet or Doublet only")
    tr = comp.trim
    fp = ol.loop_plant(p, tr)  # FusedGhvPlant: the kernel requires the 6-DOF plant
    sensors = ol._sensor_model(p, six=False)
    if sensors.channels != SENSOR_CHANNELS:
        raise ValueError(f"sensor channels {sensors.channels}, expected {SENSOR_CHANNELS}")
    est = ol._estimator(p, comp, fp.x)
    obs = est.est
    if not isinstance(obs, LongitudinalObserver):
        raise ValueError("the estimator is not the longitudinal observer")
    T = comp.period_s
    n = int(round(p.tf_s / T))
    n_sub = int(round(T / ol.PLANT_DT))
    c = _settings(p, comp, est, n, n_sub)
    tp, vp = _profile_points(prof)
    noise = sensors.rng.standard_normal((n, len(sensors.channels)))
    mdl, act = fp.model, fp.actuators
    sig = np.full((4, n), np.nan)
    progress = np.zeros(2, dtype=np.int64)
    gains = np.ascontiguousarray(obs.gains, dtype=float)
    gamma_w = np.ascontiguousarray(comp.law.estimates.gamma_w, dtype=float)
    h1 = np.ascontiguousarray(comp.law.assumed.coeffs.H[1], dtype=float)
    stopped = False
    try:
        _loop_kernel(c, gains, gamma_w, h1, tp, vp, _POW, noise,
                     np.ascontiguousarray(sensors._std), np.ascontiguousarray(sensors._bias),
                     np.ascontiguousarray(tr.u[:4], dtype=float), *mdl._tables, mdl._prm,
                     fp._lp, fp._phi, fp._gam, fp._n_sub, fp.x, mdl._exo, fp._pulses,
                     act.position, act.rate, fp._fifo, fp._ints, fp._flags, sig, progress)
        stopped = bool(progress[_P_STOPPED])
    except (ValueError, ArithmeticError):  # what simulate catches (module docstring)
        stopped = True
    k = int(progress[_P_K]) if stopped else n
    return sig[:, :k], T, (k * T if stopped else None)


def _rms(v) -> float:
    v = np.asarray(v, float)
    return float(np.sqrt(np.mean(v * v))) if v.size else math.nan


def summary_metrics(sig: np.ndarray, T: float, diverged_at_s: float | None) -> dict:
    """:data:`SUMMARY_KEYS` from the kernel's error signals (rad, rad/s; shape (4, k)), with
    the expressions of ``LoopResult.metrics``."""
    k = sig.shape[1]
    out = {"n_samples": k, "diverged": diverged_at_s is not None,
           "diverged_at_s": diverged_at_s}
    if k == 0:
        return out
    alpha = sig[0] / DEG
    theta = sig[1] / DEG
    q = sig[2] / DEG
    out["alpha_rms"] = _rms(alpha)
    t = np.arange(k) * T  # the sample instants, as LoopResult.t
    for name, e in (("alpha", alpha), ("theta", theta), ("q", q)):
        out[f"ise_{name}"] = ise(t, e)
    out["ise_q_meas"] = ise(t, sig[3] / DEG)
    return out
