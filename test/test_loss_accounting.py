"""Per-publisher loss accounting (issue 8): every node reports what it published per topic at the
end of its run; the recorder compares that with what it wrote and stores the table in the MCAP
file (metadata record ``ghv_loss``)."""

from __future__ import annotations

import signal
import subprocess

import pytest
from mcap.reader import make_reader

from conftest import REPO, ClockProbe, launch_argv
from ghv_ros.analysis.load import load_run
from ghv_ros.analysis.report import analyze
from ghv_ros.recording import loss, verdict
from ghv_ros.topics import PARAMETER_CHANGES

GRAPH_NODES = {"plant", "sensors", "estimator", "position_ndi", "velocity_ndi", "unstart_monitor", "reference"}


# -- the comparison itself (ROS-free) -------------------------------------------------------------
def test_compare_finds_lost_messages_missing_reports_and_foreign_publishers():
    reports = {"plant": {"/truth/state": 301, "/clock": 303}, "sensors": {"/sensors/measurement": 301}}
    recorded = {"/truth/state": 299, "/clock": 303, "/sensors/measurement": 305, "/estimate/state": 10,
                "/ghv/publish_counts": 2}
    rep = loss.compare(reports, recorded, ["plant", "sensors", "estimator"], ignore=("/ghv/publish_counts",))
    assert rep.topics["/truth/state"].lost == 2
    assert rep.topics["/clock"].lost == 0
    assert rep.topics["/sensors/measurement"].lost == -4          # 4 from a publisher that does not report
    assert rep.topics["/estimate/state"].published is None         # nobody reported it
    assert "/ghv/publish_counts" not in rep.topics
    assert rep.lost_total == 2 and rep.extra_total == 4
    assert rep.missing_reports == ["estimator"] and not rep.complete
    text = loss.format_report(rep)
    assert "NO REPORT from estimator" in text and "lost      2" in text
    back = loss.from_metadata(loss.to_metadata(rep))
    assert back.topics["/truth/state"].publishers == {"plant": 301}
    assert back.lost_total == 2 and back.missing_reports == ["estimator"]


def test_compare_of_a_complete_run_and_bad_input():
    rep = loss.compare({"a": {"/x": 5}, "b": {"/x": 2}}, {"/x": 7}, ["a", "b"])
    assert rep.complete and rep.topics["/x"].published == 7 and rep.topics["/x"].publishers == {"a": 5, "b": 2}
    with pytest.raises(ValueError, match="counts must be >= 0"):
        loss.compare({"a": {"/x": -1}}, {"/x": 0})
    with pytest.raises(ValueError, match="ghv_loss"):
        loss.from_metadata({"topics": "{}"})


# -- real runs ------------------------------------------------------------------------------------
def _loss_of(mcap) -> loss.LossReport:
    with open(mcap, "rb") as f:
        records = {r.name: dict(r.metadata) for r in make_reader(f).iter_metadata()}
    assert loss.METADATA_NAME in records, sorted(records)
    return loss.from_metadata(records[loss.METADATA_NAME])


def _assert_zero_loss_and_counts_equal_recorded(mcap, stdout: str) -> loss.LossReport:
    rep = _loss_of(mcap)
    assert set(rep.reported) == GRAPH_NODES and not rep.missing_reports, stdout[-3000:]
    run = load_run(str(mcap))
    for topic, t in rep.topics.items():
        recorded = len(run[topic]) if run.has(topic) else 0
        assert t.recorded == recorded, topic                      # the table counts what the file holds
        if topic == "/disturbance":
            assert t.published is None and recorded == 0          # nobody publishes it in E1
            continue
        assert t.published == recorded, (topic, t.published, recorded)
        n_publishers = 2 if topic == PARAMETER_CHANGES else 1     # both NDI nodes can be tuned
        assert t.lost == 0 and len(t.publishers) == n_publishers, (topic, t)
    assert rep.complete and rep.lost_total == 0
    assert "loss accounting: 0 message(s) lost" in stdout
    return rep


@pytest.mark.lockstep
def test_lockstep_e1_records_zero_loss_and_counts_equal_recorded(ros_env, tmp_path):
    short = tmp_path / "short.yaml"
    short.write_text("plant:\n  ros__parameters:\n    duration_s: 3.0\n")
    mcap = tmp_path / "e1.mcap"
    r = subprocess.run(launch_argv([REPO / "config/experiments/e01_tracking.yaml", short], mcap),
                       env=ros_env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    rep = _assert_zero_loss_and_counts_equal_recorded(mcap, r.stdout)
    # Every stage computed every instant of [0, 3] s, and said so in its report.
    for topic in ("/truth/state", "/sensors/measurement", "/estimate/state", "/control/surface_command"):
        assert rep.topics[topic].published == 301, (topic, rep.topics[topic])
    assert rep.topics["/truth/state"].publishers == {"plant": 301}
    # ghv analyze shows the table.
    text = analyze(str(mcap), str(tmp_path / "report")).read_text()
    assert "## Message loss" in text and "| /truth/state | 301 | 301 | 0 | plant 301 |" in text


def test_lockstep_e1_stopped_by_sigint_mid_run_records_zero_loss(ros_env, tmp_path):
    """The other way a run ends: SIGINT to the launcher in the middle of E1. Every node stops
    wherever it is, reports, and the recorder (stopped last) still has all of it."""
    mcap = tmp_path / "e1_int.mcap"
    with ClockProbe() as clock:
        proc = subprocess.Popen(launch_argv([REPO / "config/experiments/e01_tracking.yaml"], mcap),
                                env=ros_env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        try:
            clock.wait_until(1.5, timeout=180.0, proc=proc)
            proc.send_signal(signal.SIGINT)
            out, _ = proc.communicate(timeout=60)
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    # stopped before its duration: the run is incomplete (exit status 3), and says where it stopped
    assert proc.returncode == verdict.EXIT_INCOMPLETE, out[-3000:]
    assert "the plant stopped at t = " in out and "before its duration_s" in out, out[-3000:]
    rep = _assert_zero_loss_and_counts_equal_recorded(mcap, out)
    n = rep.topics["/truth/state"].published
    assert 150 < n < 2401, n  # stopped mid-run (t >= 1.5 s, before the end at 24 s)


@pytest.mark.lockstep
def test_e4_recovery_run_records_zero_loss(ros_env, tmp_path):
    mcap = tmp_path / "e4.mcap"
    r = subprocess.run(launch_argv([REPO / "config/experiments/e04_bfsc_unstart_recovery.yaml"], mcap),
                       env=ros_env, capture_output=True, text=True, timeout=400)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    rep = _assert_zero_loss_and_counts_equal_recorded(mcap, r.stdout)
    for topic in ("/truth/state", "/control/surface_command", "/inlet/status"):
        assert rep.topics[topic].published == 2201, (topic, rep.topics[topic])
    print(loss.format_report(rep))
