"""Message loss (issue 10): ``fault.drop_*`` drops a seeded fraction of a topic's samples at every
subscriber (the recorder included). With 10 % of /sensors/measurement and of /estimate/state
dropped, lockstep E1 runs to its end, the loss accounting sees exactly the dropped samples, and
the tracking metrics degrade gracefully."""

from __future__ import annotations

import math
import re
import subprocess

import numpy as np
import pytest

from conftest import REPO, launch_argv
from ghv_ros.analysis import metrics
from ghv_ros.analysis.load import load_run
from ghv_ros.analysis.report import run_metrics
from ghv_ros.recording import loss
from ghv_ros.sim.runner import run as sim_run

# Outcomes that do not depend on wall-clock timing: tools/test.sh runs these two at a time.
pytestmark = pytest.mark.lockstep

DEG = 180.0 / math.pi


def oracle_ise(files) -> dict[str, float]:
    """ISE of α and β tracking (deg²·s) of the in-process oracle (= the fault-free graph, bit for
    bit), computed as ``ghv analyze`` does."""
    res = sim_run([str(f) for f in files])
    ref, truth = res.streams["reference/command"], res.streams["truth/state"]
    out = {}
    for f, col in (("alpha", 5), ("beta", 4)):
        y = np.interp(ref["t"], truth["t"], truth["x"][:, col])
        out[f"ise_{f}_deg2s"] = metrics.ise(ref["t"], (y - ref[f]) * DEG)
    return out


def dropped(stdout: str, node: str, topic: str) -> int:
    line = next(l for l in stdout.splitlines() if l.startswith(f"[{node}]") and "inputs:" in l)
    return int(re.search(re.escape(topic) + r": rejected \d+, dropped (\d+)", line).group(1))


def test_e1_with_10_percent_of_measurements_and_estimates_dropped_runs_to_the_end(ros_env, tmp_path):
    fault = tmp_path / "drop10.yaml"
    fault.write_text("/**:\n  ros__parameters:\n    fault.drop_topics: [sensors/measurement, estimate/state]\n"
                     "    fault.drop_fraction: 0.1\n    fault.drop_seed: 1\n")
    e1 = REPO / "config/experiments/e01_tracking.yaml"
    mcap = tmp_path / "e1_drop10.mcap"
    r = subprocess.run(launch_argv([e1, fault], mcap), env=ros_env, capture_output=True, text=True, timeout=400)
    # The run asked for faults: whatever the verdict counts (the recorder drops the same samples,
    # so the file misses them), the exit status is 0 and the verdict says faults were requested.
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    assert "[ghv] verdict: " in r.stdout and "faults requested" in r.stdout, r.stdout[-3000:]
    assert "[ghv] verdict: INCOMPLETE" not in r.stdout, r.stdout[-3000:]
    run = load_run(str(mcap))
    assert run["truth/state"].t[-1] == 24.0 and len(run["truth/state"]) == 2401   # flown to the end

    # Both controllers lost the same estimates (the drop is a function of seed, topic and stamp).
    n_est = dropped(r.stdout, "position_ndi", "estimate/state")
    assert n_est == dropped(r.stdout, "velocity_ndi", "estimate/state")
    assert 2401 * 0.1 - 60 < n_est < 2401 * 0.1 + 60, n_est
    # Default lost_sample_policy of the NDI nodes: hold_output (the instant is not computed, the
    # last command is published again). Computing it with the last valid estimate instead
    # (hold_input) diverged this E1 in the beta doublet (README, "Faults").
    assert f"instants with a lost sample {n_est} (hold_output)" in r.stdout
    # The recorder applied the same fault: its loss table shows exactly those samples lost, and
    # the dropped measurements too (nobody else consumes them in E1: truth estimator).
    rep = loss.from_metadata(run.metadata[loss.METADATA_NAME])
    assert rep.topics["/estimate/state"].lost == n_est
    assert 2401 * 0.1 - 60 < rep.topics["/sensors/measurement"].lost < 2401 * 0.1 + 60
    assert rep.topics["/sensors/measurement"].published == 2401
    others = {t: v.lost for t, v in rep.topics.items() if t not in ("/estimate/state", "/sensors/measurement")}
    assert all(v in (0, None) for v in others.values()), others
    assert len(run["sensors/measurement"]) == 2401 - rep.topics["/sensors/measurement"].lost

    # Graceful degradation: the tracking errors grow a little, not a lot.
    m10 = run_metrics(run)
    m0 = oracle_ise([REPO / "config/default.yaml", e1])
    print(f"\nE1 ISE, deg^2 s: alpha {m0['ise_alpha_deg2s']:.5f} (0 %) -> {m10['ise_alpha_deg2s']:.5f} (10 %); "
          f"beta {m0['ise_beta_deg2s']:.5f} -> {m10['ise_beta_deg2s']:.5f}")
    for f in ("alpha", "beta"):
        a, b = m0[f"ise_{f}_deg2s"], m10[f"ise_{f}_deg2s"]
        assert np.isfinite(b) and b != a, f               # the drops did change the loop
        assert b < 1.5 * a, (f, a, b)


def test_e5_observer_with_10_percent_of_measurements_dropped_degrades_gracefully(ros_env, tmp_path):
    """Here the measurements matter: the nonlinear observer (section 4.4) estimates α from them.
    With 10 % of /sensors/measurement dropped at the estimator (and the recorder), lockstep E5
    (θ ramp, low noise, 20 s) runs to its end; the estimator computes a lost instant with its
    last valid measurement (hold_input); the α̂ error and the θ tracking stay close to the
    fault-free loop (the in-process oracle, equal to the fault-free graph bit for bit:
    test_graph_observer)."""
    from ghv_ros.sim import observer_loops

    tf = 20.0
    fault = tmp_path / "drop10.yaml"
    fault.write_text("/**:\n  ros__parameters:\n    fault.drop_topics: [sensors/measurement]\n"
                     "    fault.drop_fraction: 0.1\n    fault.drop_seed: 1\n"
                     f"plant:\n  ros__parameters:\n    duration_s: {tf}\n")
    mcap = tmp_path / "e5_drop10.mcap"
    r = subprocess.run(launch_argv([REPO / "config/experiments/e05_observer_ramp_low.yaml", fault], mcap),
                       env=ros_env, capture_output=True, text=True, timeout=400)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    run = load_run(str(mcap))
    n = int(round(tf / 0.01))
    truth, est = run["truth/state"], run["estimate/state"]
    assert truth.t[-1] == tf and est.t.size >= n
    n_drop = dropped(r.stdout, "estimator", "sensors/measurement")
    assert n * 0.1 - 50 < n_drop < n * 0.1 + 50, n_drop
    rep = loss.from_metadata(run.metadata[loss.METADATA_NAME])
    assert rep.topics["/sensors/measurement"].lost == n_drop     # the recorder lost the same ones

    clean = observer_loops.run_loop(dict(experiment="E5", estimator="observer", noise="low", tf_s=tf))
    assert not clean.diverged
    err10 = (est["alpha"][:n] - truth["alpha"][:n]) * DEG
    err0 = clean.alpha_error_deg()[:n]
    rms10, rms0 = float(np.sqrt(np.mean(err10 ** 2))), float(np.sqrt(np.mean(err0 ** 2)))
    theta10 = (truth["theta"][n - 1] - truth["theta"][0]) * DEG
    theta0 = (clean.rows["x"][n - 1, 2] - clean.rows["x"][0, 2]) * DEG
    print(f"\nE5 observer, 10 % of measurements dropped ({n_drop}): alpha-hat error RMS {rms0:.4f} -> "
          f"{rms10:.4f} deg, peak {np.abs(err0).max():.4f} -> {np.abs(err10).max():.4f} deg; "
          f"theta change at {tf:.0f} s {theta0:.3f} -> {theta10:.3f} deg")
    assert np.all(np.isfinite(err10)) and not np.array_equal(err10, err0)   # the loss did act
    assert np.abs(err10).max() < 1.0                   # bounded by the initial-error bound
    assert rms10 < 1.5 * rms0 + 0.02
    assert abs(theta10 - theta0) < 0.5                 # the ramp is still flown
