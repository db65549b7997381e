"""`ghv replay`: publish a recorded run back onto its topics, on the recorded clock.

Messages are republished as recorded (CDR bytes, never deserialised) at their recorded times, with
/clock, so nodes with ``use_sim_time`` run against the recording — for example recorded
measurements into a different estimator. Options: a rate factor (recorded s per wall s), a topic
selection, a time window [start, end] in recorded seconds.

/ghv/publish_counts (the recorded run's own loss accounting) is left out unless selected.

/clock: the recorded /clock messages are republished when the file has them; otherwise /clock is
synthesised from the messages' recorded times. It is always published, whatever the selection.
"""

from __future__ import annotations

import time

import rclpy
from mcap.reader import make_reader
from rclpy.node import Node
from rclpy.time import Time
from rosgraph_msgs.msg import Clock

from ghv_ros.ament import ensure_ament_prefix_path
from ghv_ros.nodes.runtime import message_class, qos_for
from ghv_ros.topics import BY_NAME, PUBLISH_COUNTS


def _qos(topic: str, clock_mode: str):
    name = topic.lstrip("/") if topic != "/clock" else topic
    if name in BY_NAME:
        return qos_for(name, clock_mode)
    return 10


def replay(path: str, rate: float = 1.0, topics: list[str] | None = None, start: float | None = None,
           end: float | None = None, clock_mode: str = "realtime", discovery_s: float = 2.0,
           log=print) -> dict[str, int]:
    """Replay ``path``; returns the count of messages published per topic."""
    if not (rate > 0.0):
        raise ValueError(f"rate must be > 0, got {rate!r}")
    ensure_ament_prefix_path()
    wanted = None if not topics else {t if t.startswith("/") else "/" + t for t in topics}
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
        has_clock = "/clock" in known

        rclpy.init()
        node = Node("replay")
        pubs = {}
        for cid, ch in channels.items():
            if ch.topic == PUBLISH_COUNTS and (wanted is None or ch.topic not in wanted):
                continue  # the recorded run's end-of-run counts are not part of the replayed stream
            if ch.topic == "/clock" or wanted is None or ch.topic in wanted:
                pubs[cid] = node.create_publisher(message_class(schemas[ch.schema_id].name), ch.topic,
                                                  _qos(ch.topic, clock_mode))
        clock_pub = None if has_clock else node.create_publisher(Clock, "/clock", _qos("/clock", clock_mode))
        counts = {channels[c].topic: 0 for c in pubs}
        t_lo = None if start is None else int(round(start * 1e9))
        t_hi = None if end is None else int(round(end * 1e9)) + 1  # mcap end_time is exclusive
        log(f"[replay] {path}: {len(pubs)} topics at rate {rate:g}; waiting {discovery_s:g} s for discovery")
        time.sleep(discovery_s)
        wall0 = None
        t0 = None
        try:
            for _schema, channel, message in reader.iter_messages(log_time_order=True, start_time=t_lo,
                                                                  end_time=t_hi):
                pub = pubs.get(channel.id)
                if pub is None:
                    continue
                if t0 is None:
                    t0, wall0 = message.log_time, time.monotonic()
                delay = wall0 + (message.log_time - t0) * 1e-9 / rate - time.monotonic()
                if delay > 0:
                    time.sleep(delay)
                if clock_pub is not None:
                    clock_pub.publish(Clock(clock=Time(nanoseconds=message.log_time).to_msg()))
                pub.publish(message.data)
                counts[channel.topic] += 1
        except KeyboardInterrupt:
            log("[replay] interrupted")
        finally:
            time.sleep(0.5)  # let reliable samples drain before the participant goes away
            node.destroy_node()
            rclpy.try_shutdown()
    log(f"[replay] published {sum(counts.values())} messages: {counts}")
    return counts
