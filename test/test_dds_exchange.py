"""Separate node processes exchange ghv_msgs messages over DDS (Fast DDS, loopback)."""

from __future__ import annotations

import math

import rclpy
from ghv_msgs.msg import ReferenceCommand
from mcap_ros2.reader import read_ros2_messages

from conftest import wait_for
from ghv_ros.nodes.executable import qos_for


def test_reference_process_to_this_process(ros_env, node_processes):
    node = node_processes(["reference", "--ros-args", "-p", "alpha.shape:=step", "-p", "alpha.amplitude_deg:=3.0",
                           "-p", "alpha.start_s:=0.0", "-p", "graph.reference_rate_hz:=100.0"], ros_env, "reference")
    received: list[ReferenceCommand] = []
    rclpy.init()
    try:
        sub_node = rclpy.create_node("dds_probe")
        sub_node.create_subscription(ReferenceCommand, "reference/command", received.append,
                                     qos_for("reference/command"))

        def enough():
            assert node.proc.poll() is None, node.output()
            rclpy.spin_once(sub_node, timeout_sec=0.1)
            return len(received) >= 20

        wait_for(enough, timeout=60.0, what="20 ReferenceCommand messages")
        sub_node.destroy_node()
    finally:
        rclpy.shutdown()
    assert node.interrupt() == 0
    last = received[-1]
    assert last.command_type == ReferenceCommand.ANGLES_AERO
    assert math.isclose(last.alpha, math.radians(3.0), rel_tol=1e-12)
    assert last.beta == 0.0 and math.isnan(last.phi)
    stamps = [m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec for m in received]
    assert all(b > a for a, b in zip(stamps, stamps[1:])), "stamps must increase"


def test_recorder_process_writes_what_reference_process_publishes(ros_env, node_processes, tmp_path):
    out = tmp_path / "run.mcap"
    rec = node_processes(["recorder", "--ros-args", "-p", f"output:={out}",
                          "-p", "topics:=[reference/command]"], ros_env, "recorder")
    ref = node_processes(["reference", "--ros-args", "-p", "alpha.shape:=doublet", "-p", "alpha.amplitude_deg:=4.0",
                          "-p", "alpha.start_s:=0.0", "-p", "alpha.width_s:=0.5"], ros_env, "reference")
    wait_for(lambda: rec.output().count("recording") and ref.proc.poll() is None, 30.0, what="start")
    # Wait until the recorder has matched the publisher and received a while (it logs nothing per
    # message; use the test's own subscriber as the witness that messages flow).
    rclpy.init()
    try:
        witness = rclpy.create_node("witness")
        got: list = []
        witness.create_subscription(ReferenceCommand, "reference/command", got.append,
                                    qos_for("reference/command"))

        def flowing():
            rclpy.spin_once(witness, timeout_sec=0.1)
            return len(got) >= 60

        wait_for(flowing, 60.0, what="60 messages at the witness")
        witness.destroy_node()
    finally:
        rclpy.shutdown()
    assert ref.interrupt() == 0
    assert rec.interrupt() == 0, rec.output()

    msgs = list(read_ros2_messages(str(out)))
    assert len(msgs) >= 40, rec.output()
    assert {m.channel.topic for m in msgs} == {"/reference/command"}
    assert {m.schema.name for m in msgs} == {"ghv_msgs/msg/ReferenceCommand"}
    assert msgs[0].schema.encoding == "ros2msg" and msgs[0].channel.message_encoding == "cdr"
    values = {round(math.degrees(m.ros_msg.alpha), 9) for m in msgs}
    assert values <= {4.0, -4.0, 0.0} and {4.0, -4.0} & values
    assert "offered_qos_profiles" in msgs[0].channel.metadata
    assert f"wrote {len(msgs)} messages" in rec.output()
