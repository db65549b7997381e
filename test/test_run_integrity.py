"""A run is right or fails loudly: the managed bring-up is bounded and names what is missing, a
stalled lockstep run stops, one graph per domain, and every run ends with a verdict that the
exit status of `ghv launch` follows (README, "Exit status and verdict")."""

from __future__ import annotations

import os
import signal
import subprocess
import time

import pytest

from conftest import REPO, ClockProbe, child_pids, launch_argv, processes_matching, wait_for
from ghv_ros.analysis.load import load_run
from ghv_ros.recording import loss, verdict

E1 = REPO / "config/experiments/e01_tracking.yaml"


def _layer(tmp_path, text: str, name: str = "layer.yaml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def _run(ros_env, files, record=None, extra=None, timeout=240):
    t0 = time.monotonic()
    r = subprocess.run(launch_argv(files, record, extra), env=ros_env, capture_output=True, text=True,
                       timeout=timeout)
    return r.returncode, r.stdout + r.stderr, time.monotonic() - t0


def _verdict(mcap) -> verdict.Verdict:
    return verdict.from_metadata(load_run(str(mcap)).metadata[verdict.METADATA_NAME])


@pytest.mark.lockstep
def test_clean_run_is_complete_with_exit_status_0(ros_env, tmp_path):
    mcap = tmp_path / "run.mcap"
    rc, out, _ = _run(ros_env, [E1], mcap, ["--duration", "1.0"])
    assert rc == 0, out[-3000:]
    assert "[ghv] bring-up complete in" in out
    assert "[ghv] verdict: COMPLETE" in out and "[ghv] exit status 0" in out
    v = _verdict(mcap)
    assert v.status == verdict.COMPLETE and not v.reasons, v
    # --duration is simulated time: the plant's duration_s of the layered files is replaced
    truth = load_run(str(mcap))["truth/state"]
    assert truth.t[0] == 0.0 and abs(truth.t[-1] - 1.0) < 1e-9 and len(truth) == 101


def test_bringup_fails_within_its_deadline_naming_the_unmatched_endpoint(ros_env, tmp_path):
    fault = _layer(tmp_path, "velocity_ndi:\n  ros__parameters:\n"
                             "    fault.no_publisher_topics: [control/surface_command]\n")
    rc, out, wall = _run(ros_env, [E1, fault], tmp_path / "run.mcap", ["--bringup-timeout", "8"])
    assert rc == verdict.EXIT_INCOMPLETE, out[-3000:]
    assert "bring-up did not complete within 8 s" in out, out[-3000:]
    lines = [x for x in out.splitlines() if "/control/surface_command" in x and "velocity_ndi" in x]
    assert lines, out[-3000:]
    assert "has not created its publisher" in lines[0] and "plant" in lines[0], lines
    assert "Traceback" not in out
    assert wall < 100, wall            # start-up, the 8 s deadline, stopping eight nodes
    assert not (tmp_path / "run.mcap").exists()        # a graph never brought up records nothing
    wait_for(lambda: not processes_matching(str(tmp_path)), 10.0, what="no node process left")


def test_stage_that_stops_producing_mid_run_stops_the_lockstep_run(ros_env, tmp_path):
    fault = _layer(tmp_path, "velocity_ndi:\n  ros__parameters:\n    fault.stop_at_s: 1.0\n"
                             "plant:\n  ros__parameters:\n    stall_timeout_s: 3.0\n    duration_s: 24.0\n")
    mcap = tmp_path / "run.mcap"
    rc, out, _ = _run(ros_env, [E1, fault], mcap)
    assert rc == verdict.EXIT_INCOMPLETE, out[-3000:]
    assert "stalled: no progress for 3 s of wall time at t = 1.000 s" in out, out[-3000:]
    assert "no /control/surface_command sample from node velocity_ndi" in out
    assert "[ghv] verdict: INCOMPLETE" in out
    v = _verdict(mcap)
    assert v.status == verdict.INCOMPLETE and any("stalled" in r for r in v.reasons), v
    wait_for(lambda: not processes_matching(str(tmp_path)), 10.0, what="no node process left")


@pytest.mark.lockstep
def test_huge_gain_run_is_degraded_with_its_stale_count(ros_env, tmp_path):
    gain = _layer(tmp_path, "position_ndi:\n  ros__parameters:\n    k_diag: [1.0e6, 1.0e6]\n")
    mcap = tmp_path / "run.mcap"
    rc, out, _ = _run(ros_env, [E1, gain], mcap, ["--duration", "3.0"])
    assert rc == verdict.EXIT_DEGRADED, out[-3000:]
    v = _verdict(mcap)
    assert v.status == verdict.DEGRADED, v
    assert v.counts["stale_instants"] > 0 and v.counts["rejected_inputs"] > 0, v.counts
    assert f"stale_instants {v.counts['stale_instants']}" in out
    # the same run, degradation allowed: reported, exit 0
    rc, out, _ = _run(ros_env, [E1, gain], None, ["--duration", "3.0", "--no-record", "--allow-degraded"])
    assert rc == 0, out[-3000:]
    assert "[ghv] verdict: DEGRADED" in out and "(--allow-degraded)" in out


def test_killed_node_makes_the_run_incomplete(ros_env, tmp_path):
    mcap = tmp_path / "run.mcap"
    with ClockProbe() as clock:
        proc = subprocess.Popen(launch_argv([E1], mcap), env=ros_env, stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, text=True)
        try:
            try:
                clock.wait_until(1.0, timeout=180.0, proc=proc)
            except AssertionError as exc:
                proc.kill()
                raise AssertionError(f"{exc}:\n{proc.communicate()[0][-3000:]}") from None
            os.kill(child_pids(proc.pid)["estimator"], signal.SIGKILL)
            out, _ = proc.communicate(timeout=90)
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    assert proc.returncode == verdict.EXIT_INCOMPLETE, out[-3000:]
    assert "node estimator sent no end-of-run report (killed by SIGKILL)" in out, out[-3000:]
    v = _verdict(mcap)
    assert v.status == verdict.INCOMPLETE
    assert any("estimator sent no end-of-run report" in r for r in v.reasons), v.reasons
    assert any("the plant stopped at t = " in r for r in v.reasons), v.reasons


def test_second_graph_on_the_same_domain_refuses_and_the_first_stays_clean(ros_env, tmp_path):
    first, second = tmp_path / "first.mcap", tmp_path / "second.mcap"
    layer = _layer(tmp_path, "plant:\n  ros__parameters:\n    duration_s: 4.0\n")
    a = subprocess.Popen(launch_argv([E1, layer], first), env=ros_env, stdout=subprocess.PIPE,
                         stderr=subprocess.STDOUT, text=True)
    try:
        time.sleep(1.0)
        rc, out_b, _ = _run(ros_env, [E1, layer], second)
        out_a, _ = a.communicate(timeout=240)
    finally:
        if a.poll() is None:
            a.kill()
            a.wait()
    domain = ros_env["ROS_DOMAIN_ID"]
    assert rc == verdict.EXIT_INCOMPLETE, out_b[-3000:]
    assert f"another ghv graph is on ROS_DOMAIN_ID={domain}" in out_b, out_b[-3000:]
    assert "export ROS_DOMAIN_ID=N" in out_b
    assert not second.exists()
    assert a.returncode == 0, out_a[-3000:]
    run = load_run(str(first))
    assert len(run["truth/state"]) == 401                 # no sample of the second graph
    rep = loss.from_metadata(run.metadata[loss.METADATA_NAME])
    assert rep.complete and rep.extra_total == 0
    assert _verdict(first).status == verdict.COMPLETE


def test_realtime_run_loses_no_clock_sample_before_its_start(ros_env, tmp_path):
    """Realtime: the plant's /clock of t = 0 while it waits to start is sent after the managed
    bring-up, so the recorder has it: nothing counted as lost."""
    layer = _layer(tmp_path, "/**:\n  ros__parameters:\n    graph.clock_mode: realtime\n"
                             "plant:\n  ros__parameters:\n    duration_s: 1.0\n    rate_factor: 1.0\n")
    mcap = tmp_path / "rt.mcap"
    rc, out, _ = _run(ros_env, [E1, layer], mcap, ["--allow-degraded"])
    assert rc == 0, out[-3000:]
    rep = loss.from_metadata(load_run(str(mcap)).metadata[loss.METADATA_NAME])
    assert rep.topics["/clock"].lost == 0 and rep.lost_total == 0 and rep.complete, loss.format_report(rep)
