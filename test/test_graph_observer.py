"""The observer-based experiments on the node graph (issue 7): the GHV longitudinal plant node,
the estimator node's observer / EnKF, the velocity node's observer-based law. Each run is
compared with the in-process loop of ``ghv_ros.sim.observer_loops`` for the same parameters."""

from __future__ import annotations

import subprocess

import numpy as np
import pytest

from conftest import REPO, launch_argv
from ghv_ros.analysis.load import load_run
from ghv_ros.sim import observer_loops
from ghv_ros.sim.runner import run as ghv_sim

# Outcomes that do not depend on wall-clock timing: tools/test.sh runs these two at a time.
pytestmark = pytest.mark.lockstep

DEG = np.pi / 180.0


def _launch(ros_env, tmp_path, files, timeout=600):
    mcap = tmp_path / "run.mcap"
    r = subprocess.run(launch_argv(files, mcap), env=ros_env, capture_output=True, text=True, timeout=timeout)
    return r, mcap


def _files(tmp_path, name, duration_s):
    short = tmp_path / "short.yaml"
    short.write_text(f"plant:\n  ros__parameters:\n    duration_s: {duration_s}\n")
    return [REPO / "config/experiments" / f"{name}.yaml", short]


def _experiment(ros_env, tmp_path, name, duration_s):
    r, mcap = _launch(ros_env, tmp_path, _files(tmp_path, name, duration_s))
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    return load_run(str(mcap))


def test_longitudinal_plant_refuses_unstart_and_disturbances_naming_the_parameter(ros_env, tmp_path):
    for text, key in (("    unstart_enabled: true\n", "unstart_enabled"),
                      ("    unstart_enabled: false\n    disturbance_pulses: 'z force 1.0 1.0 500'\n",
                       "disturbance_pulses")):
        bad = tmp_path / f"bad_{key}.yaml"
        bad.write_text("launcher:\n  ros__parameters:\n    nodes: [plant]\nplant:\n  ros__parameters:\n"
                       "    vehicle: ghv_longitudinal\n" + text)
        r = subprocess.run(launch_argv([bad], tmp_path / "run.mcap"), env=ros_env, capture_output=True,
                           text=True, timeout=120)
        out = r.stdout + r.stderr
        assert r.returncode == 2, out[-3000:]
        assert f"parameter '{key}' of node 'plant'" in out and "ghv_longitudinal" in out, out[-3000:]


def test_estimator_model_must_fit_the_law(ros_env, tmp_path):
    """A six_dof estimator under the E5 (longitudinal) law is refused with a message naming both."""
    bad = tmp_path / "bad_model.yaml"
    bad.write_text((REPO / "config/experiments/e05_observer_ramp_low.yaml").read_text()
                   .replace("model: longitudinal", "model: six_dof"))
    r = subprocess.run(launch_argv([bad], tmp_path / "run.mcap"), env=ros_env, capture_output=True,
                       text=True, timeout=120)
    out = r.stdout + r.stderr
    assert r.returncode == 2, out[-3000:]
    assert "model = 'six_dof' does not fit experiment 'E5'" in out and "estimator" in out, out[-3000:]


def _compare(run, res, n):
    """Graph samples 0..n-1 against the loop's rows: truth α, β, θ, φ (truth/state of t_k),
    α̂, β̂ (estimate/state of t_k) and the surface command of t_k -> max |graph − loop|."""
    truth, est, cmd = run["truth/state"], run["estimate/state"], run["control/surface_command"]
    assert np.allclose(truth.t[:n], res.t[:n]) and np.allclose(est.t[:n], res.t[:n])
    got = {f: truth[f][:n] for f in ("alpha", "beta", "theta", "phi")}
    got.update(alpha_hat=est["alpha"][:n], beta_hat=est["beta"][:n],
               surfaces=np.array(list(cmd["deflection"][:n]), float))
    x, xh = res.rows["x"][:n], res.rows["x_hat"][:n]
    want = {"alpha": x[:, 5], "beta": x[:, 4], "theta": x[:, 2], "phi": x[:, 1], "alpha_hat": xh[:, 5],
            "beta_hat": xh[:, 4], "surfaces": res.rows["surfaces"][:n]}
    return {k: float(np.max(np.abs(np.asarray(got[k]) - want[k]))) for k in got}


# (file, in-process loop parameters, graph run length s)
RUNS = [("e05_observer_ramp_low", dict(experiment="E5", estimator="observer", noise="low"), 6.0),
        ("e05_enkf_ramp_low", dict(experiment="E5", estimator="enkf", noise="low"), 6.0),
        ("e07_observer_case1_low", dict(experiment="E7", estimator="observer", noise="low"), 6.0),
        ("e07_enkf_case1_low", dict(experiment="E7", estimator="enkf", noise="low"), 6.0),
        ("e09_observer_alpha3", dict(experiment="E9", estimator="observer", noise="e9", case="alpha"), 8.0)]


@pytest.mark.parametrize("name,loop,tf", RUNS, ids=[r[0] for r in RUNS])
def test_observer_based_experiment_on_the_graph_equals_the_in_process_loop(ros_env, tmp_path, name, loop, tf):
    run = _experiment(ros_env, tmp_path, name, tf)
    exp, estimator = loop["experiment"], loop["estimator"]
    vehicle = "ghv_longitudinal" if exp == "E5" else "ghv6dof"
    assert set(run["truth/state"]["vehicle"]) == {vehicle}
    assert set(run["estimate/state"]["estimator"]) == {estimator}
    res = observer_loops.run_loop(dict(loop, tf_s=tf))
    assert not res.diverged
    n = res.t.size
    assert run["estimate/state"].t.size >= n
    truth, est = run["truth/state"], run["estimate/state"]
    # Physics first (these hold whatever the comparison below says): α̂ (β̂) follow α (β) within
    # their initial-error bounds α̃0,max = 1 deg, β̃0,max = 0.5 deg, and the command is flown.
    a_err = (est["alpha"][:n] - truth["alpha"][:n]) / DEG
    if estimator == "observer":
        assert a_err[0] == pytest.approx(0.5, abs=1e-9)            # α̂(0) − α(0) = 0.5 deg
    else:  # the EnKF's first estimate is already its first analysis of the drawn ensemble
        assert 0.0 < abs(a_err[0]) < 1.0
    assert np.max(np.abs(a_err)) < 1.0 and np.sqrt(np.mean(a_err[-100:] ** 2)) < 0.3
    if exp != "E5":
        assert np.max(np.abs(est["beta"][:n] - truth["beta"][:n])) / DEG < 0.5
        assert est["std_dev"][0].size == (9 if estimator == "enkf" else 0)
    t = truth.t[:n]
    if exp == "E5":     # θ ramp +8.5 deg over 8 s from 1 s: at 6 s, 5.3 deg commanded
        assert (truth["theta"][n - 1] - truth["theta"][0]) / DEG > 3.0
    elif exp == "E7":   # φ ramp 15 deg over 3 s from 1 s, then held
        assert abs(truth["phi"][n - 1] / DEG - 15.0) < 1.0
    else:               # α doublet ±3 deg about trim on [1, 5) and [5, 9) s
        a = (truth["alpha"][:n] - truth["alpha"][0]) / DEG
        assert a[t <= 4.9][-1] > 2.0 and a[-1] < -2.0
    diff = _compare(run, res, n)
    assert all(v == 0.0 for v in diff.values()), diff              # bit for bit
    # ... and equal to `ghv sim` of the same files (its observer-based branch)
    sim = ghv_sim([str(REPO / "config/default.yaml")] + [str(f) for f in _files(tmp_path, name, tf)])
    m = min(n, sim.streams["truth/state"]["t"].size)
    assert m == n
    assert np.array_equal(sim.streams["truth/state"]["x"][:n, :9],
                          np.column_stack([truth[f][:n] for f in ("airspeed", "phi", "theta", "psi", "beta",
                                                                  "alpha", "p", "q", "r")]))
    assert np.array_equal(sim.streams["estimate/state"]["x"][:n, 5], est["alpha"][:n])
    assert np.array_equal(sim.streams["control/surface_command"]["deflection"][:n],
                          np.array(list(run["control/surface_command"]["deflection"][:n]), float))


#: More variant files, checked in process only (their loops differ from RUNS only in parameters)
VARIANTS = [("e05_observer_ramp_high", dict(experiment="E5", estimator="observer", noise="high"), 3.0),
            ("e05_enkf_sinusoid_high", dict(experiment="E5", estimator="enkf", noise="high", case="sinusoid"), 3.0),
            ("e07_observer_case2_high", dict(experiment="E7", estimator="observer", noise="high", case="case2"), 3.0),
            ("e07_enkf_case2_high", dict(experiment="E7", estimator="enkf", noise="high", case="case2"), 3.0),
            ("e09_enkf_beta3", dict(experiment="E9", estimator="enkf", noise="e9", case="beta"), 3.0),
            ("e09_observer_beta6", dict(experiment="E9", estimator="observer", noise="e9", case="beta",
                                        amplitude_deg=6.0, e9_doublet_width_s=8.0, beta_rate_limit_dps=2.0,
                                        roll_hold_gain=1.0), 3.0)]


@pytest.mark.parametrize("name,loop,tf", RUNS + VARIANTS, ids=[r[0] for r in RUNS + VARIANTS])
def test_ghv_sim_of_the_observer_based_files_equals_the_in_process_loop(tmp_path, name, loop, tf):
    """`ghv sim FILE` (no ROS) runs the same components in the graph's order: equal to the
    in-process loop of observer_loops, sample for sample (first 2 s)."""
    tf = 2.0
    sim = ghv_sim([str(REPO / "config/default.yaml")] + [str(f) for f in _files(tmp_path, name, tf)])
    res = observer_loops.run_loop(dict(loop, tf_s=tf))
    n = res.t.size
    assert np.array_equal(sim.streams["truth/state"]["x"][:n], res.rows["x"])
    assert np.array_equal(sim.streams["estimate/state"]["x"][:n, [4, 5]], res.rows["x_hat"][:, [4, 5]])
    assert np.array_equal(sim.streams["control/surface_command"]["deflection"][:n], res.rows["surfaces"])


def test_the_launchers_global_keys_cover_the_observer_based_settings():
    """The /** section of the observer-based files is checked against the global parameters
    (a key missing there would be refused as a typo), which come from the schemas."""
    from ghv_ros.runtime.graph_parameters import global_parameters

    names = {spec.name for spec in observer_loops.OBSERVER_BASED_PARAMETERS}
    assert names <= global_parameters()
    assert names == set(observer_loops.GRAPH_PARAMETERS)


def test_e9_beta6_options_on_the_graph_equal_ghv_sim(ros_env, tmp_path):
    """The E9 6 deg β file's position-level options (β̇ limit, roll hold, 8 s halves) reach the
    graph's velocity node through the observer_based.* globals: 6 s on the lockstep graph equal
    `ghv sim` of the same files bit for bit, and the β̇ limit acts (β moves at most 2 deg/s)."""
    run = _experiment(ros_env, tmp_path, "e09_observer_beta6", 6.0)
    sim = ghv_sim([str(REPO / "config/default.yaml")] + [str(f) for f in _files(tmp_path, "e09_observer_beta6", 6.0)])
    truth = run["truth/state"]
    n = sim.streams["truth/state"]["t"].size
    assert truth.t.size >= n
    x = np.column_stack([truth[f][:n] for f in ("airspeed", "phi", "theta", "psi", "beta", "alpha", "p", "q", "r")])
    assert np.array_equal(sim.streams["truth/state"]["x"][:n, :9], x)
    assert np.array_equal(sim.streams["control/surface_command"]["deflection"][:n],
                          np.array(list(run["control/surface_command"]["deflection"][:n]), float))
    beta = np.asarray(truth["beta"][:n]) / DEG
    assert beta.max() > 3.0 and np.abs(np.diff(beta)).max() / 0.01 < 2.5
