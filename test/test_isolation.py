"""Isolation: two graphs at once on different ROS_DOMAIN_IDs do not see each other (each run
equals its own in-process oracle, and the two differ), and `ghv launch` keeps discovery on this
host unless told otherwise."""

import subprocess
import sys

import numpy as np
import pytest

from conftest import REPO, _next_domain
from ghv_ros.analysis.load import load_run
from ghv_ros.sim.runner import run as sim_run

# Outcomes that do not depend on wall-clock timing: tools/test.sh runs these two at a time.
pytestmark = pytest.mark.lockstep


def _files(tmp_path, name, seed):
    extra = tmp_path / f"{name}.yaml"
    extra.write_text(f"plant:\n  ros__parameters:\n    duration_s: 3.0\n"
                     f"sensors:\n  ros__parameters:\n    seed: {seed}\n"
                     f"reference:\n  ros__parameters:\n    alpha.amplitude_deg: {2.0 * seed}\n")
    return [str(REPO / "config/default.yaml"), str(REPO / "config/experiments/e01_tracking.yaml"), str(extra)]


def test_two_runs_at_once_on_two_domains_do_not_cross_talk(ros_env, tmp_path):
    runs = {}
    for name, seed in (("a", 1), ("b", 2)):
        files = _files(tmp_path, name, seed)
        env = dict(ros_env, ROS_DOMAIN_ID=str(_next_domain()))
        argv = [sys.executable, "-P", "-m", "ghv_ros.cli.main", "launch", "--record", str(tmp_path / f"{name}.mcap")]
        for f in files:
            argv += ["--params", f]
        runs[name] = (files, subprocess.Popen(argv, env=env, stdout=subprocess.PIPE,
                                              stderr=subprocess.STDOUT, text=True))
    for name, (files, proc) in runs.items():
        out, _ = proc.communicate(timeout=240)
        assert proc.returncode == 0, out[-3000:]
    truth = {}
    for name, (files, _) in runs.items():
        graph = load_run(str(tmp_path / f"{name}.mcap"))["truth/state"]
        oracle = sim_run(files).streams["truth/state"]["x"]
        assert len(graph) == len(oracle) == 301          # no sample of the other run came in
        assert np.array_equal(graph["alpha"], oracle[:, 5]), name
        truth[name] = oracle[:, 5]
    assert not np.array_equal(truth["a"], truth["b"])    # the two runs are different runs


def test_launch_defaults_to_localhost_discovery(ros_env, tmp_path):
    env = {k: v for k, v in ros_env.items() if k != "ROS_AUTOMATIC_DISCOVERY_RANGE"}
    probe = tmp_path / "probe.yaml"
    probe.write_text("plant:\n  ros__parameters:\n    duration_s: 0.05\n")
    r = subprocess.run([sys.executable, "-P", "-m", "ghv_ros.cli.main", "launch", "--no-record", "--params",
                        str(probe), "--print-env"], env=env, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST" in r.stdout
