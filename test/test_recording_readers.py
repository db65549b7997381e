"""A recorded run read by tools that know nothing of ROS or of this project: mcap-ros2-support
(with every ROS package blocked from import) and the independent rosbags library."""

import json
import subprocess
import sys

import pytest

from conftest import REPO

# Outcomes that do not depend on wall-clock timing: tools/test.sh runs these two at a time.
pytestmark = pytest.mark.lockstep

READ = r"""
import sys, json
for name in ("rclpy", "rosidl_runtime_py", "rosidl_parser", "ghv_msgs", "std_msgs", "builtin_interfaces",
             "rosgraph_msgs", "ghv_ros"):
    sys.modules[name] = None          # any import of them now fails
from pathlib import Path
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
run, bag = sys.argv[1], sys.argv[2]
counts, stamps = {}, {}
with open(run, "rb") as f:
    for schema, channel, message, msg in make_reader(f, decoder_factories=[DecoderFactory()]).iter_decoded_messages():
        counts[channel.topic] = counts.get(channel.topic, 0) + 1
        st = msg.header.stamp if hasattr(msg, "header") else msg.clock
        stamps.setdefault(channel.topic, []).append(st.sec * 10**9 + st.nanosec)
from rosbags.highlevel import AnyReader
rb_counts, rb_types = {}, {}
with AnyReader([Path(bag)]) as reader:
    for conn, t, raw in reader.messages():
        msg = reader.deserialize(raw, conn.msgtype)
        rb_counts[conn.topic] = rb_counts.get(conn.topic, 0) + 1
        rb_types[conn.topic] = conn.msgtype
        st = msg.header.stamp if hasattr(msg, "header") else msg.clock
        assert t == st.sec * 10**9 + st.nanosec, (conn.topic, t)   # log time = sample stamp
print(json.dumps({"counts": counts, "rb_counts": rb_counts, "rb_types": rb_types,
                  "truth_stamps": stamps["/truth/state"]}))
"""


def test_run_decodes_completely_without_ros_and_with_rosbags(ros_env, tmp_path):
    run = tmp_path / "run.mcap"
    extra = tmp_path / "short.yaml"
    extra.write_text("plant:\n  ros__parameters:\n    duration_s: 2.0\n")
    r = subprocess.run([sys.executable, "-P", "-m", "ghv_ros.cli.main", "launch", "--params",
                        str(REPO / "config/experiments/e01_tracking.yaml"), "--params", str(extra),
                        "--record", str(run)], env=ros_env, capture_output=True, text=True, timeout=240)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    bag = tmp_path / "bag"
    r = subprocess.run(["ghv", "bag", str(run), str(bag)], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    r = subprocess.run([sys.executable, "-P", "-c", READ, str(run), str(bag)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["counts"] == out["rb_counts"]
    for topic in ("/truth/state", "/sensors/measurement", "/estimate/state", "/control/surface_command",
                  "/control/body_rate_command", "/inlet/status", "/reference/command"):
        assert out["counts"][topic] == 201, topic           # 2 s at 100 Hz, every instant
    assert out["rb_types"]["/truth/state"] == "ghv_msgs/msg/VehicleState"
    assert out["truth_stamps"] == [k * 10_000_000 for k in range(201)]
