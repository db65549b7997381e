"""`ghv replay`: publish a recorded run back onto its topics, on the recorded clock.

Messages are republished as recorded (CDR bytes, never deserialised) at their recorded times, with
/clock, so nodes with ``use_sim_time`` run against the recording — for example recorded
measurements into a fresh estimator. Options: a rate factor (recorded s per wall s; ``inf``: no
wall-clock pacing), a topic selection, a time window [start, end] in recorded seconds, the QoS of
the graph it feeds (``clock_mode``: realtime or lockstep, ``ghv_ros.nodes.executable.qos_for``).

/ghv/publish_counts (the recorded run's own loss accounting) is left out unless selected.

/clock: the recorded /clock messages are republished when the file has them; otherwise /clock is
synthesised from the messages' recorded times. It is always published, whatever the selection.

Lossless replay into a lockstep consumer (``wait_for``, CLI ``--wait-for TOPIC``): with lockstep
QoS (reliable, transient local, keep last 100) a sample can still be lost when the publisher
runs more than a history ahead of a slow consumer (keep-last histories overwrite what is not
yet taken). With ``wait_for`` the replay paces itself on the consumer instead: once it has
published every message of recorded instant t (log time ≤ t) it waits, before the first message
of a later instant, until ``wait_for`` (the consumer's output topic, e.g. ``estimate/state``) has
a sample stamped at the consumer's latest instant at or before t (its period: the recorded
``graph.<stage>_rate_hz`` of the run's ``/**`` parameters, else the default). So at most one
instant of input is in flight, nothing can be overwritten, and the consumer computes every
instant with exactly the recorded inputs, as fast as it can (``rate`` still caps the pace).
A consumer that does not answer within ``wait_timeout_s`` wall s ends the replay with an error
naming the topic and the instant.

Recording what the consumer makes of it (``wait_recorder``, CLI ``--wait-recorder``): as the plant
does with ``start_when_recorder_ready``, the replay publishes nothing before a recorder has
announced on /ghv/recorder_ready that each stream it records from its ``expected_publishers``
has matched (at most ``wait_timeout_s``); otherwise a recorder that matched the consumer late
would miss the consumer's first outputs beyond the writer's transient-local history (seen: a
recorder got only the last 100 of 301 estimates).
"""

from __future__ import annotations

import json
import math
import time

import rclpy
from mcap.reader import make_reader
from rclpy.node import Node
from rclpy.time import Time
from rosgraph_msgs.msg import Clock

from ghv_ros.ament import ensure_ament_prefix_path
from ghv_ros.runtime.schedule import latest_sample, period_ns
from ghv_ros.graph import DEFAULT_RATES_HZ, PRODUCER
from ghv_ros.nodes.executable import message_class, qos_for, use_fastdds_profile
from ghv_ros.topics import BY_NAME, DATA_TOPICS, PARAMETER_CHANGES, PUBLISH_COUNTS, RECORDER_READY


class ReplayTimeout(RuntimeError):
    """The consumer of ``wait_for`` did not publish the awaited instant in time."""


def _qos(topic: str, clock_mode: str):
    name = topic.lstrip("/") if topic != "/clock" else topic
    if name in BY_NAME:
        return qos_for(name, clock_mode)
    return 10


def _recorded_period_ns(reader, stage: str) -> int:
    """Period (ns) of ``stage`` in the recorded run: ``graph.<stage>_rate_hz`` of its ``/**``
    parameters (metadata record ``ghv_ros.parameters``), else the graph's default rate."""
    hz = DEFAULT_RATES_HZ.get(stage, 100.0)
    try:
        for record in reader.iter_metadata():
            if record.name == "ghv_ros.parameters":
                resolved = json.loads(record.metadata.get("resolved", "{}"))
                hz = float(((resolved.get("/**") or {}).get("ros__parameters") or {}).get(f"graph.{stage}_rate_hz", hz))
    except Exception:  # noqa: BLE001 - a file without a metadata index: the default rate
        pass
    return period_ns(rate_hz=hz)


class _ConsumerPacer:
    """Waits until the consumer's output topic has a sample of the consumer's instant at or
    before a recorded time (see the module docstring)."""

    def __init__(self, node: Node, topic: str, consumer_period_ns: int, clock_mode: str, timeout_s: float) -> None:
        name = topic.lstrip("/")
        self.node, self.topic, self.period_ns, self.timeout_s = node, name, consumer_period_ns, timeout_s
        self.latest_ns = -1
        self.received = 0
        node.create_subscription(message_class(BY_NAME[name].msg_type), name, self._on_sample,
                                 qos_for(name, clock_mode))

    def _on_sample(self, msg) -> None:
        stamp = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        self.latest_ns = max(self.latest_ns, stamp)
        self.received += 1

    def wait(self, t_ns: int) -> None:
        need = latest_sample(t_ns, self.period_ns)
        deadline = time.monotonic() + self.timeout_s
        while self.latest_ns < need:
            if time.monotonic() > deadline:
                raise ReplayTimeout(
                    f"no sample of {self.topic} stamped {need * 1e-9:.3f} s within {self.timeout_s:g} s "
                    f"(newest: {'none' if self.latest_ns < 0 else f'{self.latest_ns * 1e-9:.3f} s'}): is its "
                    f"producer running, on this ROS_DOMAIN_ID, with use_sim_time and the same clock mode?")
            rclpy.spin_once(self.node, timeout_sec=0.01)


def _wait_for_recorder(node: Node, timeout_s: float) -> None:
    """Block until a recorder announces on RECORDER_READY (transient local), else ReplayTimeout."""
    from std_msgs.msg import String

    seen = []
    sub = node.create_subscription(String, RECORDER_READY, seen.append, qos_for(PUBLISH_COUNTS))
    deadline = time.monotonic() + timeout_s
    while not seen:
        if time.monotonic() > deadline:
            raise ReplayTimeout(f"no recorder announced on {RECORDER_READY} within {timeout_s:g} s (is one running "
                                "with expected_publishers set to the consumer node, on this ROS_DOMAIN_ID?)")
        rclpy.spin_once(node, timeout_sec=0.02)
    node.destroy_subscription(sub)


def _check_window(path, stats, start: float | None, end: float | None) -> None:
    """The window [start, end] (recorded s) must hold a message of the recording."""
    if start is not None and end is not None and end < start:
        raise ValueError(f"--end {end:g} s is before --start {start:g} s")
    if stats is None or stats.message_count == 0:
        raise ValueError(f"{path} holds no message: nothing to replay")
    t0, t1 = stats.message_start_time * 1e-9, stats.message_end_time * 1e-9
    if (start is not None and start > t1) or (end is not None and end < t0):
        window = f"[{'start' if start is None else f'{start:g}'}, {'end' if end is None else f'{end:g}'}] s"
        raise ValueError(f"the window {window} holds no message of {path}: its messages span "
                         f"{t0:.3f} to {t1:.3f} s (recorded time)")


def replay(path: str, rate: float = 1.0, topics: list[str] | None = None, start: float | None = None,
           end: float | None = None, clock_mode: str = "realtime", discovery_s: float = 2.0,
           wait_for: str | None = None, wait_timeout_s: float = 10.0, wait_recorder: bool = False,
           log=print) -> dict[str, int]:
    """Replay ``path``; returns the count of messages published per topic. ``rate``: recorded s
    per wall s (``math.inf``: unpaced); ``wait_for``: pace on a consumer's output topic (module
    docstring), waiting at most ``wait_timeout_s`` wall s per instant (ReplayTimeout);
    ``wait_recorder``: start only once a recorder has announced it is ready."""
    if not (rate > 0.0):
        raise ValueError(f"rate must be > 0 (inf: no wall-clock pacing), got {rate!r}")
    if not (wait_timeout_s > 0.0):
        raise ValueError(f"wait_timeout_s must be > 0, got {wait_timeout_s!r}")
    ensure_ament_prefix_path()
    wanted = None if not topics else {t if t.startswith("/") else "/" + t for t in topics}
    from ghv_ros.recording.check import check_recording

    check_recording(path)
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        if summary is None:
            raise ValueError(f"{path}: no summary section (unfinished file: recover it first, see README)")
        channels = summary.channels
        schemas = summary.schemas
        known = {c.topic for c in channels.values()}
        if wanted and not wanted <= known:
            raise ValueError(f"{path} has no topic(s) {sorted(wanted - known)}; it has {sorted(known)}")
        _check_window(path, summary.statistics, start, end)
        has_clock = "/clock" in known
        consumer_period = None
        if wait_for is not None:
            name = wait_for.lstrip("/")
            if name not in DATA_TOPICS:
                raise ValueError(f"wait_for (--wait-for) {wait_for!r} is not a graph data topic; allowed: "
                                 f"{sorted(DATA_TOPICS)}")
            if wanted is not None and "/" + name in wanted:
                raise ValueError(f"wait_for (--wait-for) {wait_for!r} is also replayed: wait for a topic the "
                                 "consumer publishes")
            consumer_period = _recorded_period_ns(reader, PRODUCER[name])

        use_fastdds_profile()
        rclpy.init()
        node = Node("replay")
        pubs = {}
        for cid, ch in channels.items():
            if ch.topic in (PUBLISH_COUNTS, PARAMETER_CHANGES) and (wanted is None or ch.topic not in wanted):
                continue  # the recorded run's reports are not part of the replayed stream
            if wait_for is not None and ch.topic.lstrip("/") == wait_for.lstrip("/"):
                continue  # the consumer publishes it
            if ch.topic == "/clock" or wanted is None or ch.topic in wanted:
                pubs[cid] = node.create_publisher(message_class(schemas[ch.schema_id].name), ch.topic,
                                                  _qos(ch.topic, clock_mode))
        clock_pub = None if has_clock else node.create_publisher(Clock, "/clock", _qos("/clock", clock_mode))
        pacer = None if wait_for is None else _ConsumerPacer(node, wait_for, consumer_period, clock_mode,
                                                              wait_timeout_s)
        counts = {channels[c].topic: 0 for c in pubs}
        t_lo = None if start is None else int(round(start * 1e9))
        t_hi = None if end is None else int(round(end * 1e9)) + 1  # mcap end_time is exclusive
        log(f"[replay] {path}: {len(pubs)} topics at rate {rate:g}"
            + (f", paced on {wait_for}" if wait_for else "") + f"; waiting {discovery_s:g} s for discovery")
        time.sleep(discovery_s)
        wall0 = None
        t0 = None
        pending = None  # recorded instant fully published, not yet answered by the consumer
        try:
            if wait_recorder:
                _wait_for_recorder(node, wait_timeout_s)
            for _schema, channel, message in reader.iter_messages(log_time_order=True, start_time=t_lo,
                                                                  end_time=t_hi):
                pub = pubs.get(channel.id)
                if pub is None:
                    continue
                if pacer is not None and pending is not None and message.log_time > pending:
                    pacer.wait(pending)
                if t0 is None:
                    t0, wall0 = message.log_time, time.monotonic()
                if math.isfinite(rate):
                    delay = wall0 + (message.log_time - t0) * 1e-9 / rate - time.monotonic()
                    if delay > 0:
                        time.sleep(delay)
                if clock_pub is not None:
                    clock_pub.publish(Clock(clock=Time(nanoseconds=message.log_time).to_msg()))
                pub.publish(message.data)
                counts[channel.topic] += 1
                pending = message.log_time
            if pacer is not None and pending is not None:
                pacer.wait(pending)
        except KeyboardInterrupt:
            log("[replay] interrupted")
        finally:
            time.sleep(0.5)  # let reliable samples drain before the participant goes away
            node.destroy_node()
            rclpy.try_shutdown()
    log(f"[replay] published {sum(counts.values())} messages: {counts}"
        + (f"; received {pacer.received} on {pacer.topic}" if pacer is not None else ""))
    return counts
