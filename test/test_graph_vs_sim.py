"""The ROS graph (lockstep, every node its own process over DDS) against `ghv sim` (the same
components in one process): the same parameter files give the same numbers, to the bit."""

import subprocess
import sys

import numpy as np

from conftest import REPO
from ghv_ros.analysis.load import load_run
from ghv_ros.sim.runner import run as sim_run

FIELDS = ("airspeed", "phi", "theta", "psi", "beta", "alpha", "p", "q", "r")


def test_closed_loop_e1_graph_equals_in_process_oracle(ros_env, tmp_path):
    short = tmp_path / "short.yaml"
    short.write_text("plant:\n  ros__parameters:\n    duration_s: 8.0\n")
    files = [str(REPO / "config/default.yaml"), str(REPO / "config/experiments/e01_tracking.yaml"), str(short)]
    mcap = tmp_path / "e1.mcap"
    argv = [sys.executable, "-m", "ghv_ros.cli.main", "launch", "--record", str(mcap)]
    for f in files:
        argv += ["--params", f]
    r = subprocess.run(argv, env=ros_env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    graph = load_run(str(mcap))
    oracle = sim_run(files)

    truth = graph["truth/state"]
    x = oracle.streams["truth/state"]["x"]
    assert len(truth) == len(x) == 801
    for i, f in enumerate(FIELDS):
        assert np.array_equal(truth[f], x[:, i]), f
    cmd = graph["control/surface_command"]
    assert np.array_equal(np.asarray(cmd["deflection"]), oracle.streams["control/surface_command"]["deflection"])
    rates = graph["control/body_rate_command"]
    assert np.array_equal(np.c_[rates["p"], rates["q"], rates["r"]], oracle.streams["control/body_rate_command"]["rates"])
    # And the loop does what E1 asks: the +4 deg alpha doublet about trim is followed.
    alpha_deg = np.degrees(x[:, 5])
    t = oracle.streams["truth/state"]["t"]
    trim = alpha_deg[0]
    assert np.max(alpha_deg[(t > 3.0) & (t < 5.0)]) - trim > 3.0
    assert np.min(alpha_deg[(t > 7.0) & (t < 8.0)]) - trim < -3.0
