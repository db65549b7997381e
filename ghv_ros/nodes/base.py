"""Base class of the ghv_ros nodes: declared, described, range-checked parameters.

Every parameter is declared with a description and, for numbers, its allowed range, so that
``--params-file`` YAML (``node_name: ros__parameters: ...``) is checked at start-up and a bad value
stops the node with a message naming the parameter and the allowed values.

Every node also counts the messages it publishes per topic (publishers made with
``counted_publisher``) and, at the end of its run (``end_of_run``, called by ``runtime.run``),
publishes the counts and its health counters once on /ghv/publish_counts, for the recorder's
loss accounting and the run's verdict (``ghv_ros/recording/verdict.py``).

Managed bring-up: every node is a lifecycle node (``rclpy.lifecycle``). Constructing it declares
and checks its parameters and creates its endpoints (so that a bad value refuses at once and
discovery runs while the manager connects); *configure* starts the node's bring-up reports on
/ghv/bringup (its endpoints and how many peers each has matched, ``bringup_report``);
*activate* starts its run (``on_run_start``): before it, no node publishes graph data. ``ghv
launch`` (``ghv_ros/cli/bringup.py``) configures every node, waits until every endpoint of the
graph has matched, then activates them, the plant last. With ``autostart`` (the default for a
node started on its own) the node configures and activates itself at start.
"""

from __future__ import annotations

import inspect
import json
import sys
import time

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.clock import Clock as RclClock, ClockType
from rclpy.lifecycle import LifecycleNode, TransitionCallbackReturn

from ghv_ros.runtime import param_yaml
from ghv_ros.runtime.graph_parameters import FAULT_DROP_PARAMETERS, GRAPH_NODE_PARAMETERS
from ghv_ros.runtime.schedule import period_ns
from ghv_ros.graph import DEFAULT_RATES_HZ
from ghv_ros.nodes.executable import ConfigurationError, qos_for, say
from ghv_ros.topics import BRINGUP, PUBLISH_COUNTS, PUBLISH_COUNTS_ACK, bringup_endpoint

# Parameters rclpy itself may receive for any node.
_ROS_OWN = {"use_sim_time", "start_type_description_service", "qos_overrides"}


def params_files(argv: list[str] | None = None) -> list[str]:
    """The --params-file arguments of this process's command line, in order."""
    argv = sys.argv if argv is None else argv
    return [argv[i + 1] for i, a in enumerate(argv[:-1]) if a == "--params-file"]


def _params_file(path: str) -> dict | None:
    """The parsed parameter file ``path``, None when it cannot be read."""
    try:
        return param_yaml.load(path) or {}
    except ValueError:
        return None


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


class _DroppingPublisher:
    """Stands in for a publisher that a fault parameter (``fault.no_publisher_topics``) says the
    node never creates: it has a topic name and publishes nothing."""

    def __init__(self, topic_name: str) -> None:
        self.topic_name = topic_name

    def publish(self, _msg) -> None:
        pass

    def get_subscription_count(self) -> int:
        return 0


class GhvNode(LifecycleNode):
    """Every ghv_ros node: declared parameters, the graph's clock mode and stage rates, the
    managed bring-up, and the end-of-run report (publish counts and health counters)."""

    #: Wall time, s, a node waits at the end of its run for its counts publisher to match one.
    COUNTS_MATCH_TIMEOUT_S = 1.5
    #: Wall time, s, a node waits at the end of its run for every subscriber of its report (the
    #: recorder, the launcher) to acknowledge it; a loaded recorder can take seconds.
    COUNTS_ACK_TIMEOUT_S = 5.0
    #: Wall time, s, between two checks of the node's endpoints while it is not active.
    BRINGUP_CHECK_S = 0.1

    #: The node computes and publishes graph data (set by the lifecycle's activate transition).
    active = False
    #: Why the node ended its own run, when not simply at its end (the plant: "diverged: ...",
    #: "stalled: ...", "another graph: ..."); reported in the end-of-run report.
    end_reason = ""
    #: Process exit status of a run the node ended itself (runtime.run): 0, or 3 (incomplete).
    exit_status = 0

    def __init__(self, name: str, report_counts: bool = True) -> None:
        super().__init__(name)
        v = self.declare_schema(GRAPH_NODE_PARAMETERS)
        self.autostart = v["autostart"]
        self.run_id = v["run_id"]
        self._no_publisher = {t.lstrip("/") for t in v["fault.no_publisher_topics"] if t}
        self._bringup_last = ""
        self.clock_mode = v["graph.clock_mode"]
        self.stage_periods_ns: dict[str, int] = {}
        for stage in DEFAULT_RATES_HZ:
            key = f"graph.{stage}_rate_hz"
            try:
                self.stage_periods_ns[stage] = period_ns(rate_hz=v[key])
            except ValueError as exc:
                raise ConfigurationError(f"parameter '{key}' of node '{self.get_name()}'{self._where(key)}: "
                                         f"{exc}") from None
        self._counted: list[CountingPublisher] = []
        self._counts_pub = None
        self._acks = 0
        if report_counts:
            from ghv_msgs.msg import PublishCounts
            from std_msgs.msg import String

            # Created now, not at the end: the recorder must have matched them long before.
            self._counts_pub = self.create_publisher(PublishCounts, PUBLISH_COUNTS, qos_for(PUBLISH_COUNTS))
            self._ack_sub = self.create_subscription(String, PUBLISH_COUNTS_ACK, self._on_ack,
                                                     qos_for(PUBLISH_COUNTS))
        # Bring-up reports from the first spin on, before any transition: a lifecycle manager
        # transitions only the nodes that report its run id (two graphs' nodes of one name share
        # one /<name>/change_state service).
        from std_msgs.msg import String

        self._bringup_pub = self.create_publisher(String, BRINGUP, qos_for(PUBLISH_COUNTS))
        self._bringup_timer = self.create_timer(self.BRINGUP_CHECK_S, plain_callback(self._report_bringup),
                                                clock=RclClock(clock_type=ClockType.STEADY_TIME))

    # -- lifecycle --------------------------------------------------------------------------------
    def on_configure(self, state) -> TransitionCallbackReturn:
        """Report the endpoints at once (they exist since construction)."""
        self._report_bringup()
        return TransitionCallbackReturn.SUCCESS

    def on_activate(self, state) -> TransitionCallbackReturn:
        """Start the run."""
        if not self.active:
            self.active = True
            self._bringup_timer.cancel()
            self.on_run_start()
        return TransitionCallbackReturn.SUCCESS

    def on_deactivate(self, state) -> TransitionCallbackReturn:
        self.get_logger().error("a run cannot be paused: deactivate refused (stop the node to end its run)")
        return TransitionCallbackReturn.FAILURE

    def on_run_start(self) -> None:
        """What the node does first when activated (subclasses: the plant's t = 0, a stage's first
        instant)."""

    def bringup_report(self) -> dict:
        """This node's endpoints on the graph's topics and the number of peers each has matched:
        {"node", "run_id", "pub": {topic: matched subscriptions}, "sub": {topic: matched
        publishers}} (topics fully qualified; several endpoints on one topic: the smallest)."""
        pub: dict[str, int] = {}
        sub: dict[str, int] = {}
        for p in self.publishers:
            if bringup_endpoint(p.topic_name):
                pub[p.topic_name] = min(pub.get(p.topic_name, 1 << 30), p.get_subscription_count())
        for s in self.bringup_subscriptions():
            if bringup_endpoint(s.topic_name):
                sub[s.topic_name] = min(sub.get(s.topic_name, 1 << 30), s.get_publisher_count())
        return {"node": self.get_name(), "run_id": self.run_id, "pub": pub, "sub": sub}

    def bringup_subscriptions(self):
        """The subscriptions whose matching the bring-up waits for (the recorder adds its streams')."""
        return list(self.subscriptions)

    def _report_bringup(self) -> None:
        from std_msgs.msg import String

        text = json.dumps(self.bringup_report(), sort_keys=True)
        if text != self._bringup_last:
            self._bringup_last = text
            self._bringup_pub.publish(String(data=text))

    # -- publish counts -------------------------------------------------------------------------
    def counted_publisher(self, msg_cls, topic: str, qos) -> CountingPublisher:
        """A publisher whose messages are counted for the end-of-run report (none at all for a
        topic of ``fault.no_publisher_topics``)."""
        if topic.lstrip("/") in self._no_publisher:
            self.get_logger().warning(f"fault injection: no publisher for {topic} (fault.no_publisher_topics)")
            pub = CountingPublisher(_DroppingPublisher(self.resolve_topic_name(topic)))
        else:
            pub = CountingPublisher(self.create_publisher(msg_cls, topic, qos))
        self._counted.append(pub)
        return pub

    def health_counts(self) -> dict[str, int]:
        """Health counters of the node's run for its end-of-run report (subclasses add theirs)."""
        return {}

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
            self._acks += 1

    def end_of_run(self, executor, reason: str) -> bool:
        """Publish this node's report once, then wait (at most ``COUNTS_ACK_TIMEOUT_S`` of wall
        time) for the acknowledgement of every subscriber it matched (the recorder, the
        launcher: each sends the node's name once). Only the acknowledgement subscription is
        waited on (its own wait set): no other callback runs, so the counts stay exact.
        Returns whether every subscriber acknowledged."""
        if self._counts_pub is None or not self.active:
            return False  # no recorder to report to, or no run: the graph was never brought up
        from ghv_msgs.msg import PublishCounts
        from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
        from rclpy.time import Time

        counts = self.publish_counts()
        msg = PublishCounts()
        msg.header.stamp = Time(nanoseconds=self.run_time_ns()).to_msg()
        msg.node = self.get_name()
        msg.run_id = self.run_id
        msg.reason = self.end_reason or reason
        msg.topics = list(counts)
        msg.counts = [int(v) for v in counts.values()]
        health = self.health_counts()
        msg.health = list(health)
        msg.health_counts = [max(0, int(v)) for v in health.values()]
        # A node stopped early in a run may not have matched the recorder's counts subscription
        # yet (discovery): give it a moment, then publish; no match at all means no recorder.
        match_deadline = time.monotonic() + self.COUNTS_MATCH_TIMEOUT_S
        while self._counts_pub.get_subscription_count() == 0 and time.monotonic() < match_deadline:
            time.sleep(0.05)
        self._counts_pub.publish(msg)
        readers = self._counts_pub.get_subscription_count()
        if readers == 0:
            return False  # no recorder, no launcher: nobody to wait for
        deadline = time.monotonic() + self.COUNTS_ACK_TIMEOUT_S
        wait_set = _rclpy.WaitSet(1, 0, 0, 0, 0, 0, self.context.handle)
        sub = self._ack_sub
        while self._acks < readers and time.monotonic() < deadline:
            wait_set.clear_entities()
            wait_set.add_subscription(sub.handle)
            wait_set.wait(100_000_000)  # ns
            if sub.handle.pointer in wait_set.get_ready_entities("subscription"):
                taken = sub.handle.take_message(sub.msg_type, sub.raw)
                if taken is not None:
                    self._on_ack(taken[0])
        if self._acks < readers:
            say(f"[{self.get_name()}] {self._acks} of {readers} subscribers acknowledged the end-of-run report "
                f"within {self.COUNTS_ACK_TIMEOUT_S} s (the recorder or the launcher is gone)", flush=True)
        return self._acks >= readers

    def declare_fault_injection(self):
        """``fault.drop_topics``, ``fault.drop_fraction``, ``fault.drop_seed``: the seeded loss
        of a fraction of the listed topics' samples at this subscriber (README, "Faults");
        returns the ``DropInjector`` (inactive by default)."""
        from ghv_ros.runtime.input_gate import DropInjector
        from ghv_ros.topics import DATA_TOPICS

        v = self.declare_schema(FAULT_DROP_PARAMETERS)
        topics = [t for t in v["fault.drop_topics"] if t]
        known = {t.lstrip("/") for t in DATA_TOPICS}
        unknown = [t for t in topics if t.lstrip("/") not in known]
        if unknown:
            raise ConfigurationError(
                f"parameter 'fault.drop_topics' of node '{self.get_name()}'{self._where('fault.drop_topics')} "
                f"names unknown topics {unknown}; allowed: {sorted(known)}")
        return DropInjector(v["fault.drop_fraction"], v["fault.drop_seed"], topics)

    @staticmethod
    def _param_sections(section: str):
        """(file, parameters of ``section``) for every --params-file of this process."""
        for path in params_files():
            doc = _params_file(path)
            if doc is not None:  # rclpy itself reports an unreadable file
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

    def declare_config(self, cls, prefix: str = "", skip: tuple[str, ...] = (), fixed: dict | None = None,
                       tunable=()):
        """Declare every field of a component config dataclass as a parameter (its schema,
        ``runtime.parameters.config_schema``: description, unit, read-only unless in
        ``tunable``) and build the configuration."""
        from ghv_ros.runtime.config_io import config_from_params
        from ghv_ros.runtime.parameters import config_schema

        values = {s.name[len(prefix):]: self.declare_spec(s)
                  for s in config_schema(cls, prefix, skip, tunable)}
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

    def declare_spec(self, spec):
        """Declare the parameter of a schema entry (``runtime.parameters.ParamSpec``) with its
        full descriptor (description with unit, range, ``read_only`` unless tunable in flight)
        and return its checked value; ConfigurationError naming node, parameter and file."""
        desc = ParameterDescriptor(description=spec.text(), read_only=not spec.tunable)
        if spec.type is float and spec.low is not None and spec.high is not None and not spec.allow_nan:
            desc.floating_point_range = [FloatingPointRange(from_value=float(spec.low),
                                                            to_value=float(spec.high), step=0.0)]
        elif spec.type is int and spec.low is not None and spec.high is not None:
            desc.integer_range = [IntegerRange(from_value=int(spec.low), to_value=int(spec.high), step=1)]
        if spec.choices:
            desc.additional_constraints = f"one of: {', '.join(spec.choices)}"
        default = list(spec.default) if spec.type is tuple else spec.default

        def where() -> str:  # which files set it: read only for a message
            return f"parameter '{spec.name}' of node '{self.get_name()}'{self._where(spec.name)}"

        try:
            value = self.declare_parameter(spec.name, default, desc).value
        except Exception as exc:  # rclpy raises several types for type/range violations
            raise ConfigurationError(f"{where()}: {exc} (allowed: {spec.allowed()})") from None
        if spec.type is tuple:
            value = () if value is None else tuple(value)  # `key: []` in YAML has no ROS type
        err = spec.problem(value)
        if err:
            raise ConfigurationError(f"{where()} {err}")
        return value

    def declare_schema(self, schema) -> dict:
        """{name: value} of every entry of a schema, declared with :meth:`declare_spec`."""
        return {s.name: self.declare_spec(s) for s in schema}
