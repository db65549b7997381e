"""Closed loops of E5, E7, E9 with the real estimators in the loop (ghv_ros.sim.observer_loops).

The estimator gets what a node would: the sensor sample and the input the plant applied
(surface command one sample late), with the law's ν. The numbers in the comments were
measured with these seeds (``python benchmarks/observer_closed_loop.py`` prints the full-length
table). Horizons are shortened where the property shows (E7 case 1: 16 s, 15 deg roll held
4 s then 5 deg pitch held 3 s; case 2: 60 deg over 12 s held 2 s; E9: 12 s doublets); E5 runs
its full 40 s ramp on the fused 6-DOF plant in symmetric flight (``plant="six_dof"``, checked
equal to ``GhvLongitudinal`` below). "converging": the error of the last quarter of the run,
and over the settled samples, stays below the initial 0.5 deg (α̂) / 0.1-0.2 deg (β̂).
"""

import math

import numpy as np
import pytest

from ghv_ros.scenarios.profiles import RampHoldReturn
from ghv_ros.sim.montecarlo_episodes import (GRID, cell_averages, e6_episode_params,
                                             run_e6_episode, run_e8_episode)
from ghv_ros.sim.observer_loops import LoopParams, run_loop

DEG = math.pi / 180.0
E7_CASE1 = {"roll_profile": RampHoldReturn(15 * DEG, 1.0, 2.0, 4.0),
            "pitch_profile": RampHoldReturn(5 * DEG, 10.0, 2.0, 3.0)}
E7_CASE2 = {"roll_profile": RampHoldReturn(60 * DEG, 1.0, 12.0, 2.0), "pitch_profile": None}


def _show(name, m):
    keys = [k for k in ("alpha_rms", "alpha_peak", "alpha_late_rms", "alpha_settled_rms",
                        "beta_rms", "beta_peak", "beta_late_rms", "theta_rms", "phi_rms",
                        "alpha_track_rms", "beta_track_rms", "nees_mean", "nees_aero_mean",
                        "alpha_min_deg", "beta_peak_deg") if k in m]
    print(name, "diverged" if m["diverged"] else "", " ".join(f"{k} {m[k]:.3f}" for k in keys))


def test_e5_longitudinal_and_symmetric_six_dof_plants_agree():
    """The Monte Carlo and the tests fly E5 on the fused 6-DOF plant: same metrics as
    GhvLongitudinal (measured: equal to 1e-4 deg; lateral states stay < 1e-12)."""
    a = run_loop(dict(experiment="E5", estimator="observer", tf_s=8.0, plant="longitudinal"))
    b = run_loop(dict(experiment="E5", estimator="observer", tf_s=8.0, plant="six_dof"))
    np.testing.assert_allclose(b.rows["x"][:, [0, 2, 5, 7]], a.rows["x"][:, [0, 2, 5, 7]],
                               rtol=1e-6, atol=1e-7)
    np.testing.assert_allclose(b.alpha_error_deg(), a.alpha_error_deg(), atol=1e-4)
    assert np.abs(b.rows["x"][:, [1, 3, 4, 6, 8]]).max() < 1e-9


@pytest.mark.parametrize("noise", ["low", "high"])
@pytest.mark.parametrize("estimator", ["observer", "enkf"])
def test_e5_alpha_hat_bounded_converging_and_theta_tracked(estimator, noise):
    """E5 test case 1 (θ ramp +8.5 deg over 8 s, hold 20 s, back) from α̂(0) = α(0) + 0.5 deg."""
    r = run_loop(dict(experiment="E5", estimator=estimator, noise=noise, plant="six_dof"))
    m = r.metrics()
    _show(f"E5 {estimator} {noise}", m)
    assert not m["diverged"]
    assert m["alpha_err0_deg"] == pytest.approx(0.5, abs=0.1)    # EnKF: ensemble mean
    # measured (observer low / high, EnKF low / high): RMS 0.15 / 0.17 / 0.32 / 0.37, settled
    # 0.10 / 0.14 / 0.18 / 0.38, last quarter 0.18 / 0.23 / 0.53 / 0.38 deg. The last quarter
    # is the ramp back, where α goes to −2.2 deg, below the [−1, 12] deg fit range of the
    # assumed model: the EnKF, which leans on the model more, is off by up to 0.6 deg there.
    assert m["alpha_peak"] < 1.0 and m["alpha_rms"] < 0.45
    assert m["alpha_late_rms"] < 0.6 and m["alpha_settled_rms"] < 0.45
    assert m["theta_rms"] < 0.15
    if estimator == "enkf":
        assert 4 / 3 < m["nees_mean"] < 3 * 4                      # n = 4


@pytest.mark.parametrize("noise", ["low", "high"])
def test_e7_case1_roll_then_pitch_with_the_observer(noise):
    r = run_loop(dict(experiment="E7", estimator="observer", noise=noise, tf_s=16.0,
                      component=E7_CASE1))
    m = r.metrics()
    _show(f"E7 case 1 observer {noise}", m)
    assert not m["diverged"]
    assert m["alpha_peak"] <= 0.5 + 1e-9 and m["alpha_late_rms"] < 0.3
    assert m["beta_peak"] < 0.3 and m["beta_late_rms"] < 0.12
    assert m["phi_rms"] < 0.3 and m["theta_rms"] < 0.1


def test_e7_case1_enkf_low_noise_consistent():
    r = run_loop(dict(experiment="E7", estimator="enkf", noise="low", tf_s=16.0,
                      component=E7_CASE1))
    m = r.metrics()
    _show("E7 case 1 enkf low", m)
    assert not m["diverged"]
    assert m["alpha_peak"] < 0.6 and m["alpha_late_rms"] < 0.3
    assert m["beta_peak"] < 0.3 and m["beta_late_rms"] < 0.1
    assert m["phi_rms"] < 0.3
    assert 9 / 3 < m["nees_mean"] < 3 * 9                          # measured 11.5 (n = 9)


def test_e7_high_noise_measured_rate_law_is_not_flyable_even_with_truth():
    """Why the estimator's rates go into the law (``law_rates``): with the measured rates at
    σ = 0.5 deg/s the law's surface-command noise is ~6 deg per 10 ms sample, against 1 deg
    the 100 deg/s actuators follow; the roll loop rings and diverges (measured 18 s)."""
    m = run_loop(dict(experiment="E7", estimator="truth", noise="high", tf_s=20.0,
                      component=E7_CASE1)).metrics()
    assert m["diverged"] or m["phi_rms"] > 3.0


@pytest.mark.parametrize("sensor_seed", [7, 8])
@pytest.mark.parametrize("case", ["case1", "case2"])
def test_e7_enkf_high_noise_flies_on_the_filters_rates(case, sensor_seed):
    """Issue 6: E7 with the EnKF at high noise (σ 10 ft/s, 0.5 deg/s), the full 40 s of each
    case, from α̂(0) = α + 0.5 deg, β̂(0) = β + 0.1 deg (the ensemble mean). The law flies on
    the EnKF's rates (``law_rates="auto"``) and the high-noise "consistent" Qf has rate
    entries 0.02 (deg/s)² (``enkf.experiment_noise``); before, the loop diverged at 25.4 s
    (case 1) and 34.6 s (case 2). Measured (seed 7 / 8), α̂ RMS / peak / last quarter:
    case 1 0.24 / 0.61 / 0.19 and 0.30 / 0.68 / 0.34, case 2 0.16 / 0.61 / 0.15 and
    0.22 / 0.65 / 0.27 deg; β̂ peak ≤ 0.40, last quarter ≤ 0.08; φ RMS ≤ 0.10 deg; NEES
    6.6-10.4 (n = 9). Over sensor seeds 7-13 the worst were α̂ RMS 0.30, peak 0.85, last
    quarter 0.34, β̂ last quarter 0.13 deg."""
    r = run_loop(dict(experiment="E7", case=case, estimator="enkf", noise="high",
                      sensor_seed=sensor_seed))
    m = r.metrics()
    _show(f"E7 {case} enkf high seed {sensor_seed}", m)
    assert not m["diverged"], r.divergence
    assert abs(m["alpha_err0_deg"]) < 1.0                          # ensemble mean at t = 0
    assert m["alpha_peak"] < 1.0 and m["alpha_rms"] < 0.4 and m["alpha_late_rms"] < 0.45
    assert m["beta_peak"] < 0.5 and m["beta_rms"] < 0.15 and m["beta_late_rms"] < 0.15
    assert m["phi_rms"] < 0.15 and m["theta_rms"] < 0.1
    assert 9 / 3 < m["nees_mean"] < 3 * 9


def test_e7_enkf_high_noise_printed_rate_qf_is_not_flyable():
    """Why the high-noise rate entries of Qf are not the printed 4 (deg/s)² of (5.145): the
    filter's rates are then the sensors passed through (x̂r − xr ≈ σ = 0.5 deg/s), the surface
    commands jitter ~8 deg per sample and case 1 diverges (measured 19.8 s)."""
    r = run_loop(dict(experiment="E7", estimator="enkf", noise="high", tf_s=24.0,
                      enkf_qf_variant="printed"))
    assert r.diverged or r.metrics()["phi_rms"] > 3.0


def test_e7_case2_60deg_roll_with_the_observer():
    r = run_loop(dict(experiment="E7", case="case2", estimator="observer", noise="low",
                      tf_s=28.0, component=E7_CASE2))
    m = r.metrics()
    _show("E7 case 2 observer low", m)
    assert not m["diverged"]
    assert m["alpha_peak"] <= 0.5 + 1e-9 and m["alpha_late_rms"] < 0.2
    assert m["beta_peak"] < 0.3 and m["beta_late_rms"] < 0.15
    assert m["phi_rms"] < 0.3 and m["beta_peak_deg"] > 2.0       # β builds in the bank


@pytest.mark.parametrize("which", ["alpha", "beta"])
@pytest.mark.parametrize("estimator", ["observer", "enkf"])
def test_e9_3deg_doublets_track_unmeasured_states(estimator, which):
    r = run_loop(dict(experiment="E9", case=which, estimator=estimator, noise="e9"))
    m = r.metrics()
    _show(f"E9 3 deg {which} {estimator}", m)
    assert not m["diverged"]
    assert m["alpha_peak"] < 0.6 and m["alpha_late_rms"] < 0.2
    assert m["beta_peak"] < 0.3 and m["beta_late_rms"] < 0.06
    assert m["alpha_track_rms"] < 0.3 and m["beta_track_rms"] < 0.3
    x, cmd = r.rows["x"], r.rows["cmd"]
    hold = (r.t > 4.0) & (r.t < 5.0)                               # end of the + half
    idx, col = (5, 0) if which == "alpha" else (4, 1)
    assert np.abs(x[hold, idx] - cmd[hold, col]).max() < 0.6 * DEG
    if estimator == "enkf":
        assert 9 / 3 < m["nees_mean"] < 3 * 9                      # measured 11.3 / 12.9


def test_e9_6deg_alpha_doublet_printed_box_with_the_observer():
    """The text's 6 deg α doublet (about 0 deg) in the printed box: α and α̂ stay above
    αmin − δα = −4.5 deg. The lower half settles at −2.2 deg (the law's steady q error below
    the fit range of the assumed model, see test_control_observer_based_bfsc), where α̂ is
    worse (measured late RMS 0.82 deg: the assumed model outside its fit)."""
    r = run_loop(dict(experiment="E9", case="alpha", amplitude_deg=6.0, doublet_about="zero",
                      estimator="observer", noise="e9"))
    m = r.metrics()
    _show("E9 6 deg alpha observer", m)
    assert not m["diverged"]
    a, a_hat = r.rows["x"][:, 5], r.rows["x_hat"][:, 5]
    assert a.min() > -4.5 * DEG and a_hat.min() > -4.5 * DEG and a.max() < 13.0 * DEG
    assert m["alpha_peak"] < 1.5 and m["beta_peak"] < 0.2


#: E9 6 deg β doublet as config/experiments/e09_observer_beta6.yaml flies it
E9_BETA6 = dict(experiment="E9", case="beta", amplitude_deg=6.0, e9_doublet_width_s=8.0,
                beta_rate_limit_dps=2.0, roll_hold_gain=1.0, noise="e9", tf_s=20.0)


@pytest.mark.parametrize("estimator", ["observer", "enkf"])
def test_e9_6deg_beta_doublet_held_inside_the_box_on_the_estimates(estimator):
    """The text's 6 deg β doublet (8 s halves) with the E9 options β̇ limit 2 deg/s and
    roll-angle hold kφ = 1 1/s: β and β̂ inside ±4.5 deg (measured: observer β −4.30 / 4.18,
    β̂ ±4.22; EnKF β −4.31 / 4.18, β̂ −4.28 / 4.29 deg), α within 1 deg of trim, φ within
    ±2 deg; both halves press the box. Without the options (the printed law) this doublet is
    lost (test_control_observer_based_bfsc)."""
    r = run_loop(dict(E9_BETA6, estimator=estimator))
    m = r.metrics()
    _show(f"E9 6 deg beta {estimator}", m)
    assert not m["diverged"]
    x, xh = r.rows["x"], r.rows["x_hat"]
    for b in (x[:, 4], xh[:, 4]):
        assert np.abs(b).max() < 4.5 * DEG and b.max() > 4.0 * DEG and b.min() < -4.0 * DEG
    for a in (x[:, 5], xh[:, 5]):
        assert a.min() > -4.5 * DEG and a.max() < 13.5 * DEG
        assert np.abs(a - x[0, 5]).max() < 1.5 * DEG
    assert np.abs(x[:, 1]).max() < 2.5 * DEG
    assert m["beta_peak"] < 0.3 and m["alpha_peak"] < 0.6               # estimate errors
    assert np.nanmax(r.rows["f_prime"][:, 1]) > 0.0                     # bounding function acted


def test_loop_params_are_validated():
    with pytest.raises(ValueError, match="estimator"):
        LoopParams(estimator="kalman")
    with pytest.raises(ValueError, match="case"):
        LoopParams(experiment="E7", case="alpha")
    with pytest.raises(ValueError, match="unknown loop parameters"):
        LoopParams.from_dict({"experiment": "E5", "sigma": 1.0})
    with pytest.raises(ValueError, match="plant"):
        LoopParams(experiment="E7", plant="longitudinal")
    with pytest.raises(ValueError, match="law_rates"):
        LoopParams(law_rates="filtered")
    with pytest.raises(ValueError, match="roll_hold_gain"):
        LoopParams(experiment="E7", roll_hold_gain=1.0)
    with pytest.raises(ValueError, match="e9_doublet_width_s"):
        LoopParams(experiment="E9", e9_doublet_width_s=0.0)
    with pytest.raises(ValueError, match="roll_hold_gain"):
        LoopParams(experiment="E9", roll_hold_gain=30.0)
    with pytest.raises(ValueError, match="beta_rate_limit_dps"):
        LoopParams(experiment="E9", beta_rate_limit_dps=-1.0)
    assert LoopParams(estimator="observer").law_rates == "estimated"
    assert LoopParams(estimator="enkf").law_rates == "estimated"
    assert LoopParams(estimator="truth").law_rates == "measured"
    assert LoopParams(estimator="enkf", law_rates="measured").law_rates == "measured"


def test_monte_carlo_episodes_are_pure_functions_of_their_parameters():
    """Same dict, same numbers; another seed draws another doublet and noise."""
    p = {"seed": 3, "delta_L1": 0.125, "delta_mq": -0.25, "tf_s": 6.0, "doublet_start_s": 0.5,
         "doublet_width_s": 2.5}
    a, b = run_e6_episode(p), run_e6_episode(dict(p))
    c = run_e6_episode(dict(p, seed=4))
    for k in ("ise_alpha", "ise_theta", "ise_q", "ise_q_meas", "amplitude_deg",
              "var_vt_fps2", "var_rate_dps2"):
        assert a[k] == b[k]
    assert a["amplitude_deg"] != c["amplitude_deg"] and a["ise_theta"] != c["ise_theta"]
    assert 1.0 <= a["amplitude_deg"] <= 6.0 and 50.0 <= a["var_vt_fps2"] <= 100.0
    assert 0.01 <= a["var_rate_dps2"] <= 0.25 and not a["diverged"]
    assert all(a[k] >= 0.0 for k in ("ise_alpha", "ise_theta", "ise_q"))
    e = run_e8_episode({"seed": 5, "axis": "psi", "tf_s": 5.0, "doublet_start_s": 0.5,
                        "doublet_width_s": 2.0, "delta_Y1": 0.25})
    assert 1.0 <= e["amplitude_deg"] <= 3.0 and e["axis"] == "psi" and not e["diverged"]
    assert e["ise_psi"] > 0.0 and e["ise_beta"] > 0.0
    with pytest.raises(ValueError, match="seed"):
        run_e6_episode({"delta_L1": 0.0})
    grid = e6_episode_params(2)
    assert len(grid) == 50 and len({g["seed"] for g in grid}) == 50
    table = cell_averages([dict(a, delta_L1=0.0, delta_mq=0.0)], "delta_mq", "delta_L1",
                          "ise_theta")
    assert table[GRID.index(0.0), GRID.index(0.0)] == a["ise_theta"]
    assert np.isnan(table[0, 0])
