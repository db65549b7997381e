"""Issue 8 (a): a run's recorded estimator inputs, replayed into a fresh estimator node, give back
the recorded estimates bit for bit.

A short observer-based run is flown on the graph (lockstep) and recorded. Then, in new
processes: a recorder of ``estimate/state``, an estimator node with the run's parameter files
(``use_sim_time``, lockstep) and ``ghv replay`` of the estimator's inputs only — measurements,
the surface command and the velocity-level diagnostics (the law's ν), with the recorded /clock —
with lockstep QoS, paced on the estimator's output (``--wait-for estimate/state``) so that no
input sample can be overwritten in a keep-last history, and started only once the recorder has
matched the estimator (``--wait-recorder``). ``estimate/state`` itself is not replayed.
Each replayed estimate must equal the recorded estimate of the same stamp byte for byte (CDR),
for every recorded instant: the estimator is a deterministic function of its inputs (the EnKF's
draws come from its seeded generator), so exact equality is the stated tolerance.
"""

from __future__ import annotations

import subprocess
import sys

import pytest
from mcap.reader import make_reader

from conftest import REPO, launch_argv

# Outcomes that do not depend on wall-clock timing: tools/test.sh runs these two at a time.
pytestmark = pytest.mark.lockstep

INPUTS = ("sensors/measurement", "control/surface_command", "control/velocity_diagnostics")


def raw_by_stamp(path, topic):
    """log time (= the sample's stamp, ns) -> CDR bytes of every message on ``topic``."""
    out = {}
    with open(path, "rb") as f:
        for _s, _c, m in make_reader(f).iter_messages(topics=[topic]):
            assert m.log_time not in out, f"{topic}: two samples stamped {m.log_time} ns"
            out[m.log_time] = bytes(m.data)
    return out


def replay_estimator(ros_env, tmp_path, node_processes, files, original, out_name, overrides=()):
    """Fresh estimator (+ overrides ``-p k:=v``) fed the recorded inputs; returns its recording."""
    copy = tmp_path / out_name
    ros_files = []
    for f in [REPO / "config/default.yaml"] + list(files):
        ros_files += ["--params-file", str(f)]
    rec = node_processes(["recorder", "--ros-args", *ros_files, "-p", f"output:={copy}",
                          "-p", "topics:=[estimate/state]", "-p", "expected_publishers:=[estimator]"],
                         ros_env, f"recorder_{out_name}")
    extra = []
    for o in overrides:
        extra += ["-p", o]
    est = node_processes(["estimator", "--ros-args", *ros_files, *extra], ros_env, f"estimator_{out_name}")
    r = subprocess.run(["ghv", "replay", str(original), "--topics", *INPUTS, "--clock-mode", "lockstep",
                        "--wait-for", "estimate/state", "--rate", "inf", "--discovery-s", "2",
                        "--wait-timeout-s", "60", "--wait-recorder"],
                       env=ros_env, capture_output=True, text=True, timeout=180)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:] + est.output()[-3000:]
    assert est.interrupt() == 0, est.output()[-3000:]
    assert rec.interrupt() == 0, rec.output()[-3000:]
    return copy, r.stdout


CASES = [("e09_observer_alpha3", 3.0), ("e05_enkf_ramp_low", 2.0)]


@pytest.mark.parametrize("name,duration_s", CASES, ids=[c[0] for c in CASES])
def test_replayed_inputs_reproduce_the_recorded_estimates_bit_for_bit(ros_env, tmp_path, node_processes,
                                                                      name, duration_s):
    short = tmp_path / "short.yaml"
    short.write_text(f"plant:\n  ros__parameters:\n    duration_s: {duration_s}\n")
    files = [REPO / "config/experiments" / f"{name}.yaml", short]
    original = tmp_path / "original.mcap"
    r = subprocess.run(launch_argv(files, original), env=ros_env, capture_output=True, text=True, timeout=240)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    recorded = raw_by_stamp(original, "/estimate/state")
    n = int(round(duration_s * 100)) + 1
    assert sorted(recorded) == [k * 10_000_000 for k in range(n)]  # every instant 0 .. duration_s
    for topic in INPUTS:
        assert len(raw_by_stamp(original, "/" + topic)) == n, topic

    copy, out = replay_estimator(ros_env, tmp_path, node_processes, files, original, "replayed.mcap")
    replayed = raw_by_stamp(copy, "/estimate/state")
    assert sorted(replayed) == sorted(recorded), (len(replayed), len(recorded), out)
    differ = [t for t in recorded if replayed[t] != recorded[t]]
    assert not differ, f"{len(differ)} of {n} estimates differ, first at {differ[0] * 1e-9:.2f} s"


def test_a_changed_estimator_setting_is_seen_in_the_replayed_estimates(ros_env, tmp_path, node_processes):
    """The comparison can fail: the same replay into an observer that takes the surface command
    as applied without the plant's one-sample input delay (``input_delay_samples`` 0 instead of
    1) gives other estimates from the first instants on."""
    short = tmp_path / "short.yaml"
    short.write_text("plant:\n  ros__parameters:\n    duration_s: 1.0\n")
    files = [REPO / "config/experiments/e09_observer_alpha3.yaml", short]
    original = tmp_path / "original.mcap"
    r = subprocess.run(launch_argv(files, original), env=ros_env, capture_output=True, text=True, timeout=240)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    recorded = raw_by_stamp(original, "/estimate/state")
    copy, out = replay_estimator(ros_env, tmp_path, node_processes, files, original, "changed.mcap",
                                 overrides=["input_delay_samples:=0"])
    replayed = raw_by_stamp(copy, "/estimate/state")
    assert sorted(replayed) == sorted(recorded), out
    differ = [t for t in recorded if replayed[t] != recorded[t]]
    assert len(differ) > len(recorded) // 2, len(differ)

    # No consumer: the paced replay stops with an error naming the topic and instant (exit 1);
    # a topic that is not a graph data topic, or one that is also replayed, is refused (exit 2).
    base = ["ghv", "replay", str(original), "--topics", *INPUTS, "--clock-mode", "lockstep", "--discovery-s", "0"]
    r = subprocess.run(base + ["--wait-for", "estimate/state", "--wait-timeout-s", "1"], env=ros_env,
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 1 and "no sample of estimate/state stamped 0.000 s within 1 s" in r.stderr, r.stderr
    for bad, why in (("estimate/stat", "is not a graph data topic"), ("sensors/measurement", "is also replayed")):
        r = subprocess.run(base + ["--wait-for", bad], env=ros_env, capture_output=True, text=True, timeout=60)
        assert r.returncode == 2 and why in r.stderr, r.stderr
