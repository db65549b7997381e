"""The recorder acknowledges a node's end-of-run report (and so lets the node exit) only once every
sample the report counts is written, or after ``ACK_GRACE_S``: a sample still in flight when the
report, on another topic, arrives first is then not lost with its publisher.

A real recorder process; the "nodes" are publishers of a test participant over DDS."""

from __future__ import annotations

import threading
import time

from conftest import spin_until_shutdown, wait_for
from ghv_ros.analysis.load import load_run
from ghv_ros.nodes.recorder import ACK_GRACE_S
from ghv_ros.recording import loss
from ghv_ros.topics import PUBLISH_COUNTS, PUBLISH_COUNTS_ACK, RECORDER_READY


class _Peer:
    """A test participant that publishes /clock and end-of-run reports and hears the acks."""

    def __init__(self) -> None:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rosgraph_msgs.msg import Clock
        from std_msgs.msg import String

        from ghv_msgs.msg import PublishCounts
        from ghv_ros.nodes.executable import qos_for

        self._ctx = rclpy.Context()
        rclpy.init(context=self._ctx)
        self.node = rclpy.create_node("ack_peer", context=self._ctx)
        self.clock = self.node.create_publisher(Clock, "/clock", qos_for("/clock", "lockstep"))
        self.counts = self.node.create_publisher(PublishCounts, PUBLISH_COUNTS, qos_for(PUBLISH_COUNTS))
        self.acks: dict[str, float] = {}
        self.ready = False
        self.node.create_subscription(String, PUBLISH_COUNTS_ACK, self._on_ack, qos_for(PUBLISH_COUNTS))
        self.node.create_subscription(String, RECORDER_READY, self._on_ready, qos_for(PUBLISH_COUNTS))
        self._executor = SingleThreadedExecutor(context=self._ctx)
        self._executor.add_node(self.node)
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _spin(self) -> None:
        spin_until_shutdown(self._ctx, self._executor)

    def _on_ack(self, msg) -> None:
        self.acks.setdefault(msg.data, time.monotonic())

    def _on_ready(self, _msg) -> None:
        self.ready = True

    def tick(self, k: int) -> None:
        from builtin_interfaces.msg import Time
        from rosgraph_msgs.msg import Clock

        self.clock.publish(Clock(clock=Time(sec=0, nanosec=k * 10_000_000)))

    def report(self, node: str, counts: dict[str, int]) -> float:
        from ghv_msgs.msg import PublishCounts

        msg = PublishCounts(node=node, topics=list(counts), counts=list(counts.values()))
        self.counts.publish(msg)
        return time.monotonic()

    def close(self) -> None:
        import rclpy

        rclpy.shutdown(context=self._ctx)
        self._thread.join(timeout=5.0)


def test_report_is_acknowledged_once_its_samples_are_written(ros_env, node_processes, tmp_path):
    out = tmp_path / "ack.mcap"
    peer = _Peer()
    try:
        rec = node_processes(["recorder", "--ros-args", "-p", f"output:={out}", "-p", "topics:=[/clock]",
                              "-p", "expected_publishers:=[plant]", "-p", "graph.clock_mode:=lockstep"],
                             ros_env, "recorder")
        wait_for(lambda: peer.ready and peer.clock.get_subscription_count() > 0
                 and peer.counts.get_subscription_count() > 0, 60.0, what="the recorder to match /clock")
        for k in range(4):
            peer.tick(k)
        # The report counts 5 samples; the fifth goes out 1 s after it.
        sent = peer.report("plant", {"/clock": 5})
        time.sleep(1.0)
        peer.tick(4)
        wait_for(lambda: "plant" in peer.acks, 10.0, what="the acknowledgement of the plant's report")
        delay = peer.acks["plant"] - sent
        assert 1.0 <= delay < ACK_GRACE_S - 1.0, f"acknowledged {delay:.2f} s after the report"

        # A report whose samples never come is acknowledged after the grace time.
        sent = peer.report("sensors", {"/clock": 1})
        wait_for(lambda: "sensors" in peer.acks, ACK_GRACE_S + 5.0, what="the acknowledgement of the sensors' report")
        delay = peer.acks["sensors"] - sent
        assert ACK_GRACE_S - 0.5 <= delay < ACK_GRACE_S + 2.0, f"acknowledged {delay:.2f} s after the report"
        assert rec.interrupt() == 0, rec.output()
    finally:
        peer.close()
    rep = loss.from_metadata(load_run(str(out)).metadata[loss.METADATA_NAME])
    clock = rep.topics["/clock"]
    assert clock.recorded == 5 and clock.publishers == {"plant": 5, "sensors": 1}, clock
