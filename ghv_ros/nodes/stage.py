"""StageNode: a sampled stage of the graph, with the latency semantics of runtime/schedule.py.

A stage runs at the instants t = k·P of its period P (parameter ``graph.<stage>_rate_hz``), on the
node clock (``use_sim_time``: simulated time from the plant's /clock).

* lockstep: the stage computes instant t as soon as simulated time has reached t and every
  required input's latest sample at or before t has arrived (checked on every input and every
  /clock sample; a sample stamped t is itself evidence that t has come, so a stage with an
  input at each of its instants needs no /clock subscription and takes its node clock from its
  inputs' stamps); outputs are stamped t. Nothing is skipped, so the run is deterministic. On
  simulated time the stage has no timer in lockstep (it would only repeat that check, at a
  measured cost); a stage started on its own on wall time keeps it as its instants' clock.
* realtime: its timer makes each instant due on time; the stage computes instant t as soon as
  every required input's sample for t has arrived, as in lockstep, but at the latest when the
  next instant is due (its next timer tick): then with what it has (the newest older samples),
  counted as late; the count is logged at shutdown. A stage with no late instant computes
  exactly what it computes in lockstep.

Subclasses declare inputs with ``add_input`` and implement ``compute(t_ns, inputs)``, which
publishes. Messages are matched by ``header.stamp`` (the instant of the producer's sample).

Every incoming message passes the stage's ``InputGate`` first (``runtime/input_gate.py``):
NaN, infinite or out-of-range fields (or a stamp off its producer's grid or far ahead of the
node's clock) reject it, ``fault.drop_*`` may drop it (fault injection), reference commands are
clipped to the consumer's limits. A rejected or dropped sample is never waited for and never
used: the instant is computed with the last valid sample (``lost_sample_policy`` hold_input,
every stage but the NDI nodes) or not computed, the last output published again (hold_output,
the NDI nodes' default). Counts per input are in the end-of-run line (and, for the NDI nodes,
in their diagnostics messages).

Run-time tuning: a stage with a ``tuning`` (the NDI nodes: ``nodes/tuning.RuntimeTuning``)
installs the gain changes accepted through the parameter services at the start of every instant
it computes or holds, before ``compute``/``compute_stale``, so a change is effective from a
known instant.

Staleness: at each instant, an input whose newest valid sample is older than ``stale_timeout_s``
(simulated s; 0: never) is stale; the stage then calls ``compute_stale(t_ns, inputs, stale)``
instead of ``compute``: by default it publishes nothing in realtime (its consumers then see the
staleness) and computes with the last valid samples in lockstep (a missing output would halt
simulated time); the NDI nodes hold their last command and freeze adaptation. Onset and end are
logged, the instants counted. In lockstep an input can only go stale through a long run of drops
or rejections: a producer that stops halts simulated time instead (the plant says which topic it
waits for).

Rate and latency watch (realtime only; ``runtime/rate_watch.py``): every valid sample an
input admits is noted with the node's clock at its arrival; at each timer callback the stage
checks, over the last ``watch.window_s`` (simulated s, default 2), each input's achieved rate
against its producer's set rate (slow below ``watch.min_rate_fraction``, default 0.9) and its
latency (late when more than ``watch.max_late_fraction``, default 0.1, of the window's samples
arrived more than ``watch.max_latency_s``, default 0.05, after their stamp). Each onset is logged
once (naming the input, achieved vs set rate or the latency) and so is the recovery; the episodes
are counted in the end-of-run line and, for the NDI nodes, in their diagnostics
(``input_rate_hz``, ``input_latency_s``, ``slow_inputs``, ``late_inputs``, ``rate_episodes``,
``latency_episodes``). That report is the whole of the action: holding the output and freezing
adaptation is the stale timeout's job, which a stream that stops reaches anyway. In lockstep
nothing is watched: rates are the machine's speed and every instant waits for its inputs.

Timer regularity (realtime): the wall-clock interval between consecutive timer callbacks is kept
(``IntervalStats``) and its jitter |interval − median| p50/p99/max printed at the end of the run,
with the number of *missed ticks*: instants that had no timer callback of their own and were
computed in the callback of a later one (the timer fell behind simulated time).
"""

from __future__ import annotations

import math
import time

from rclpy.clock import Clock as RclClock, ClockType
from rclpy.time import Time
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String

from ghv_ros.runtime.graph_parameters import STAGE_PARAMETERS
from ghv_ros.runtime.input_gate import ACCEPT, REJECT, InputGate, StaleMonitor, checker_for
from ghv_ros.runtime.rate_watch import IntervalStats, RateWatch, WatchConfig
from ghv_ros.runtime.schedule import InputSpec, TickInputs, seconds_to_ns
from ghv_ros.graph import PRODUCER
from ghv_ros.nodes.base import GhvNode, plain_callback
from ghv_ros.nodes.executable import qos_for, say
from ghv_ros.topics import INPUTS_READY, PUBLISH_COUNTS


def stamp_ns_of(t) -> int:
    return t.sec * 1_000_000_000 + t.nanosec


def stamp_ns(stamp) -> int:
    return stamp_ns_of(stamp)


class StageNode(GhvNode):
    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.period_ns = self.stage_periods_ns.get(name, 0)
        self.inputs = TickInputs([])
        drop = self.declare_fault_injection()
        v = self.declare_schema(STAGE_PARAMETERS)
        self.gate = InputGate(drop, seconds_to_ns(v["max_stamp_ahead_s"]))
        self.stale_timeout_s = v["stale_timeout_s"]
        self.stale = StaleMonitor(seconds_to_ns(self.stale_timeout_s))
        stop_s = v["fault.stop_at_s"]
        self._stop_ns = None if stop_s < 0 else seconds_to_ns(stop_s)
        self.watch = None if self.clock_mode != "realtime" else RateWatch(WatchConfig(
            seconds_to_ns(v["watch.window_s"]), v["watch.min_rate_fraction"],
            seconds_to_ns(v["watch.max_latency_s"]), v["watch.max_late_fraction"]))  # realtime only
        self.timer_stats = IntervalStats()
        self.missed_ticks = 0
        self.lost_instants = 0
        self._next_ns = 0
        self.late_instants = 0
        self.computed_instants = 0

    # -- set-up ---------------------------------------------------------------------------
    def add_input(self, topic: str, msg_cls, required: bool = True, check=None, clip_to=None,
                  lag_samples: int = 0) -> None:
        """Subscribe to an input; ``check`` (default: the message type's physical bounds) and
        ``clip_to`` (reference command limits) go to the stage's input gate; ``lag_samples``:
        instant t uses the producer's sample that many periods before its latest one
        (``InputSpec``)."""
        producer = PRODUCER[topic]
        spec = InputSpec(topic, self.stage_periods_ns[producer], required, lag_samples)
        self.inputs.add_spec(spec)
        self.gate.add(topic, check or checker_for(msg_cls.__name__), clip_to)
        if self.watch is not None:
            self.watch.add_stream(topic, spec.producer_period_ns)
        self.create_subscription(msg_cls, topic, lambda m, t=topic: self._on_input(t, m),
                                 qos_for(topic, self.clock_mode))

    def publisher(self, msg_cls, topic: str):
        """A publisher with the graph's QoS whose messages are counted (end-of-run report)."""
        return self.counted_publisher(msg_cls, topic, qos_for(topic, self.clock_mode))

    def start_timer(self) -> None:
        """Start the stage's timer (call at the end of the subclass constructor)."""
        sim_lockstep = self.clock_mode == "lockstep" and self.get_parameter("use_sim_time").value
        if not sim_lockstep:
            self.create_timer(self.period_ns * 1e-9, plain_callback(self._on_timer))
        else:
            # Lockstep on simulated time has no timer: each instant is computed when its inputs
            # and the time have come (every input and /clock sample advances), and a timer on the
            # simulated clock would only repeat that check. It fires at every jump of the clock and
            # cost 0.1 ms of CPU per node and instant (the E3 graph: 5.85 against 5.07 ms of CPU per
            # 10 ms instant without). A node started on its own on wall time keeps its timer.
            # The /clock subscription below (if any) is reliable and feeds the node's time source
            # in place of rclpy's own best-effort, depth-1 one: one /clock reader per node.
            self._replace_time_source_subscription()
            if self._feeds_time_source and self._inputs_stamp_every_instant():
                # Every instant t of this stage has an input sample stamped t, which proves that t
                # has come (``_time_evidence``): no /clock reader needed. Seven /clock readers
                # woken on two cores before truth(t) is processed were a measured cost of every
                # lockstep instant (benchmarks/bench_graph_floor.py).
                self._time_from_inputs = True
            else:
                self.create_subscription(Clock, "/clock", self._on_clock, qos_for("/clock", self.clock_mode))
        if self.clock_mode == "realtime":
            self._announce_when_inputs_matched()
        elif self.inputs.inputs:
            # lockstep: say what the stage waits for when an instant's inputs do not come
            self._instant_waiting_since = time.monotonic()
            self._instant_wait_warned = False
            self.create_timer(1.0, plain_callback(self._check_waiting),
                              clock=RclClock(clock_type=ClockType.STEADY_TIME))
        self._advance()  # instant 0 needs no timer tick

    def on_run_start(self) -> None:
        self._instant_waiting_since = time.monotonic()
        self._advance()

    #: Lockstep: wall s a stage waits for the inputs of an instant before it says which.
    WAIT_WARNING_S = 5.0

    def _check_waiting(self) -> None:
        """Lockstep: warn once per instant when the inputs of an instant whose time has come have
        not arrived for ``WAIT_WARNING_S`` of wall time (the plant stops a stalled run; this line
        names the stage in the chain that waits)."""
        if not self.active or self._next_ns > self._now_ns():
            self._instant_waiting_since = time.monotonic()
            return
        waited = time.monotonic() - self._instant_waiting_since
        if waited > self.WAIT_WARNING_S and not self._instant_wait_warned:
            self._instant_wait_warned = True
            missing = self.inputs.missing(self._next_ns)
            self.get_logger().warning(
                f"lockstep: waited {waited:.1f} s at t = {self._next_ns * 1e-9:.3f} s for "
                + ", ".join(f"{t} (from {PRODUCER[t]})" for t in missing))

    def health_counts(self) -> dict[str, int]:
        h = self.gate.health.values()
        return {"stale_instants": self.stale.stale_instants, "late_instants": self.late_instants,
                "rejected_inputs": sum(x.rejected for x in h), "dropped_inputs": sum(x.dropped for x in h),
                "clipped_references": sum(x.clipped for x in h), "lost_instants": self.lost_instants,
                "computed_instants": self.computed_instants}

    #: Realtime: wall s after which a stage announces its inputs ready even if some required input
    #: has no publisher (a graph fed from outside, e.g. a replay started later), with a warning.
    INPUTS_MATCH_TIMEOUT_S = 20.0

    def _announce_when_inputs_matched(self) -> None:
        """Realtime: publish the node's name on INPUTS_READY once every required input's
        subscription has matched a publisher (checked every 20 ms of wall time)."""
        pub = self.create_publisher(String, INPUTS_READY, qos_for(PUBLISH_COUNTS))
        required = {t for t, spec in self.inputs.inputs.items() if spec.required}
        subs = {sub.topic_name.lstrip("/"): sub for sub in self.subscriptions}
        subs = {t: sub for t, sub in subs.items() if t in required}
        started = time.monotonic()

        def check() -> None:
            missing = [t for t, sub in subs.items() if sub.get_publisher_count() == 0]
            waited = time.monotonic() - started
            if missing and waited < self.INPUTS_MATCH_TIMEOUT_S:
                return
            if missing:
                self.get_logger().warning(f"inputs {missing} have no publisher after {waited:.0f} s; "
                                          "announcing ready anyway")
            pub.publish(String(data=self.get_name()))
            timer.cancel()

        timer = self.create_timer(0.02, check, clock=RclClock(clock_type=ClockType.STEADY_TIME))

    def _inputs_stamp_every_instant(self) -> bool:
        """True when some required, unlagged input's producer has a sample at every instant of
        this stage (its period divides the stage's)."""
        return any(spec.required and spec.lag_samples == 0 and self.period_ns % spec.producer_period_ns == 0
                   for spec in self.inputs.inputs.values())

    #: Lockstep: the node clock follows the stamps of the inputs (no /clock subscription).
    _time_from_inputs = False

    def _replace_time_source_subscription(self) -> None:
        """Lockstep: drop the time source's own /clock subscription; ``_on_clock`` passes every
        sample to ``TimeSource.clock_callback`` instead. Reaches into rclpy's ``TimeSource``
        (``_time_source._clock_sub``); if that attribute is absent (another rclpy), both
        subscriptions stay, as before."""
        source = getattr(self, "_time_source", None)
        sub = getattr(source, "_clock_sub", None)
        if sub is None:
            self._feeds_time_source = False
            return
        self.destroy_subscription(sub)
        source._clock_sub = None
        self._feeds_time_source = True

    # -- scheduling -----------------------------------------------------------------------
    def _on_input(self, topic: str, msg) -> None:
        stamp = stamp_ns(msg.header.stamp)
        now = self._now_ns()
        verdict, why = self.gate.admit(topic, stamp, msg, now, self.inputs.inputs[topic].producer_period_ns)
        if verdict == ACCEPT:
            if self.inputs.add(topic, stamp, msg) and self.watch is not None:
                self.watch.arrived(topic, stamp, now)
        else:
            self.inputs.add_lost(topic, stamp)  # held: the last valid sample stands in for it
            if verdict == REJECT:
                self._report_rejection(topic, stamp, why)
        if self.clock_mode == "lockstep":
            now = self._time_evidence(topic, stamp, now, msg)
        self._advance(now)

    def _time_evidence(self, topic: str, stamp: int, now: int, msg) -> int:
        """Lockstep: the simulated time an input sample proves. A sample stamped s exists only
        once the plant has reached s, so it shows that time has come at least that far, as
        /clock(s) would; the plant publishes truth(t) before /clock(t), so the chain of instant t
        starts at once. A stamp off its producer's grid or too far ahead (the gate rejects those)
        proves nothing. A stage that takes its time from its inputs (``_time_from_inputs``)
        moves its node clock to that time too."""
        if stamp <= now or stamp % self.inputs.inputs[topic].producer_period_ns or (
                self.gate.max_ahead_ns and stamp > now + self.gate.max_ahead_ns):
            return now
        if self._time_from_inputs:
            self._time_source.clock_callback(Clock(clock=msg.header.stamp))
        return stamp

    def _report_rejection(self, topic: str, stamp: int, why: str) -> None:
        n = self.gate.health[topic].rejected
        if n in (1, 10, 100, 1000, 10000) or n % 100000 == 0:  # the first, then every decade
            self.get_logger().warning(f"rejected {topic} sample stamped {stamp * 1e-9:.3f} s ({n} so far): "
                                      f"{why}; {self._lost_action()}")

    def _lost_action(self) -> str:
        if self.lost_sample_policy == "hold_output":
            return "its instant is not computed, the last output is published again (hold_output)"
        return "the last valid sample is used (hold_input)"

    def _on_timer(self) -> None:
        if not self.active:
            return
        if self.clock_mode != "realtime":
            self._advance()  # lockstep on wall time (a node started on its own)
            return
        self.timer_stats.tick(time.monotonic_ns())
        before = self._next_ns
        now = self._now_ns()
        self._advance(now)
        self.missed_ticks += max(0, (self._next_ns - before) // self.period_ns - 1)
        self.check_watch(now)

    def check_watch(self, now: int) -> None:
        """Realtime: update the rate/latency watch at the node's clock ``now``; log onsets and
        recoveries once each."""
        if self.watch is None:
            return
        for event in self.watch.check(now):
            text = event.describe(self.watch.config)
            if event.kind in ("slow", "late"):
                self.get_logger().warning(text)
            else:
                self.get_logger().info(text)

    def _on_clock(self, msg: Clock) -> None:
        if self._feeds_time_source:
            self._time_source.clock_callback(msg)  # the node clock (and its timers) move first
        # Without that, this callback may run before the node's own time source took the sample.
        self._advance(max(self._now_ns(), stamp_ns_of(msg.clock)))

    _feeds_time_source = False

    def _now_ns(self) -> int:
        return self.get_clock().now().nanoseconds

    def _advance(self, now: int | None = None) -> None:
        if not self.active:
            return  # before activation: inputs are kept, nothing is computed or published
        now = self._now_ns() if now is None else now
        while self._next_ns <= now:
            t = self._next_ns
            if self._stop_ns is not None and t >= self._stop_ns:
                return  # fault.stop_at_s: the stage has stopped producing
            ready = self.inputs.ready(t)
            if not ready and (self.clock_mode == "lockstep" or now < t + self.period_ns):
                return  # wait for the inputs of t (realtime: until the next instant is due)
            values = {topic: self.inputs.get(topic, t) for topic in self.inputs.inputs}
            missing = any(values[k] is None for k, s in self.inputs.inputs.items()
                          if s.required and self.inputs.needed(k, t))
            if missing and self.computed_instants == 0 and any(
                    self.inputs.latest_valid_stamp(k) is None for k, s in self.inputs.inputs.items()
                    if s.required and values[k] is None):
                # Realtime start-up: the stage's first instant waits for a first valid sample of
                # each input (and is then computed late) instead of being skipped at once; it is
                # skipped only once a newer sample shows that none at or before it will come
                # (realtime streams are volatile: a sample sent before the match is gone).
                return
            if not ready:
                self.late_instants += 1
                if self.first_late_ns is None:
                    self.first_late_ns = t
            self._next_ns += self.period_ns
            if missing:
                continue  # realtime: an input with nothing valid received yet (all rejected)
            if self.tuning is not None:
                self.tuning.apply(t)  # gain changes accepted since the last instant
            stale = self.stale.check(t, {k: self.inputs.latest_valid_stamp(k)
                                         for k, s in self.inputs.inputs.items() if s.required})
            if stale:
                if self.stale.episodes[-1][0] == t:  # the onset of this stale episode
                    onset, topics, age = self.stale.episodes[-1]
                    self.get_logger().warning(
                        f"input(s) {', '.join(topics)} STALE at t = {t * 1e-9:.3f} s: newest valid sample "
                        f"{age * 1e-9:.3f} s old > stale_timeout_s = {self.stale_timeout_s:g} s; {self.stale_action}")
                self.compute_stale(t, values, stale)
            else:
                if self._was_stale:
                    self.get_logger().info(f"inputs fresh again at t = {t * 1e-9:.3f} s")
                lost = self.inputs.lost_at(t)
                if lost and self.lost_sample_policy == "hold_output":
                    self.lost_instants += 1
                    self.compute_stale(t, values, tuple(lost))
                else:
                    self.lost_instants += bool(lost)
                    self.compute(t, values)
            self._was_stale = bool(stale)
            self.computed_instants += 1
            self.inputs.release(t)
            self._instant_waiting_since = time.monotonic()
            self._instant_wait_warned = False

    _was_stale = False
    first_late_ns: int | None = None  # the first instant computed without its exact inputs
    #: Run-time gain tuning (``nodes/tuning.RuntimeTuning``): the NDI nodes set it at the end of
    #: their constructor; None for the other stages.
    tuning = None
    #: An instant whose input sample was dropped or rejected: "hold_input" computes it with the
    #: last valid sample; "hold_output" (NDI nodes, parameter ``lost_sample_policy``) does not
    #: compute it and publishes the last output again (``compute_stale``).
    lost_sample_policy = "hold_input"

    @property
    def stale_action(self) -> str:
        """What the stage does while an input is stale (logged at the onset)."""
        if self.clock_mode == "lockstep":
            return "computing with the last valid sample (publishing nothing would halt lockstep time)"
        return "publishing nothing until it is fresh again"

    def declare_lost_sample_policy(self) -> None:
        """``lost_sample_policy`` parameter (stages with a held output: the NDI nodes)."""
        from ghv_ros.runtime.graph_parameters import LOST_SAMPLE_POLICY

        self.lost_sample_policy = self.declare_spec(LOST_SAMPLE_POLICY)

    def compute(self, t_ns: int, inputs: dict) -> None:  # pragma: no cover - abstract
        raise NotImplementedError

    def compute_stale(self, t_ns: int, inputs: dict, stale: tuple[str, ...]) -> None:
        """Instant t with the inputs ``stale`` stale. By default: in realtime the stage publishes
        nothing (its consumers then see the staleness themselves); in lockstep it computes with
        the last valid samples, because a missing output would halt simulated time."""
        if self.clock_mode == "lockstep":
            self.compute(t_ns, inputs)

    def input_health(self) -> dict:
        """Counters of the stage's inputs, for its diagnostics messages."""
        topics = list(self.gate.health)
        return {"input_topics": topics,
                "rejected_inputs": [self.gate.health[t].rejected for t in topics],
                "dropped_inputs": [self.gate.health[t].dropped for t in topics],
                "clipped_references": sum(h.clipped for h in self.gate.health.values()),
                "stale": bool(self.stale.current), "stale_inputs": list(self.stale.current),
                "stale_instants": self.stale.stale_instants, **self.watch_health(topics)}

    def watch_health(self, topics: list[str]) -> dict:
        """The rate/latency watch's fields of the diagnostics (empty / 0 in lockstep: not watched)."""
        w = self.watch
        if w is None:
            return {"input_rate_hz": [], "input_latency_s": [],
                    "slow_inputs": [], "late_inputs": [], "rate_episodes": 0, "latency_episodes": 0}
        now = self._now_ns()
        known = [t in w.streams for t in topics]
        return {"input_rate_hz": [w.rate_hz(t, now) if k else math.nan for t, k in zip(topics, known)],
                "input_latency_s": [w.mean_latency_s(t, now) if k else math.nan for t, k in zip(topics, known)],
                "slow_inputs": w.slow_inputs, "late_inputs": w.late_inputs,
                "rate_episodes": w.rate_episodes, "latency_episodes": w.latency_episodes}

    @staticmethod
    def stamp(msg, t_ns: int) -> None:
        msg.header.stamp = Time(nanoseconds=t_ns).to_msg()

    def close(self) -> None:
        health = ""
        if self.gate.health:
            health = (f"; inputs: {self.gate.summary()}; instants with a lost sample {self.lost_instants} "
                      f"({self.lost_sample_policy}); stale instants {self.stale.stale_instants}")
            if self.stale.episodes:
                health += " (onsets at " + ", ".join(f"{t * 1e-9:.3f} s" for t, _, _ in self.stale.episodes[:5]) + \
                          (" ..." if len(self.stale.episodes) > 5 else "") + ")"
        if self.watch is not None and self.watch.streams:
            health += (f"; rate episodes {self.watch.rate_episodes}, latency episodes "
                       f"{self.watch.latency_episodes}")
        first = "" if self.first_late_ns is None else f", the first at t = {self.first_late_ns * 1e-9:.3f} s"
        say(f"[{self.get_name()}] {self.computed_instants} instants computed, "
            f"{self.late_instants} without their exact inputs{first} ({self.clock_mode}){health}", flush=True)
        self.print_realtime_report()

    def print_realtime_report(self) -> None:
        """Realtime: the timer line (jitter, missed ticks) and the watch line of the end of run."""
        if self.clock_mode != "realtime":
            return
        name = self.get_name()
        say(f"[{name}] timer: {self.timer_stats.summary()}; missed ticks {self.missed_ticks}", flush=True)
        if self.watch is not None and self.watch.streams:
            say(f"[{name}] rate/latency watch: {self.watch.summary()}", flush=True)
