"""Nodes whose numerical component has not landed yet (see the issue tracker, node-graph issue).

Such a node already has its final name, executable, rate parameter, subscriptions and publishers,
so the graph's wiring, the `ros2 run` contract and start-up/shutdown are real and tested; its timer
counts the inputs it received and publishes nothing. It says so once at start-up, loudly, so that
nobody mistakes it for a working stage.
"""

from __future__ import annotations

from ghv_ros.nodes.base import GhvNode
from ghv_ros.nodes.runtime import message_class, qos_for, run
from ghv_ros.topics import BY_NAME


class PendingComponentNode(GhvNode):
    def __init__(self, name: str, rate_hz: float, inputs: tuple[str, ...], outputs: tuple[str, ...]) -> None:
        super().__init__(name)
        rate = self.declare_float("rate_hz", rate_hz, "loop rate, Hz", 1.0, 10000.0)
        mode = self.clock_mode
        self.received = {t: 0 for t in inputs}
        for topic in inputs:
            cls = message_class(BY_NAME[topic].msg_type)
            self.create_subscription(cls, topic, lambda _m, t=topic: self._count(t), qos_for(topic, mode))
        self.publishers_ = {
            t: self.create_publisher(message_class(BY_NAME[t].msg_type), t, qos_for(t, mode)) for t in outputs
        }
        self.create_timer(1.0 / rate, self._tick)
        self.get_logger().warning(
            f"node '{name}': its numerical component is not implemented yet; it subscribes to "
            f"{list(inputs)} and advertises {list(outputs)} but publishes nothing"
        )

    def _count(self, topic: str) -> None:
        self.received[topic] += 1

    def _tick(self) -> None:
        pass


def pending_main(name: str, rate_hz: float, inputs: tuple[str, ...], outputs: tuple[str, ...], args=None) -> int:
    return run(lambda: PendingComponentNode(name, rate_hz, inputs, outputs), args)
