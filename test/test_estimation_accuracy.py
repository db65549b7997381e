"""α̂, β̂ accuracy of the observers and the EnKF on recorded truth runs (E5, E7), open loop.

The truth runs are the E5 and E7 closed loops of :mod:`ghv_ros.sim.observer_loops` with the
truth estimator (the observer-based laws fed the true α, β; seeded Table 4.1 / 5.1 model;
VT and rate noise of the case), recorded at 100 Hz with the input the plant applied over each
sample (the surface command one sample late, as the loop gives it to its estimators). The
estimators under test are then run on seeded noisy measurements of those runs (σ(VT, p, q,
r) of E5/E7; Φ, θ exact as the text assumes; altitude exact since q̄ is "known"), without
any feedback of their estimate. (These runs used an LQR attitude stabiliser until the c.g.
moved to the moment reference centre; on the now stable airframe that stabiliser overshot
the θ ramp to 14 deg and drove α to −3.9 deg, outside the fit range [−1, 12] deg of the
assumed model, with 25 deg of surface: a 2.4 deg α̂ error that measured the fit, not the
estimators.) Maneuvers, 16 s: E5-like θ ramp +8.5 deg over 5 s from 1 s, hold 4 s, back over
5 s (over 3 s the law's Kq1 of (4.115) runs away, measured: 1e5 with α −8.9..16 deg, see
``observer_loops``); E7-like 15 deg roll ramp-hold-return (2 s ramps, 4 s hold) then a 5 deg pitch
ramp-hold-return (2 s, 3 s). The estimators use the assumed model fitted to the truth and
then perturbed within Table 4.1 / 5.1 (seed 1), except the pure moment-bias terms (Cm0,
C̄m,δ, Cl0, Cn0): a bias in the pitch moment is indistinguishable from an α offset through
Ĉm1 (0.018 of C̄m,δ is 16 deg of α at Ĉm1 = −0.063) and is what the adaptive weights absorb
in the closed loop; without the controller's ν these open-loop runs cannot recover it (the
closed-loop tests pass ν, ``test_observer_closed_loop``). The EnKF uses the "consistent" Qf
(``experiment_noise``); its E7 high-noise rate entries are sized for the closed loop on the
filter's own rates, and on the E7 high-noise truth run here (surface commands jittering
~8 deg per sample) they are over-confident: α̂ RMS 0.35 deg, last quarter 0.52 (0.17 / 0.09
with the printed entries), inside the bounds below.

``accuracy_table()`` is also called by benchmarks/bench_estimation.py to print the numbers.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest

from ghv_ros.estimation.enkf import EnkfConfig, EnsembleKalmanFilter, experiment_noise
from ghv_ros.estimation.longitudinal_observer import (LongitudinalObserver,
                                                      LongitudinalObserverConfig)
from ghv_ros.estimation.six_dof_observer import SixDofObserver, SixDofObserverConfig
from ghv_ros.models.ghv.assumed_model import TABLE_4_1, TABLE_5_1, perturbed
from ghv_ros.models.sensors import SensorConfig, SensorModel
from ghv_ros.scenarios.profiles import RampHoldReturn
from ghv_ros.sim.observer_loops import LoopParams, _component, models_at_trim, simulate

D2R = math.pi / 180.0
DT = 0.01
T_END = 16.0
NOISE = {"low": (7.07, 0.1), "high": (10.0, 0.5)}  # σ(VT) ft/s, σ(p, q, r) deg/s
NAMES = ("airspeed", "phi", "theta", "psi", "beta", "alpha", "p", "q", "r", None, None,
         "altitude")
BIAS_TERMS = ("Cm0", "Cm_delta_bar", "Cl0", "Cn0")


@functools.lru_cache(maxsize=None)
def truth_run(case: str):
    """(trim, X (n, 12) truth at the samples, U (n, 5) input applied over the interval that
    ends at each sample)."""
    if case == "E5":
        over = {"theta_profile": RampHoldReturn(8.5 * D2R, 1.0, 5.0, 4.0)}
    else:
        over = {"roll_profile": RampHoldReturn(15.0 * D2R, 1.0, 2.0, 4.0),
                "pitch_profile": RampHoldReturn(5.0 * D2R, 10.0, 2.0, 3.0)}
    p = LoopParams(experiment=case, estimator="truth", tf_s=T_END, plant="six_dof",
                   component=over, sensor_seed=5)
    res = simulate(_component(p), p)
    assert not res.diverged, res.divergence
    x, surf, thr = res.rows["x"], res.rows["surfaces"], res.rows["throttle"][:, 0]
    n = x.shape[0]
    u = np.empty((n, 5))
    for k in range(n):  # the loop's convention: command of k − 2 (input delay), throttle k − 1
        u[k, :4] = surf[k - 2] if k >= 2 else models_at_trim()[0].u[:4]
        u[k, 4] = thr[k - 1] if k >= 1 else models_at_trim()[0].u[4]
    return models_at_trim()[0], x, u


@functools.lru_cache(maxsize=None)
def _assumed(case: str):
    _, m6, ml, _ = models_at_trim()
    if case == "E5":
        mags = {k: v for k, v in TABLE_4_1.items() if k not in BIAS_TERMS}
        return perturbed(ml, 1, mags, delta_g_bar=0.1)
    mags = {k: v for k, v in TABLE_5_1.items() if k not in BIAS_TERMS}
    return perturbed(m6, 1, mags, delta_g_bar=0.2)


def _estimators(case, noise, x0_truth, enkf_seed=3):
    sv, sw = NOISE[noise]
    model = _assumed(case)
    qf, rf = experiment_noise(case, noise, qf_variant="consistent")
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
        u = U[k]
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
    # Initial error 0.5 deg; measured (low / high): observer RMS 0.23 / 0.27, last quarter
    # 0.18 / 0.21; EnKF RMS 0.28 / 0.50, peak 0.57 / 0.89, last quarter 0.15 / 0.64 (the
    # high-noise EnKF converges in the closed loop with ν, ``test_observer_closed_loop``).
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
        # Measured ("consistent" Qf): E5 3.4 (n = 4), E7 9.4 (n = 9). (E7 was 17 with the
        # former LQR truth run, which left the fit range of the assumed model.)
        assert 0.25 * n < mean < 3.0 * n, (case, mean, n)


def test_same_seed_same_numbers_different_seed_different_noise():
    a = estimation_run("E5", "low")
    b = estimation_run.__wrapped__("E5", "low")
    np.testing.assert_array_equal(a["obs"], b["obs"])
    np.testing.assert_array_equal(a["enkf"], b["enkf"])
    c = estimation_run.__wrapped__("E5", "low", sensor_seed=8, enkf_seed=4)
    assert np.max(np.abs(a["meas_vt"] - c["meas_vt"])) > 1.0
    assert np.max(np.abs(a["enkf"] - c["enkf"])) > 1e-3
