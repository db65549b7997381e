"""Issue 8 (b): the analysis metrics of a run flown on the graph equal those computed from the
in-process runner's arrays.

E4 (BFSC with unstart recovery) with its −1e7 lbf·ft pitch-moment pulse moved from 10.8 s to
5.8 s (after the α, β ramps have reached their hold values at 5 s) and cut to 7.5 s, to keep the
graph run short: the inlet unstarts at 6.13 s and restarts at 7.16 s (``ghv sim``), so every kind
of metric is exercised: ISE of the α and β tracking errors (4.138), peak constraint
exceedance, unstart events and time to restart, time in actuator position / rate saturation.
The graph run (lockstep, every node its own process) is recorded and analysed by `ghv analyze`
(its metrics.json: the streaming pass of ``analysis.stream``, also run here with small chunks)
and by the analysis API (``load_run`` + ``metrics.run_metrics``, whole arrays); the same
files run in this process (``sim.runner.run``) and their arrays go through the same metric code
(``load.run_from_sim``). The two must be equal exactly (the graph equals `ghv sim` bit for bit,
and the adapter gives the stamps as the loader makes them)."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from conftest import REPO, launch_argv
from ghv_ros.analysis.load import load_run, run_from_sim
from ghv_ros.analysis.metrics import run_metrics
from ghv_ros.analysis.stream import summarize_file
from ghv_ros.sim.runner import run as sim_run

# Outcomes that do not depend on wall-clock timing: tools/test.sh runs these two at a time.
pytestmark = pytest.mark.lockstep

METRICS = ("ise_alpha_deg2s", "ise_beta_deg2s", "alpha_exceedance_deg", "beta_exceedance_deg", "unstart_events",
           "time_to_restart_s", "time_position_saturated_s", "time_rate_saturated_s")


@pytest.fixture(scope="module")
def e4_files(tmp_path_factory):
    d = tmp_path_factory.mktemp("e4")
    short = d / "short.yaml"
    short.write_text('plant:\n  ros__parameters:\n    duration_s: 7.5\n'
                     '    disturbance_pulses: "y moment 5.8 1.0 -1.0e7"\n')
    return [REPO / "config/default.yaml", REPO / "config/experiments/e04_bfsc_unstart_recovery.yaml", short]


def test_metrics_of_the_graph_run_equal_those_of_the_in_process_arrays(ros_env, tmp_path, e4_files):
    mcap = tmp_path / "e4.mcap"
    r = subprocess.run(launch_argv(e4_files[1:], mcap), env=ros_env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    out = tmp_path / "report"
    a = subprocess.run([sys.executable, "-P", "-m", "ghv_ros.cli.main", "analyze", str(mcap), "--out", str(out)],
                       env=ros_env, capture_output=True, text=True, timeout=300)
    assert a.returncode == 0, a.stdout[-3000:] + a.stderr[-3000:]
    from_cli = json.loads((out / "metrics.json").read_text())
    from_api = run_metrics(load_run(str(mcap)))
    # the streaming pass of `ghv analyze`, cut into small chunks: the same numbers as whole arrays
    assert summarize_file(str(mcap), chunk_messages=97).metrics == from_api
    in_process = run_metrics(run_from_sim(sim_run([str(f) for f in e4_files])))

    assert set(METRICS) <= set(in_process), sorted(in_process)
    # What this case does (each metric non-trivial): one unstart, restarted about 1 s later
    # (1.03 s), α below the −4.5 deg figure limit, surfaces at their rate (and position) limits.
    assert in_process["unstart_events"] == 1.0
    assert 0.5 < in_process["time_to_restart_s"] < 2.0
    assert in_process["alpha_exceedance_deg"] > 0.0
    assert in_process["time_position_saturated_s"] > 0.0 and in_process["time_rate_saturated_s"] > 0.0
    assert in_process["ise_alpha_deg2s"] > 0.0 and in_process["ise_beta_deg2s"] > 0.0

    assert set(from_api) == set(from_cli) == set(in_process)
    for k in sorted(in_process):
        assert from_api[k] == in_process[k], (k, from_api[k], in_process[k])   # exactly
        assert from_cli[k] == in_process[k], (k, from_cli[k], in_process[k])


def test_the_comparison_sees_another_run(e4_files, tmp_path):
    """The metrics are sensitive enough for the equality above to mean something: the same case
    with another assumed-model perturbation (seed 2) gives other tracking ISEs."""
    other = tmp_path / "seed2.yaml"
    other.write_text("/**:\n  ros__parameters:\n    assumed.uncertainty_seed: 2\n")
    base = run_metrics(run_from_sim(sim_run([str(f) for f in e4_files])))
    changed = run_metrics(run_from_sim(sim_run([str(f) for f in e4_files] + [str(other)])))
    assert changed["ise_alpha_deg2s"] != base["ise_alpha_deg2s"]
    assert changed["ise_beta_deg2s"] != base["ise_beta_deg2s"]


def test_run_from_sim_gives_the_loaders_stamps_and_fields():
    """The adapter's stamps are sec + 1e-9·nanosec of the integer-ns stamp, as ``load_run``'s."""
    from ghv_ros.sim.runner import SimResult

    res = SimResult()
    for k in (0, 1, 123, 4567):
        res.add("truth/state", k * 0.01, x=np.arange(12.0) + k, qbar=1.0)
    run = run_from_sim(res.finish())
    ns = [k * 10_000_000 for k in (0, 1, 123, 4567)]
    want = [n // 1_000_000_000 + 1e-9 * (n % 1_000_000_000) for n in ns]
    assert run["truth/state"].t.tolist() == want
    assert run["truth/state"]["alpha"].tolist() == [5.0, 6.0, 128.0, 4572.0]
    assert run["truth/state"]["dynamic_pressure"].tolist() == [1.0] * 4
