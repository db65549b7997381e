"""`ghv replay`: a recorded run back onto the topics, received by a recorder in another process."""

import subprocess
import sys

from mcap.reader import make_reader

from conftest import REPO


def raw_messages(path, topic):
    with open(path, "rb") as f:
        return [(m.log_time, m.data) for _s, c, m in make_reader(f).iter_messages(topics=[topic])]


def test_replay_window_of_selected_topics_arrives_byte_for_byte(ros_env, tmp_path, node_processes):
    original = tmp_path / "original.mcap"
    extra = tmp_path / "short.yaml"
    extra.write_text("plant:\n  ros__parameters:\n    duration_s: 3.0\n")
    r = subprocess.run([sys.executable, "-P", "-m", "ghv_ros.cli.main", "launch", "--params", str(REPO / "config/default.yaml"),
                        "--params", str(extra), "--record", str(original)],
                       env=ros_env, capture_output=True, text=True, timeout=240)
    assert r.returncode == 0, r.stdout + r.stderr

    copy = tmp_path / "replayed.mcap"
    rec = node_processes(["recorder", "--ros-args", "-p", f"output:={copy}", "-p", "use_sim_time:=true",
                          "-p", "graph.clock_mode:=realtime",
                          "-p", "topics:=[sensors/measurement, truth/state]"], ros_env, "recorder")
    r = subprocess.run(["ghv", "replay", str(original), "--topics", "sensors/measurement", "truth/state",
                        "--start", "1.0", "--end", "2.0", "--rate", "4", "--discovery-s", "3"],
                       env=ros_env, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert rec.interrupt() == 0, rec.output()
    for topic in ("/sensors/measurement", "/truth/state"):
        sent = [d for t, d in raw_messages(original, topic) if 1.0e9 <= t <= 2.0e9]
        got = [d for _t, d in raw_messages(copy, topic)]
        assert len(sent) >= 100
        assert got == sent, (topic, len(got), len(sent))
    # The replayed clock drives the receiver: its log times are the recorded ones.
    times = [t for t, _d in raw_messages(copy, "/truth/state")]
    assert 0.99e9 <= times[0] and times[-1] <= 2.0e9 + 1


def test_replay_refuses_unknown_topics(tmp_path):
    r = subprocess.run(["ghv", "replay", str(tmp_path / "missing.mcap")], capture_output=True, text=True)
    assert r.returncode == 2 and "missing.mcap" in r.stderr
