"""α̂, β̂ accuracy of the observers and the EnKF on recorded stabilised truth runs (E5, E7).

The open-loop GHV is unstable, so the truth runs use a test-only LQR attitude stabiliser on
the linearisation at the Mach 6 / 80,000 ft trim (as test_vt_pid.py) and the VT PID on
throttle; the inputs are recorded at 100 Hz and fed, with seeded noisy measurements
(σ(VT, p, q, r) of E5/E7; Φ, θ exact as the text assumes; altitude noise-free since q̄ is
"known"), to each estimator. Maneuvers (shortened to 16 s): E5-like θ ramp-hold-return
(reference +8.5 deg over 3 s, hold 6 s), E7-like 15 deg roll ramp-hold-return then a 5 deg
pitch ramp-hold-return. The estimators use the assumed model fitted to the truth and then
perturbed within Table 4.1 / 5.1 (seed 1), except the pure moment-bias terms (Cm0, C̄m,δ,
Cl0, Cn0): a bias in the pitch moment is indistinguishable from an α offset through Ĉm1
(0.018 of C̄m,δ is ~14 deg of α) and is what the adaptive weight W2 of (4.56) absorbs in
the closed loop; without the controller's ν these runs cannot recover it.

``accuracy_table()`` is also called by benchmarks/bench_estimation.py to print the numbers.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest
from scipy.linalg import solve_continuous_are

from ghv_ros.estimation.enkf import EnkfConfig, EnsembleKalmanFilter, experiment_noise
from ghv_ros.estimation.longitudinal_observer import (LongitudinalObserver,
                                                      LongitudinalObserverConfig)
from ghv_ros.estimation.six_dof_observer import SixDofObserver, SixDofObserverConfig
from ghv_ros.models.ghv.assumed_model import (TABLE_4_1, TABLE_5_1, assumed_models_at_trim,
                                              perturbed)
from ghv_ros.models.ghv.six_dof import Ghv6Dof
from ghv_ros.models.ghv.trim import linearize, trim_level
from ghv_ros.models.ghv.vt_pid import ghv_vt_pid
from ghv_ros.models.sensors import SensorConfig, SensorModel

D2R = math.pi / 180.0
DT = 0.01
T_END = 16.0
NOISE = {"low": (7.07, 0.1), "high": (10.0, 0.5)}  # σ(VT) ft/s, σ(p, q, r) deg/s
NAMES = ("airspeed", "phi", "theta", "psi", "beta", "alpha", "p", "q", "r", None, None,
         "altitude")
BIAS_TERMS = ("Cm0", "Cm_delta_bar", "Cl0", "Cn0")


def _ramp_hold(t, amp, t0, t_ramp, t_hold):
    if t < t0:
        return 0.0
    if t < t0 + t_ramp:
        return amp * (t - t0) / t_ramp
    if t < t0 + t_ramp + t_hold:
        return amp
    if t < t0 + 2 * t_ramp + t_hold:
        return amp * (1.0 - (t - t0 - t_ramp - t_hold) / t_ramp)
    return 0.0


@functools.lru_cache(maxsize=None)
def truth_run(case: str):
    """(trim, X (n+1, 12) at the samples, U (n, 5) held over each interval)."""
    six = Ghv6Dof()
    tr = trim_level(6.0, 80_000.0, six)
    a, b = linearize(six, tr.x, tr.u)
    idx = [1, 2, 4, 5, 6, 7, 8]  # φ, θ, β, α, p, q, r
    ar, br = a[np.ix_(idx, idx)], b[np.ix_(idx, range(4))]
    k = br.T @ solve_continuous_are(ar, br, np.diag([50, 200, 10, 1, 1, 1, 1.0]),
                                    10.0 * np.eye(4))
    pid = ghv_vt_pid(tr.u[4], sample_time_s=DT)
    n = int(round(T_END / DT))
    x = tr.x.copy()
    xs, us = [x], []
    for i in range(n):
        t = i * DT
        ref = tr.x[idx].copy()
        if case == "E5":
            ref[1] += _ramp_hold(t, 8.5 * D2R, 1.0, 3.0, 6.0)
        else:
            ref[0] += _ramp_hold(t, 15.0 * D2R, 1.0, 2.0, 4.0)
            ref[1] += _ramp_hold(t, 5.0 * D2R, 10.0, 2.0, 3.0)
        u = tr.u.copy()
        u[:4] = np.clip(u[:4] - k @ (x[idx] - ref), -30 * D2R, 30 * D2R)
        u[4] = pid.update(t, tr.x[0], x[0])
        x = six.rk4_steps(t, x, u, 1e-3, 10)
        xs.append(x)
        us.append(u)
    return tr, np.array(xs), np.array(us)


@functools.lru_cache(maxsize=None)
def _assumed(case: str):
    _, m6, ml, _ = assumed_models_at_trim()
    if case == "E5":
        mags = {k: v for k, v in TABLE_4_1.items() if k not in BIAS_TERMS}
        return perturbed(ml, 1, mags, delta_g_bar=0.1)
    mags = {k: v for k, v in TABLE_5_1.items() if k not in BIAS_TERMS}
    return perturbed(m6, 1, mags, delta_g_bar=0.2)


def _estimators(case, noise, x0_truth, enkf_seed=3):
    sv, sw = NOISE[noise]
    model = _assumed(case)
    qf, rf = experiment_noise(case, noise)
    if case == "E5":
        a0 = x0_truth[5] + 0.5 * D2R  # α̂(0) = α(0) + 0.5 deg
        obs = LongitudinalObserver(LongitudinalObserverConfig(alpha0_rad=a0), model)
        x0 = np.array([x0_truth[0], x0_truth[2], a0, x0_truth[7]])
        p0 = np.array([sv, 1e-4, 1.0 * D2R, sw * D2R])  # α̃0,max = 1 deg as 1σ
        cfg = EnkfConfig(model="longitudinal", qf=qf, rf=rf, x0=x0, p0_std=p0, seed=enkf_seed)
    else:
        xa0 = x0_truth[[4, 5]] + np.array([0.1, 0.5]) * D2R  # β̂(0), α̂(0) of E7
        obs = SixDofObserver(SixDofObserverConfig(xa0_rad=tuple(xa0)), model)
        x0 = x0_truth[:9].copy()
        x0[4:6] = xa0
        p0 = np.array([sv, 1e-4, 1e-4, 1e-4, 0.5 * D2R, 1.0 * D2R] + [sw * D2R] * 3)
        cfg = EnkfConfig(model="six_dof", qf=qf, rf=rf, x0=x0, p0_std=p0, seed=enkf_seed)
    enkf = EnsembleKalmanFilter(cfg, model.coeffs, model.known.vehicle)
    return obs, enkf


@functools.lru_cache(maxsize=None)
def estimation_run(case: str, noise: str, sensor_seed: int = 7, enkf_seed: int = 3):
    """Errors x̂ − x of both estimators (deg for the angles), NEES, bounds, per sample."""
    _, X, U = truth_run(case)
    sv, sw = NOISE[noise]
    std = {"airspeed": sv, "p": sw * D2R, "q": sw * D2R, "r": sw * D2R}
    sens = SensorModel(SensorConfig(measured=("airspeed", "attitude", "rates", "altitude"),
                                    std=std, seed=sensor_seed))
    obs, enkf = _estimators(case, noise, X[0], enkf_seed)
    est_idx = [0, 2, 5, 7] if case == "E5" else list(range(9))
    err_o, err_e, nees, bound_ok, meas_vt = [], [], [], [], []
    for k in range(X.shape[0]):
        meas = sens.measure({n: X[k, i] for i, n in enumerate(NAMES) if n})
        u = U[max(k - 1, 0)]
        o = obs.step(k * DT, meas, u)
        e = enkf.step(k * DT, meas, u)
        err_o.append(o.x_hat[[4, 5]] - X[k, [4, 5]])
        err_e.append(e.x_hat[[4, 5]] - X[k, [4, 5]])
        d = enkf.mean() - X[k, est_idx]
        nees.append(float(d @ np.linalg.solve(enkf.covariance(), d)))
        if case == "E5":  # Lemma 4.5.1: |α| <= a(t)
            bound_ok.append(abs(X[k, 5]) <= o.diagnostics["alpha_bound_a_rad"])
        else:  # Lemma 5.5.1: |xa| <= Xa(t)
            bound_ok.append(bool(np.all(np.abs(X[k, [4, 5]]) <= o.diagnostics["xa_bound_rad"])))
        meas_vt.append(meas["airspeed"])
    return {"obs": np.degrees(err_o), "enkf": np.degrees(err_e), "nees": np.array(nees),
            "n_states": len(est_idx), "bound_ok": np.array(bound_ok),
            "meas_vt": np.array(meas_vt), "last_diag": o.diagnostics}


def _stats(err):
    """RMS, peak and RMS over the last quarter of one error history (deg)."""
    q = err[3 * len(err) // 4:]
    return float(np.sqrt(np.mean(err ** 2))), float(np.max(np.abs(err))), \
        float(np.sqrt(np.mean(q ** 2)))


def accuracy_table() -> str:
    lines = ["case noise estimator | alpha: RMS  peak  lastQ-RMS | beta: RMS  peak  lastQ-RMS "
             "(deg) | EnKF mean NEES (expected n)"]
    for case in ("E5", "E7"):
        for noise in ("low", "high"):
            r = estimation_run(case, noise)
            for name in ("obs", "enkf"):
                a = _stats(r[name][:, 1])
                b = _stats(r[name][:, 0]) if case == "E7" else (math.nan,) * 3
                extra = (f" | {np.mean(r['nees']):.2f} ({r['n_states']})"
                         if name == "enkf" else "")
                lines.append(f"{case} {noise:4s} {name:8s} | {a[0]:.3f} {a[1]:.3f} {a[2]:.3f} | "
                             f"{b[0]:.3f} {b[1]:.3f} {b[2]:.3f}{extra}")
    return "\n".join(lines)


@pytest.mark.parametrize("noise", ["low", "high"])
def test_e5_alpha_estimates_bounded_and_converging(noise):
    r = estimation_run("E5", noise)
    rms_o, peak_o, last_o = _stats(r["obs"][:, 1])
    rms_e, peak_e, last_e = _stats(r["enkf"][:, 1])
    # Initial error 0.5 deg; measured (low / high): observer RMS 0.22 / 0.15, last quarter
    # 0.13 / 0.07; EnKF RMS 0.31 / 0.86, peak 0.85 / 2.03.
    assert r["obs"][0, 1] == pytest.approx(0.5, abs=1e-9)
    assert peak_o <= 0.5 + 0.05 and last_o < 0.3 and rms_o < 0.35
    if noise == "low":
        assert peak_e < 1.2 and last_e < 0.5 and rms_e < 0.5
    else:
        assert peak_e < 3.0 and rms_e < 1.3
    assert np.all(r["bound_ok"])  # Lemma 4.5.1 holds along the run
    assert r["last_diag"]["HO_hurwitz"] == 1.0


@pytest.mark.parametrize("noise", ["low", "high"])
def test_e7_alpha_beta_estimates_bounded_and_converging(noise):
    r = estimation_run("E7", noise)
    for name in ("obs", "enkf"):
        rms_b, peak_b, last_b = _stats(r[name][:, 0])
        rms_a, peak_a, last_a = _stats(r[name][:, 1])
        # Initial errors 0.1 deg (β), 0.5 deg (α).
        assert peak_b < 0.5 and last_b < 0.2, (name, peak_b, last_b)
        assert peak_a < 1.2 and rms_a < 0.5 and last_a < 0.6, (name, peak_a, last_a)
    assert np.all(r["bound_ok"])  # Lemma 5.5.1 holds along the run
    assert r["last_diag"]["HO_hurwitz"] == 1.0


def test_enkf_consistency_nees():
    """Mean NEES over a seeded run vs its expected value n for a consistent filter."""
    for case in ("E5", "E7"):
        r = estimation_run(case, "low")
        mean = float(np.mean(r["nees"]))
        n = r["n_states"]
        # Measured: E5 2.1 (n = 4), E7 ~17 (n = 9): the E5 filter is conservative, the E7
        # one moderately over-confident (model error the Qf of (5.145) does not cover).
        assert 0.25 * n < mean < 3.0 * n, (case, mean, n)


def test_same_seed_same_numbers_different_seed_different_noise():
    a = estimation_run("E5", "low")
    b = estimation_run.__wrapped__("E5", "low")
    np.testing.assert_array_equal(a["obs"], b["obs"])
    np.testing.assert_array_equal(a["enkf"], b["enkf"])
    c = estimation_run.__wrapped__("E5", "low", sensor_seed=8, enkf_seed=4)
    assert np.max(np.abs(a["meas_vt"] - c["meas_vt"])) > 1.0
    assert np.max(np.abs(a["enkf"] - c["enkf"])) > 1e-3
