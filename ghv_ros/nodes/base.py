"""Base class of the ghv_ros nodes: declared, described, range-checked parameters.

Every parameter is declared with a description and, for numbers, its allowed range, so that
``--params-file`` YAML (``node_name: ros__parameters: ...``) is checked at start-up and a bad value
stops the node with a message naming the parameter and the allowed values.

Every node also counts the messages it publishes per topic (publishers made with
``counted_publisher``) and, at the end of its run (``end_of_run``, called by ``runtime.run``),
publishes the counts once on /ghv/publish_counts for the recorder's loss accounting.
"""

from __future__ import annotations

import inspect
import math
import sys
import time

import yaml
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.duration import Duration
from rclpy.node import Node

from ghv_ros.components.schedule import period_ns
from ghv_ros.graph import CLOCK_MODES, DEFAULT_RATES_HZ
from ghv_ros.nodes.runtime import ConfigurationError, qos_for, say
from ghv_ros.topics import PUBLISH_COUNTS, PUBLISH_COUNTS_ACK

# Parameters rclpy itself may receive for any node.
_ROS_OWN = {"use_sim_time", "start_type_description_service", "qos_overrides"}


def params_files(argv: list[str] | None = None) -> list[str]:
    """The --params-file arguments of this process's command line, in order."""
    argv = sys.argv if argv is None else argv
    return [argv[i + 1] for i, a in enumerate(argv[:-1]) if a == "--params-file"]


def plain_callback(method):
    """A timer callback calling ``method()``, with its (empty) signature given up front.

    rclpy's executors inspect a timer callback's signature at every call, to see whether it
    takes a ``TimerInfo``; for a bound method that costs ~30 µs per tick in every node (measured
    with GHV_PROFILE_DIR: ``inspect.signature`` under ``spin_once``). A function with a preset
    ``__signature__`` is answered at once."""
    def callback() -> None:
        method()
    callback.__signature__ = inspect.Signature()
    return callback


class CountingPublisher:
    """A publisher that counts the messages it publishes (everything else is the rclpy publisher's)."""

    def __init__(self, publisher) -> None:
        self._publisher = publisher
        self.count = 0

    def publish(self, msg) -> None:
        self._publisher.publish(msg)
        self.count += 1

    def __getattr__(self, name):
        return getattr(self._publisher, name)


class GhvNode(Node):
    """Every ghv_ros node: declared parameters, the graph's clock mode and stage rates, and the
    end-of-run publish counts."""

    #: Wall time, s, a node waits at the end of its run for the recorder to acknowledge its counts.
    #: Wall time, s, a node waits at the end of its run for its counts publisher to match one.
    COUNTS_MATCH_TIMEOUT_S = 1.5
    COUNTS_ACK_TIMEOUT_S = 5.0   # a loaded recorder, 12 streams behind, can take seconds to ack

    def __init__(self, name: str, report_counts: bool = True) -> None:
        super().__init__(name)
        self.clock_mode = self.declare_choice("graph.clock_mode", "lockstep", "graph clock mode", CLOCK_MODES)
        self.stage_periods_ns: dict[str, int] = {}
        for stage, rate in DEFAULT_RATES_HZ.items():
            hz = self.declare_float(f"graph.{stage}_rate_hz", rate, f"rate of the {stage} stage, Hz", 0.1, 10000.0)
            self.stage_periods_ns[stage] = period_ns(rate_hz=hz)
        self._counted: list[CountingPublisher] = []
        self._counts_pub = None
        self._acked = False
        if report_counts:
            from ghv_msgs.msg import PublishCounts
            from std_msgs.msg import String

            # Created now, not at the end: the recorder must have matched them long before.
            self._counts_pub = self.create_publisher(PublishCounts, PUBLISH_COUNTS, qos_for(PUBLISH_COUNTS))
            self._ack_sub = self.create_subscription(String, PUBLISH_COUNTS_ACK, self._on_ack,
                                                     qos_for(PUBLISH_COUNTS))

    # -- publish counts -------------------------------------------------------------------------
    def counted_publisher(self, msg_cls, topic: str, qos) -> CountingPublisher:
        """A publisher whose messages are counted for the end-of-run report."""
        pub = CountingPublisher(self.create_publisher(msg_cls, topic, qos))
        self._counted.append(pub)
        return pub

    def publish_counts(self) -> dict[str, int]:
        """topic (fully qualified) -> messages published so far by this node."""
        out: dict[str, int] = {}
        for pub in self._counted:
            out[pub.topic_name] = out.get(pub.topic_name, 0) + pub.count
        return out

    def run_time_ns(self) -> int:
        """The node's time, ns (simulated time with use_sim_time), for the end-of-run stamp."""
        return self.get_clock().now().nanoseconds

    def _on_ack(self, msg) -> None:
        if msg.data == self.get_name():
            self._acked = True

    def end_of_run(self, executor, reason: str) -> bool:
        """Publish this node's counts once, then wait (at most ``COUNTS_ACK_TIMEOUT_S`` of wall
        time) for the recorder's acknowledgement. Only the acknowledgement subscription is
        waited on (its own wait set): no other callback runs, so the counts stay exact.
        Returns whether the recorder acknowledged."""
        if self._counts_pub is None:
            return False
        from ghv_msgs.msg import PublishCounts
        from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
        from rclpy.time import Time

        counts = self.publish_counts()
        msg = PublishCounts()
        msg.header.stamp = Time(nanoseconds=self.run_time_ns()).to_msg()
        msg.node = self.get_name()
        msg.reason = reason
        msg.topics = list(counts)
        msg.counts = [int(v) for v in counts.values()]
        # A node stopped early in a run may not have matched the recorder's counts subscription
        # yet (discovery): give it a moment, then publish; no match at all means no recorder.
        match_deadline = time.monotonic() + self.COUNTS_MATCH_TIMEOUT_S
        while self._counts_pub.get_subscription_count() == 0 and time.monotonic() < match_deadline:
            time.sleep(0.05)
        self._counts_pub.publish(msg)
        if self._counts_pub.get_subscription_count() == 0:
            return False  # no recorder: nobody to wait for
        deadline = time.monotonic() + self.COUNTS_ACK_TIMEOUT_S
        wait_set = _rclpy.WaitSet(1, 0, 0, 0, 0, 0, self.context.handle)
        sub = self._ack_sub
        while not self._acked and time.monotonic() < deadline:
            wait_set.clear_entities()
            wait_set.add_subscription(sub.handle)
            wait_set.wait(100_000_000)  # ns
            if sub.handle.pointer in wait_set.get_ready_entities("subscription"):
                taken = sub.handle.take_message(sub.msg_type, sub.raw)
                if taken is not None:
                    self._on_ack(taken[0])
        if not self._acked:
            say(f"[{self.get_name()}] the recorder did not acknowledge the publish counts within "
                  f"{self.COUNTS_ACK_TIMEOUT_S} s (no recorder, or it is gone)", flush=True)
        return self._acked

    def declare_fault_injection(self):
        """``fault.drop_topics``, ``fault.drop_fraction``, ``fault.drop_seed``: the seeded loss
        of a fraction of the listed topics' samples at this subscriber (README, "Faults");
        returns the ``DropInjector`` (inactive by default)."""
        from ghv_ros.components.input_guard import DropInjector
        from ghv_ros.topics import DATA_TOPICS

        topics = [t for t in self.declare_list(
            "fault.drop_topics", [""], "fault injection: topics of which this subscriber drops a fraction") if t]
        known = {t.lstrip("/") for t in DATA_TOPICS}
        unknown = [t for t in topics if t.lstrip("/") not in known]
        if unknown:
            raise ConfigurationError(
                f"parameter 'fault.drop_topics' of node '{self.get_name()}'{self._where('fault.drop_topics')} "
                f"names unknown topics {unknown}; allowed: {sorted(known)}")
        fraction = self.declare_float("fault.drop_fraction", 0.0,
                                      "fault injection: fraction of the samples of fault.drop_topics dropped, 1",
                                      0.0, 1.0)
        seed = self.declare_int("fault.drop_seed", 0, "fault injection: seed of the drop decisions", 0, 2**62)
        return DropInjector(fraction, seed, topics)

    @staticmethod
    def _param_sections(section: str):
        """(file, parameters of ``section``) for every --params-file of this process."""
        for path in params_files():
            try:
                with open(path, encoding="utf-8") as f:
                    doc = yaml.safe_load(f) or {}
            except (OSError, yaml.YAMLError):
                continue  # rclpy itself reports an unreadable file
            yield path, ((doc.get(section) or {}).get("ros__parameters") or {})

    def _where(self, key: str) -> str:
        """Which parameter file sets this node's parameter ``key`` (for error messages)."""
        files = []
        for section in (self.get_name(), "/" + self.get_name(), "/**"):
            files += [path for path, params in self._param_sections(section) if key in params and path not in files]
        return f" (set in {', '.join(files)})" if files else ""

    def _wildcard_keys(self) -> set[str]:
        """Keys set only for all nodes (``/**`` sections): each node takes the ones it has."""
        return {k for _path, params in self._param_sections("/**") for k in params}

    def declare_config(self, cls, prefix: str = "", skip: tuple[str, ...] = (), fixed: dict | None = None):
        """Declare every field of a component config dataclass as a parameter and build it."""
        from ghv_ros.components.config_io import config_from_params, field_defaults

        values = {}
        for name, default in field_defaults(cls).items():
            if name in skip:
                continue
            key = prefix + name
            try:
                values[name] = self.declare_parameter(
                    key, default, ParameterDescriptor(description=f"{cls.__name__}.{name}")).value
            except Exception as exc:
                raise ConfigurationError(
                    f"parameter '{key}' of node '{self.get_name()}'{self._where(key)}: {exc}") from None
        try:
            return config_from_params(cls, values, f" of node '{self.get_name()}'", fixed)
        except ValueError as exc:
            raise ConfigurationError(f"{exc}{'; files: ' + ', '.join(params_files()) if params_files() else ''}") from None

    def check_unknown_parameters(self) -> None:
        """Refuse parameters given for this node (in its own file section or on the command line)
        that it does not have."""
        unknown = sorted(set(self._parameter_overrides) - set(self._parameters) - _ROS_OWN
                         - self._wildcard_keys())
        if unknown:
            where = "; ".join(f"'{k}'{self._where(k)}" for k in unknown)
            raise ConfigurationError(
                f"node '{self.get_name()}' has no parameter {where}; its parameters are: "
                f"{', '.join(sorted(set(self._parameters) - _ROS_OWN))}")

    def declare_float(self, name: str, default: float, description: str,
                      low: float = -math.inf, high: float = math.inf, allow_nan: bool = False) -> float:
        """Declare a double parameter in [low, high] (or NaN where allowed); return its value."""
        desc = ParameterDescriptor(description=description)
        if math.isfinite(low) and math.isfinite(high) and not allow_nan:
            desc.floating_point_range = [FloatingPointRange(from_value=low, to_value=high, step=0.0)]
        try:
            value = float(self.declare_parameter(name, float(default), desc).value)
        except Exception as exc:  # rclpy raises several types for type/range violations
            raise ConfigurationError(
                f"parameter '{name}' of node '{self.get_name()}'{self._where(name)}: {exc} "
                f"(allowed: float in [{low}, {high}])"
            ) from None
        if math.isnan(value) and allow_nan:
            return value
        if not (low <= value <= high):
            raise ConfigurationError(
                f"parameter '{name}' of node '{self.get_name()}'{self._where(name)} = {value!r} "
                f"is outside [{low}, {high}]"
            )
        return value

    def declare_int(self, name: str, default: int, description: str,
                    low: int = -(2**63), high: int = 2**63 - 1) -> int:
        desc = ParameterDescriptor(description=description)
        desc.integer_range = [IntegerRange(from_value=low, to_value=high, step=1)]
        try:
            return int(self.declare_parameter(name, int(default), desc).value)
        except Exception as exc:
            raise ConfigurationError(
                f"parameter '{name}' of node '{self.get_name()}'{self._where(name)}: {exc} "
                f"(allowed: integer in [{low}, {high}])"
            ) from None

    def declare_choice(self, name: str, default: str, description: str, choices: tuple[str, ...]) -> str:
        desc = ParameterDescriptor(description=f"{description} (one of {', '.join(choices)})")
        try:
            value = str(self.declare_parameter(name, default, desc).value)
        except Exception as exc:
            raise ConfigurationError(
                f"parameter '{name}' of node '{self.get_name()}'{self._where(name)}: {exc} "
                f"(allowed: {list(choices)})"
            ) from None
        if value not in choices:
            raise ConfigurationError(
                f"parameter '{name}' of node '{self.get_name()}'{self._where(name)} = {value!r}; "
                f"allowed: {list(choices)}"
            )
        return value

    def declare_list(self, name: str, default: list, description: str):
        """Declare a list parameter (strings or numbers); its elements are checked by the caller."""
        try:
            value = self.declare_parameter(name, default, ParameterDescriptor(description=description)).value
            return [] if value is None else list(value)  # `key: []` in YAML has no ROS type: empty list
        except Exception as exc:
            raise ConfigurationError(
                f"parameter '{name}' of node '{self.get_name()}'{self._where(name)}: {exc}") from None
