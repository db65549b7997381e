"""StageNode: a sampled stage of the graph, with the latency semantics of components/schedule.py.

A stage runs at the instants t = k·P of its period P (parameter ``graph.<stage>_rate_hz``), on the
node clock (``use_sim_time``: simulated time from the plant's /clock).

* lockstep: the stage computes instant t as soon as the node clock has reached t and every
  required input's latest sample at or before t has arrived (checked on every input and on every
  tick of its timer); outputs are stamped t. Nothing is skipped, so the run is deterministic.
* realtime: its timer fires at each instant and the stage computes at once with what it has
  (the exact sample when it has arrived, else the newest older one); every instant computed
  without its exact inputs is counted as late, and the count is logged at shutdown.

Subclasses declare inputs with ``add_input`` and implement ``compute(t_ns, inputs)``, which
publishes. Messages are matched by ``header.stamp`` (the instant of the producer's sample).
"""

from __future__ import annotations

from rclpy.time import Time
from rosgraph_msgs.msg import Clock

from ghv_ros.components.schedule import InputSpec, TickInputs
from ghv_ros.graph import PRODUCER
from ghv_ros.nodes.base import GhvNode
from ghv_ros.nodes.runtime import qos_for


def stamp_ns_of(t) -> int:
    return t.sec * 1_000_000_000 + t.nanosec


def stamp_ns(stamp) -> int:
    return stamp_ns_of(stamp)


class StageNode(GhvNode):
    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.period_ns = self.stage_periods_ns.get(name, 0)
        self.inputs = TickInputs([])
        self._next_ns = 0
        self.late_instants = 0
        self.computed_instants = 0

    # -- set-up ---------------------------------------------------------------------------
    def add_input(self, topic: str, msg_cls, required: bool = True) -> None:
        producer = PRODUCER[topic]
        spec = InputSpec(topic, self.stage_periods_ns[producer], required)
        self.inputs.add_spec(spec)
        self.create_subscription(msg_cls, topic, lambda m, t=topic: self._on_input(t, m),
                                 qos_for(topic, self.clock_mode))

    def publisher(self, msg_cls, topic: str):
        return self.create_publisher(msg_cls, topic, qos_for(topic, self.clock_mode))

    def start_timer(self) -> None:
        """Start the stage's timer (call at the end of the subclass constructor)."""
        self.create_timer(self.period_ns * 1e-9, self._on_timer)
        if self.clock_mode == "lockstep" and self.get_parameter("use_sim_time").value:
            # Lockstep must not depend on when a sim-time timer notices a clock jump (a timer
            # created before the first /clock may not): every /clock sample also advances.
            self.create_subscription(Clock, "/clock", self._on_clock, qos_for("/clock", self.clock_mode))
        self._advance()  # instant 0 needs no timer tick

    # -- scheduling -----------------------------------------------------------------------
    def _on_input(self, topic: str, msg) -> None:
        self.inputs.add(topic, stamp_ns(msg.header.stamp), msg)
        if self.clock_mode == "lockstep":
            self._advance()

    def _on_timer(self) -> None:
        self._advance()

    def _on_clock(self, msg: Clock) -> None:
        # This callback may run before the node's own time source has taken the sample.
        self._advance(max(self._now_ns(), stamp_ns_of(msg.clock)))

    def _now_ns(self) -> int:
        return self.get_clock().now().nanoseconds

    def _advance(self, now: int | None = None) -> None:
        now = self._now_ns() if now is None else now
        while self._next_ns <= now:
            t = self._next_ns
            if self.clock_mode == "lockstep":
                if not self.inputs.ready(t):
                    return
            elif not self.inputs.ready(t):
                self.late_instants += 1
            values = {topic: self.inputs.get(topic, t) for topic in self.inputs.inputs}
            self._next_ns += self.period_ns
            if any(values[k] is None for k, s in self.inputs.inputs.items() if s.required):
                continue  # realtime start-up: nothing received yet
            self.compute(t, values)
            self.computed_instants += 1

    def compute(self, t_ns: int, inputs: dict) -> None:  # pragma: no cover - abstract
        raise NotImplementedError

    @staticmethod
    def stamp(msg, t_ns: int) -> None:
        msg.header.stamp = Time(nanoseconds=t_ns).to_msg()

    def close(self) -> None:
        print(f"[{self.get_name()}] {self.computed_instants} instants computed, "
              f"{self.late_instants} without their exact inputs ({self.clock_mode})", flush=True)
