"""Node failure (issue 10): SIGKILL of any node in the middle of a lockstep E1 run. The launcher
says which node died and how, stops the others, the recorder finishes a valid file (or, when the
recorder is the one killed, `ghv recover` restores it), no process is left behind and the exit
status is non-zero. And when the launcher itself is killed, its nodes do not run on."""

from __future__ import annotations

import os
import signal
import subprocess
import time
import pytest
from mcap.reader import make_reader

from conftest import REPO, ClockProbe, child_pids, launch_argv, processes_matching, wait_for
from ghv_ros.analysis.load import load_run
from ghv_ros.recording import loss
from ghv_ros.recording.output_path import partial_path

ALL_ROLES = ["plant", "sensors", "estimator", "position_ndi", "velocity_ndi", "unstart_monitor", "reference",
             "recorder"]
#: The default suite kills four: the /clock owner, the recorder (its file then needs `ghv recover`),
#: and two of the six stage nodes (one producer, one controller). The other four are stage nodes
#: too (``nodes/stage.py``: the same run loop, end-of-run report and signal handling), so their
#: death takes the same path through the launcher and the recorder; GHV_TEST_ALL_ROLES=1 kills
#: each of the eight (about 2 min more).
ROLES = ALL_ROLES if os.environ.get("GHV_TEST_ALL_ROLES") == "1" else [
    "plant", "estimator", "velocity_ndi", "recorder"]


def _start(ros_env, tmp_path):
    # The temporary directory is in every node's command line (record path, parameter file):
    # the marker for "no process left behind".
    marker = tmp_path / "e1_marker.yaml"
    marker.write_text("plant:\n  ros__parameters:\n    duration_s: 24.0\n"
                      "recorder:\n  ros__parameters:\n    chunk_size_kib: 16\n")  # several chunks by t = 1 s
    mcap = tmp_path / "run.mcap"
    proc = subprocess.Popen(launch_argv([REPO / "config/experiments/e01_tracking.yaml", marker], mcap),
                            env=ros_env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    return proc, mcap, str(tmp_path)


def _summary(path):
    with open(path, "rb") as f:
        return make_reader(f).get_summary()


def _finished(path) -> bool:
    """The MCAP file has its summary (a finished file)."""
    try:
        return _summary(path) is not None
    except Exception:  # noqa: BLE001 - an unfinished file may not even parse to the end
        return False


@pytest.mark.parametrize("role", ROLES)
def test_sigkill_of_a_node_is_reported_and_the_rest_shut_down(ros_env, tmp_path, role):
    with ClockProbe() as clock:
        proc, mcap, marker = _start(ros_env, tmp_path)
        try:
            clock.wait_until(1.0, timeout=180.0, proc=proc)
            time.sleep(1.0)           # discovery of the end-of-run counts topic has settled
            os.kill(child_pids(proc.pid)[role], signal.SIGKILL)
            out, _ = proc.communicate(timeout=90)
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    assert proc.returncode not in (0, None), out[-3000:]
    assert f"node '{role}' died: killed by signal SIGKILL; stopping the others" in out, out[-3000:]
    wait_for(lambda: not processes_matching(marker), 10.0, what=f"no process with {marker} left")

    if role == "recorder":
        # Killed itself: the output does not exist, the temporary file is unfinished; the
        # documented recovery gives a valid file.
        assert not mcap.exists() and not _finished(partial_path(mcap))
        fixed = tmp_path / "fixed.mcap"
        r = subprocess.run(["ghv", "recover", str(mcap), str(fixed)], capture_output=True, text=True, timeout=60)
        assert r.returncode == 0, r.stderr
        assert _finished(fixed)
        truth = load_run(str(fixed))["truth/state"]
        # the start of the run, up to the last complete chunk (what a SIGKILL can lose)
        assert len(truth) > 20 and truth.t[0] == 0.0
        return
    assert _finished(mcap)                                          # the recorder finished a valid file
    run = load_run(str(mcap))
    assert run["truth/state"].t[-1] >= 1.0
    rep = loss.from_metadata(run.metadata[loss.METADATA_NAME])
    assert rep.missing_reports == [role], rep.missing_reports          # the dead node could not report
    assert f"NO REPORT from {role}" in out
    for topic, t in rep.topics.items():                                # nothing lost of what was reported
        assert t.lost in (0, None), (topic, t)


def test_killed_launcher_takes_its_nodes_down_with_it(ros_env, tmp_path):
    with ClockProbe() as clock:
        proc, mcap, marker = _start(ros_env, tmp_path)
        try:
            clock.wait_until(1.0, timeout=180.0, proc=proc)
            nodes = child_pids(proc.pid)
            assert set(nodes) == set(ALL_ROLES)
            proc.kill()                                # SIGKILL: the launcher cannot stop anything itself
            proc.wait()
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    # Each node got SIGTERM from the kernel and stopped as on SIGTERM; the recorder finished the file.
    wait_for(lambda: not processes_matching(marker), 30.0, what="the nodes of the killed launcher to stop")
    assert _finished(mcap)
    rep = loss.from_metadata(load_run(str(mcap)).metadata[loss.METADATA_NAME])
    assert "plant" in rep.reported
