"""The ROS graph (lockstep, every node its own process over DDS) against `ghv sim` (the same
components in one process): the same parameter files give the same numbers, to the bit.
(E1 on the graph against `ghv sim`, bit for bit, is also checked by test_runtime_tuning,
test_fault_bad_values and test_isolation.)"""

import subprocess
import sys

import numpy as np

from conftest import REPO
from ghv_ros.analysis.load import load_run
from ghv_ros.sim.runner import run as sim_run

FIELDS = ("airspeed", "phi", "theta", "psi", "beta", "alpha", "p", "q", "r")


def test_lockstep_e3_graph_equals_in_process_oracle_twice_in_a_row(ros_env, tmp_path):
    """Issue 7: an E3 case (BFSC outer law, 10 deg α doublet, assumed model perturbed with seed 1)
    flown twice on the lockstep graph; each run's truth trajectory, rate and surface commands
    equal `ghv sim` of the same files bit for bit (so the two runs equal each other)."""
    short = tmp_path / "short.yaml"
    short.write_text("plant:\n  ros__parameters:\n    duration_s: 4.0\n")
    files = [str(REPO / "config/default.yaml"), str(REPO / "config/experiments/e03_bfsc_alpha10.yaml"), str(short)]
    oracle = sim_run(files)
    x = oracle.streams["truth/state"]["x"]
    runs = []
    for k in range(2):
        mcap = tmp_path / f"e3_{k}.mcap"
        argv = [sys.executable, "-m", "ghv_ros.cli.main", "launch", "--record", str(mcap)]
        for f in files:
            argv += ["--params", f]
        r = subprocess.run(argv, env=ros_env, capture_output=True, text=True, timeout=300)
        assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
        graph = load_run(str(mcap))
        truth = graph["truth/state"]
        assert len(truth) == len(x) == 401
        for i, f in enumerate(FIELDS):
            assert np.array_equal(truth[f], x[:, i]), (k, f)
        assert np.array_equal(np.asarray(graph["control/surface_command"]["deflection"]),
                              oracle.streams["control/surface_command"]["deflection"]), k
        rates = graph["control/body_rate_command"]
        assert np.array_equal(np.c_[rates["p"], rates["q"], rates["r"]],
                              oracle.streams["control/body_rate_command"]["rates"]), k
        runs.append(graph)
    # the BFSC law acted: its bounding-function diagnostics are in both recordings
    assert set(runs[0]["control/position_diagnostics"]["law"]) == {"bfsc"}
    a = np.degrees(x[:, 5])
    assert a.max() - a[0] > 5.0        # the +10 deg half of the doublet is being flown
