"""Recorder node: subscribes to every topic of the graph, serialised, and writes one MCAP file.

Messages are taken raw (``raw=True``: CDR bytes, never deserialised). Each is logged at its
sample's stamp (simulated time) with the recorder's receive time as publish time. On SIGINT/SIGTERM the file is finished (summary, footer).

Batched take: the recorded streams' subscriptions belong to a second node (``<name>_streams``)
that no executor spins; every ``drain_period_ms`` of wall time (default 5) the recorder takes
whatever each of their reader histories holds (``RECORDER_HISTORY_DEPTH`` samples per topic,
10 s of a 100 Hz stream). One wake-up per period instead of one per message (about 1,100 per
simulated second): the recorder's CPU per lockstep instant halved in the middleware floor
(benchmarks/bench_graph_floor.py), and the recorder is the one node nobody waits for. The
receive time (publish time in the file) is then the time of the take, within one period.

Loss accounting: every node publishes its per-topic publish counts once at the end of its run on
/ghv/publish_counts (always recorded, and decoded here). When the recorder is stopped it keeps
spinning until every node of ``expected_publishers`` has reported and its queue is drained, for
at most ``counts_timeout_s`` of wall time, then compares the counts with what it wrote
(``ghv_ros.recording.loss``), prints the table (naming the nodes that did not report) and stores
it in the file as the metadata record ``ghv_loss``. A report is acknowledged (the node may then
exit) once every sample it counts is written, or after ``ACK_GRACE_S``: until then the node's
writers live on and can resend a lost sample.

Start: once each recorded stream of a launched node (``expected_publishers``) has matched its
publisher, the recorder announces it on /ghv/recorder_ready (transient-local); the plant holds
t = 0 until then (``start_when_recorder_ready``, set by the launcher), so a stream discovered
late cannot lose its first samples. After 10 s without a match it names the streams it waits for.

Output: the file is written to ``.<name>.partial`` beside ``output`` and renamed onto ``output``
when it is finished (``ghv_ros.recording.output_path``); an existing ``output``, or a temporary
file a killed recorder left, is refused (exit status 2) unless ``overwrite`` is true, and with it
the old file stays intact until the finished new one replaces it.

Parameters:
  output                path of the MCAP file (default run.mcap)
  overwrite             replace an existing output file (default false; ghv launch --overwrite)
  topics                topics to record (default: every topic of ghv_ros.topics; the publish
                        counts are always received for the loss accounting, recorded if selected)
  expected_publishers   nodes whose publish counts the recorder waits for (the launcher sets it)
  counts_timeout_s      longest wait for them after the stop request, wall s (default 5)
"""

from __future__ import annotations

import json
import time

import rclpy
from rclpy.clock import Clock as RclClock, ClockType

from ghv_ros import __version__
from ghv_ros.runtime import param_yaml
from ghv_ros.nodes.base import GhvNode, plain_callback
from ghv_ros.nodes.executable import ConfigurationError, message_class, qos_for, run, say
from ghv_ros.recording import loss, verdict
from ghv_ros.recording.cdr import cdr_stamp_ns
from ghv_ros.recording.mcap_writer import RunWriter
from ghv_ros.recording.output_path import check_output_path
from ghv_ros.recording.recorder_parameters import RECORDER_PARAMETERS
from ghv_ros.topics import BY_NAME, PUBLISH_COUNTS, PUBLISH_COUNTS_ACK, RECORDER_PROGRESS, RECORDER_READY


#: Reader history of the recorder's subscriptions, samples per topic (10 s of a 100 Hz stream).
RECORDER_HISTORY_DEPTH = 1000
#: Longest wall time, s, a node's end-of-run report waits for the acknowledgement while samples
#: it reports are not written yet (below the nodes' ``COUNTS_ACK_TIMEOUT_S``, 5 s).
ACK_GRACE_S = 4.0
#: Simulated s of recorded progress (``recorded_up_to``) between two RECORDER_PROGRESS messages.
PROGRESS_STEP_S = 0.1
#: Wall time, s, after which the recorder warns that a launched node's stream has no publisher.
READY_WARNING_S = 10.0


def _qos_yaml(profile) -> str:
    """rosbag2's offered_qos_profiles metadata (one profile, integer enum form)."""
    return (
        f"- history: {int(profile.history)}\n  depth: {int(profile.depth)}\n"
        f"  reliability: {int(profile.reliability)}\n  durability: {int(profile.durability)}\n"
        "  deadline:\n    sec: 0\n    nsec: 0\n  lifespan:\n    sec: 0\n    nsec: 0\n"
        f"  liveliness: {int(profile.liveliness)}\n"
        "  liveliness_lease_duration:\n    sec: 0\n    nsec: 0\n"
        "  avoid_ros_namespace_conventions: false\n"
    )


def _merge(base: dict, top: dict) -> dict:
    out = dict(base)
    for k, v in top.items():
        out[k] = _merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def run_parameters(files: list[str]) -> dict:
    """The run's parameter files (text) and their resolution (later files win), and its seed."""
    texts, resolved = {}, {}
    for path in files:
        try:
            with open(path, encoding="utf-8") as f:
                texts[path] = f.read()
        except OSError as exc:
            raise ConfigurationError(f"parameter 'run_parameter_files' of node 'recorder': {exc}") from None
        try:
            resolved = _merge(resolved, param_yaml.loads(texts[path], path) or {})
        except ValueError as exc:
            raise ConfigurationError(f"parameter 'run_parameter_files' of node 'recorder': {exc}") from None
    seed = ((resolved.get("sensors") or {}).get("ros__parameters") or {}).get("seed", 0)
    return {"files": texts, "resolved": resolved, "seed": seed}


class RecorderNode(GhvNode):
    def __init__(self) -> None:
        super().__init__("recorder", report_counts=False)
        v = self.declare_schema(RECORDER_PARAMETERS)
        output, overwrite, topics = v["output"], v["overwrite"], list(v["topics"])
        try:
            check_output_path(output, overwrite, option="parameter overwrite:=true")
        except ValueError as exc:
            raise ConfigurationError(f"parameter 'output' of node 'recorder': {exc}") from None
        unknown = [t for t in topics if t not in BY_NAME]
        if unknown:
            raise ConfigurationError(
                f"parameter 'topics' of node 'recorder' names unknown topics {unknown}; "
                f"allowed: {sorted(BY_NAME)}")
        files = v["run_parameter_files"]
        chunk_kib = v["chunk_size_kib"]
        self.expected = [n for n in v["expected_publishers"] if n]
        self.max_late_fraction = v["max_late_fraction"]
        self._files = [f for f in files if f]
        self.node_reports: dict[str, verdict.NodeReport] = {}
        self.foreign_reports: list[str] = []
        self.verdict: verdict.Verdict | None = None
        self.counts_timeout_s = v["counts_timeout_s"]
        # Fault injection (fault.drop_*): the recorder loses the same samples as every other
        # subscriber with these parameters, so the file and its loss table show the loss.
        self.drop = self.declare_fault_injection()
        self._seen: set[str] = set()
        self.dropped: dict[str, int] = {}
        self.reports: dict[str, dict[str, int]] = {}
        self._unacked: dict[str, float] = {}  # node -> monotonic s its report came, not acknowledged yet
        self.loss_report: loss.LossReport | None = None
        self._received = 0
        from std_msgs.msg import String

        drain_ms = v["drain_period_ms"]
        # The streams' subscriptions: on a node that no executor spins (batched take, above).
        # It takes no command-line arguments (the recorder's parameters are the recorder's);
        # the topics are subscribed by their names as resolved by the recorder itself.
        self._streams_node = rclpy.create_node(f"{self.get_name()}_streams", namespace=self.get_namespace(),
                                               context=self.context, use_global_arguments=False,
                                               start_parameter_services=False)
        self._streams: list[tuple[str, object]] = []
        self._ack_pub = self.create_publisher(String, PUBLISH_COUNTS_ACK, qos_for(PUBLISH_COUNTS))
        if PUBLISH_COUNTS not in topics:
            # Not recorded (not selected), but the loss accounting still needs the counts.
            self.create_subscription(message_class(BY_NAME[PUBLISH_COUNTS].msg_type), PUBLISH_COUNTS,
                                     self._on_counts, qos_for(PUBLISH_COUNTS), raw=True)
        # The file is opened when the run starts (activation): a graph that is never brought up
        # leaves no recording.
        self.writer: RunWriter | None = None
        self._output, self._overwrite, self._chunk_size = output, overwrite, chunk_kib * 1024
        self._params = run_parameters([f for f in files if f])
        self._channels: list[tuple[str, str, str]] = []  # (topic, type, offered QoS) to register
        # The plant holds t = 0 until the recorder announces that every subscription has matched
        # the publisher of each launched node (_check_ready): a stream matched late loses its
        # first samples past the writer's history (CI lost 94 surface commands that way).
        self._awaiting: dict[str, object] = {}
        self._tracked: dict[str, int] = {}  # stream -> its producer's period, ns
        self._newest: dict[str, int] = {}   # stream -> stamp of the newest sample written, ns
        for name in topics:
            topic = BY_NAME[name]
            cls = message_class(topic.msg_type)
            qos = qos_for(name, self.clock_mode)
            resolved = self.resolve_topic_name(name)
            self._channels.append((resolved, topic.msg_type, _qos_yaml(qos)))
            # The recorder is the one subscriber nobody waits for: on a loaded machine it can
            # fall more than a history (100) behind its 12 streams, and a KEEP_LAST reader then
            # drops the oldest samples. A deep reader history (same offered QoS otherwise)
            # absorbs that: measured loss of 114 of 301 surface commands under load before.
            sub_qos = qos_for(name, self.clock_mode)
            sub_qos.depth = max(sub_qos.depth, RECORDER_HISTORY_DEPTH)
            sub = self._streams_node.create_subscription(cls, resolved, lambda _data: None, sub_qos, raw=True)
            self._streams.append((resolved, sub))
            if topic.publisher in self.expected:
                self._awaiting[resolved] = sub
                if name != PUBLISH_COUNTS:
                    # progress: every sample of this stream before newest + period is written
                    self._tracked[resolved] = self.stage_periods_ns[topic.publisher]
                    self._newest[resolved] = -1
        self._ready_pub = self.create_publisher(String, RECORDER_READY, qos_for(PUBLISH_COUNTS))
        from std_msgs.msg import Header

        self._progress_pub = self.create_publisher(Header, RECORDER_PROGRESS, 1)
        self._progress_sent_ns = -1
        self._progress_wall = time.monotonic()
        self.create_timer(drain_ms * 1e-3, plain_callback(self._drain), clock=RclClock(clock_type=ClockType.STEADY_TIME))
        self._ready_since = time.monotonic()
        self._ready_warned = False
        self._ready_timer = self.create_timer(
            0.02, self._check_ready, clock=RclClock(clock_type=ClockType.STEADY_TIME))

    @staticmethod
    def _open_writer(output: str, overwrite: bool, chunk_size: int, params: dict,
                     channels: list[tuple[str, str, str]], run_id: str = "") -> RunWriter:
        try:
            writer = RunWriter(output, library=f"ghv_ros {__version__}", chunk_size=chunk_size,
                               overwrite=overwrite)
        except OSError as exc:
            where = f"{exc.filename}: " if exc.filename else ""
            raise ConfigurationError(
                f"parameter 'output' of node 'recorder': {where}{exc.strerror}") from None
        try:
            writer.add_metadata("ghv_ros", {"version": __version__, "seed": str(params["seed"]), "run_id": run_id})
            writer.add_metadata("ghv_ros.parameters", {
                "files": json.dumps(params["files"]), "resolved": json.dumps(params["resolved"])})
            for topic, msg_type, qos_yaml in channels:
                writer.add_channel(topic, msg_type, qos_yaml)
        except BaseException:
            writer.discard()
            raise
        return writer

    def on_run_start(self) -> None:
        self.writer = self._open_writer(self._output, self._overwrite, self._chunk_size, self._params,
                                        self._channels, self.run_id)
        self.get_logger().info(f"recording {len(self._channels)} topics to {self._output} "
                               f"(written to {self.writer.partial_path} until it is finished)")
        self._drain()

    def bringup_subscriptions(self):
        return list(self.subscriptions) + list(self._streams_node.subscriptions)

    def _check_ready(self) -> None:
        """Announce on RECORDER_READY once each awaited subscription has matched a publisher."""
        self._awaiting = {n: s for n, s in self._awaiting.items() if s.get_publisher_count() == 0}
        waited = time.monotonic() - self._ready_since
        if not self._awaiting:
            self._ready_timer.cancel()
            from std_msgs.msg import String

            self._ready_pub.publish(String(data="recorder"))
            self.get_logger().info(f"ready after {waited:.2f} s: every recorded stream matched its publisher")
        elif waited > READY_WARNING_S and not self._ready_warned and self.autostart:
            # (a managed bring-up names unmatched endpoints itself: ghv_ros/cli/bringup.py)
            self._ready_warned = True
            self.get_logger().warning(
                f"no publisher matched after {waited:.0f} s for {sorted(self._awaiting)}; the plant holds "
                "t = 0 until they match (is the publishing node running?)")

    def _drain(self) -> None:
        """Take and write every sample the recorded streams' reader histories hold (from the
        start of the run: before it they wait in the histories)."""
        if self.writer is None:
            return
        for name, sub in self._streams:
            while True:
                with sub.handle:
                    taken = sub.handle.take_message(sub.msg_type, sub.raw)
                if taken is None:
                    break
                self._on_message(name, taken[0])
        self._acknowledge()
        if not self._tracked:
            return
        stream, upto = self.recorded_up_to()
        advanced = upto - self._progress_sent_ns
        # every PROGRESS_STEP_S recorded, or 50 ms of wall time after any advance (so that a
        # plant held at a lag shorter than the step still learns of it)
        if advanced >= PROGRESS_STEP_S * 1e9 or (advanced > 0 and time.monotonic() - self._progress_wall > 0.05):
            from rclpy.time import Time
            from std_msgs.msg import Header

            self._progress_pub.publish(Header(frame_id=stream, stamp=Time(nanoseconds=upto).to_msg()))
            self._progress_sent_ns = upto
            self._progress_wall = time.monotonic()

    def recorded_up_to(self) -> tuple[str, int]:
        """(slowest stream, t_ns): every sample stamped before t_ns of every stream of the launched
        nodes has been written (a stream not seen yet counts as written up to its first period)."""
        return min(((name, max(self._newest[name], 0) + period) for name, period in self._tracked.items()),
                   key=lambda item: item[1])

    def _on_message(self, topic: str, data: bytes) -> None:
        # log_time: the sample's own stamp (every graph message starts with a Header or, for
        # /clock, a Time: CDR bytes 4-12), so the file's time axis is the simulated time of the
        # samples whatever the delivery order; publish_time: when the recorder received it.
        self._received += 1
        received = self.get_clock().now().nanoseconds
        stamp = cdr_stamp_ns(data, received)
        if stamp > self._newest.get(topic, stamp):
            self._newest[topic] = stamp
        if self.drop.applies_to(topic):
            if topic in self._seen and self.drop.drops(topic, stamp):
                self.dropped[topic] = self.dropped.get(topic, 0) + 1
                return
            self._seen.add(topic)
        self.writer.write(topic, data, stamp, received)
        if topic == PUBLISH_COUNTS:
            self._on_counts(data)

    def _on_counts(self, data: bytes) -> None:
        from ghv_msgs.msg import PublishCounts
        from rclpy.serialization import deserialize_message

        msg = deserialize_message(data, PublishCounts)
        if len(msg.topics) != len(msg.counts):
            self.get_logger().warning(f"malformed publish counts from {msg.node!r}: "
                                      f"{len(msg.topics)} topics, {len(msg.counts)} counts; ignored")
            return
        from std_msgs.msg import String

        if self.run_id and msg.run_id != self.run_id:
            self.foreign_reports.append(f"{msg.node} (run {msg.run_id or '?'})")
            self._ack_pub.publish(String(data=msg.node))
            return
        self.reports[msg.node] = dict(zip(msg.topics, (int(c) for c in msg.counts)))
        self.node_reports[msg.node] = verdict.report_from_message(msg)
        self._unacked[msg.node] = time.monotonic()
        self._acknowledge()

    def _short_of(self, node: str) -> list[str]:
        """The recorded topics of ``node``'s report of which fewer samples are written (or dropped
        by fault injection) than the reporting nodes say they published."""
        counts = self.writer.counts if self.writer is not None else {}
        return [topic for topic in self.reports.get(node, {}) if topic in counts and topic != PUBLISH_COUNTS
                and counts[topic] + self.dropped.get(topic, 0) < sum(r.get(topic, 0) for r in self.reports.values())]

    def _acknowledge(self, all_now: bool = False) -> None:
        """Acknowledge each report whose node's samples are all written, or that has waited
        ``ACK_GRACE_S``. The node exits on the acknowledgement, and with it its DDS writers: a
        sample of its last instant still in flight (a lost packet is resent only by the living
        writer) would be lost if the report, on another topic, were acknowledged first."""
        if not self._unacked:
            return
        from std_msgs.msg import String

        now = time.monotonic()
        for node, since in list(self._unacked.items()):
            if not all_now and now - since < ACK_GRACE_S and self._short_of(node):
                continue
            del self._unacked[node]
            self._ack_pub.publish(String(data=node))  # the node may exit now

    def end_of_run(self, executor, reason: str) -> None:
        """After the stop request: spin until every expected node has reported its counts and
        the queue is drained (at most ``counts_timeout_s``), then compare."""
        deadline = time.monotonic() + self.counts_timeout_s
        while time.monotonic() < deadline:
            before = self._received
            executor.spin_once(timeout_sec=0.05)
            self._drain()
            idle = self._received == before
            if idle and not self._unacked and not (set(self.expected) - set(self.reports)):
                break
        self._account()

    def _account(self) -> None:
        if self.loss_report is not None or self.writer is None:
            return
        self.loss_report = loss.compare(self.reports, self.writer.counts, self.expected, ignore=(PUBLISH_COUNTS,))
        self._acknowledge(all_now=True)  # the table is fixed: no node need wait any longer
        self.writer.add_metadata(loss.METADATA_NAME, loss.to_metadata(self.loss_report))
        say(f"[recorder] {loss.format_report(self.loss_report)}", flush=True)
        if self.dropped:
            say(f"[recorder] dropped by fault injection (fault.drop_*): {self.dropped}", flush=True)
        from ghv_ros.runtime.config_io import node_parameters
        from ghv_ros.graph import NODES

        resolved = {n: node_parameters(self._files, n) for n in NODES} if self._files else {}
        self.verdict = verdict.decide(self.node_reports, self.expected, self.loss_report,
                                      max_late_fraction=self.max_late_fraction,
                                      faults=verdict.faults_requested(resolved), foreign=self.foreign_reports)
        self.writer.add_metadata(verdict.METADATA_NAME, verdict.to_metadata(self.verdict))
        say(f"[recorder] {self.verdict.format()}", flush=True)

    def close(self) -> None:
        if self.writer is None:
            say(f"[recorder] nothing recorded: the run never started (no file written to {self._output})", flush=True)
            return
        try:
            if self.loss_report is None and rclpy.ok(context=self.context):
                self._drain()  # end_of_run did not run: what the reader histories still hold
            self._account()
        finally:  # the file is finished even if printing the table fails (e.g. a closed stdout)
            self.writer.finish()
        total = sum(self.writer.counts.values())
        say(f"[recorder] wrote {total} messages to {self.writer.path}: {self.writer.counts}", flush=True)


def main(args=None) -> int:
    return run(RecorderNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
