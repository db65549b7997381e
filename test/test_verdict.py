"""The run's verdict (recording/verdict.py) and the bring-up's matching rule
(graph.unmatched_endpoints), on reports written out by hand."""

from __future__ import annotations

from ghv_ros.graph import unmatched_endpoints
from ghv_ros.recording import loss, verdict
from ghv_ros.recording.verdict import NodeReport

LAUNCHED = ["plant", "estimator", "velocity_ndi"]


def _reports(**health):
    plant = {"reached_duration": 1, "computed_instants": 300, "rejected_commands": 0}
    return {"plant": NodeReport("plant", "run_complete", 3_000_000_000, plant),
            "estimator": NodeReport("estimator", "SIGINT", 3_000_000_000,
                                    {"stale_instants": 0, "computed_instants": 301}),
            "velocity_ndi": NodeReport("velocity_ndi", "SIGINT", 3_000_000_000,
                                       {"computed_instants": 301, **health})}


def test_complete_run():
    v = verdict.decide(_reports(), LAUNCHED, exits={n: 0 for n in LAUNCHED + ["recorder"]})
    assert v.status == verdict.COMPLETE and not v.reasons and v.exit_status() == 0
    assert v.format() == "verdict: COMPLETE"


def test_notes_do_not_degrade():
    v = verdict.decide(_reports(clipped_references=4, dropped_inputs=2, late_instants=0), LAUNCHED)
    assert v.status == verdict.COMPLETE and v.exit_status() == 0
    assert v.notes == ["4 clipped reference commands", "2 input samples dropped by fault injection"]


def test_stale_instants_degrade_unless_faults_or_allowed():
    v = verdict.decide(_reports(stale_instants=689, rejected_inputs=796), LAUNCHED)
    assert v.status == verdict.DEGRADED
    assert v.reasons == ["689 stale instants", "796 rejected input samples"]
    assert v.exit_status() == verdict.EXIT_DEGRADED and v.exit_status(allow_degraded=True) == 0
    faulted = verdict.decide(_reports(stale_instants=1), LAUNCHED, faults=["estimator:fault.drop_fraction"])
    assert faulted.status == verdict.DEGRADED and faulted.exit_status() == 0
    assert "stale_instants 1" in faulted.format() and "faults requested" in faulted.format()


def test_late_instants_against_the_threshold():
    ok = verdict.decide(_reports(late_instants=3), LAUNCHED, max_late_fraction=0.01)
    assert ok.status == verdict.COMPLETE and "3 late instants of 301" in ok.notes[0]
    bad = verdict.decide(_reports(late_instants=4), LAUNCHED, max_late_fraction=0.01)
    assert bad.status == verdict.DEGRADED and "4 late instants of 301" in bad.reasons[0]


def test_incomplete_runs():
    reports = _reports()
    del reports["estimator"]
    v = verdict.decide(reports, LAUNCHED, exits={"estimator": -9, "plant": 0, "velocity_ndi": 0})
    assert v.status == verdict.INCOMPLETE and v.exit_status(allow_degraded=True) == verdict.EXIT_INCOMPLETE
    assert v.reasons == ["node estimator sent no end-of-run report (killed by SIGKILL): it stopped before "
                         "the end of the run"]
    stopped = _reports()
    stopped["plant"] = NodeReport("plant", "SIGINT", 1_520_000_000, {"reached_duration": 0})
    v = verdict.decide(stopped, LAUNCHED)
    assert v.reasons == ["the plant stopped at t = 1.520 s (SIGINT) before its duration_s"]
    stalled = _reports()
    stalled["plant"] = NodeReport("plant", "stalled: no progress", 1_000_000_000, {"reached_duration": 0})
    assert verdict.decide(stalled, LAUNCHED).reasons == ["node plant: stalled: no progress"]
    recorder = verdict.decide(_reports(), LAUNCHED, exits={"recorder": -9})
    assert recorder.reasons == ["node recorder ended with killed by SIGKILL"]


def test_recording_with_foreign_messages_is_incomplete():
    counts = {n: {"/truth/state": 300} for n in ["plant"]}
    rep = loss.compare(counts, {"/truth/state": 600}, ["plant"])
    assert rep.extra_total == 300 and not rep.complete
    v = verdict.decide(_reports(), LAUNCHED, loss=rep)
    assert v.status == verdict.INCOMPLETE
    assert "300 message(s) that no node of this run published" in v.reasons[0]
    lost = loss.compare(counts, {"/truth/state": 299}, ["plant"])
    assert verdict.decide(_reports(), LAUNCHED, loss=lost).reasons == [
        "1 message(s) lost between the nodes and the recording"]


def test_metadata_round_trip_and_faults_requested():
    v = verdict.decide(_reports(stale_instants=2), LAUNCHED, faults=["x:fault.stop_at_s"])
    back = verdict.from_metadata(verdict.to_metadata(v))
    assert back == v
    resolved = {"estimator": {"fault.drop_topics": ["truth/state"], "fault.drop_fraction": 0.1},
                "plant": {"fault.drop_topics": [""], "fault.drop_fraction": 0.0},
                "velocity_ndi": {"fault.stop_at_s": 1.0, "fault.no_publisher_topics": ["control/surface_command"]}}
    assert verdict.faults_requested(resolved) == [
        "estimator:fault.drop_fraction", "velocity_ndi:fault.no_publisher_topics", "velocity_ndi:fault.stop_at_s"]


def test_unmatched_endpoints_names_what_is_missing():
    launched = ["plant", "velocity_ndi", "recorder"]
    full = {"plant": {"pub": {"/clock": 2}, "sub": {"/control/surface_command": 1}},
            "velocity_ndi": {"pub": {"/control/surface_command": 2}, "sub": {"/clock": 1}},
            "recorder": {"pub": {}, "sub": {"/clock": 1, "/control/surface_command": 1}}}
    assert unmatched_endpoints(full, launched) == []
    no_pub = {**full, "velocity_ndi": {"pub": {}, "sub": {"/clock": 1}},
              "plant": {"pub": {"/clock": 2}, "sub": {"/control/surface_command": 0}},
              "recorder": {"sub": {"/clock": 1, "/control/surface_command": 0}}}
    assert unmatched_endpoints(no_pub, launched) == [
        "/control/surface_command: node velocity_ndi has not created its publisher (subscribers waiting: "
        "plant, recorder)"]
    half = {**full, "plant": {"pub": {"/clock": 1}, "sub": {"/control/surface_command": 1}}}
    assert unmatched_endpoints(half, launched) == [
        "/clock: the publisher of node plant has matched 1 of its 2 subscribers (recorder, velocity_ndi)"]
    missing = {k: v for k, v in full.items() if k != "recorder"}
    assert unmatched_endpoints(missing, launched)[0] == \
        "node recorder: no bring-up report (not started, or not discovered)"
