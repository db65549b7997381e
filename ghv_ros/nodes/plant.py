"""Plant node: integrates the truth plant (GHV 6-DOF, GHV longitudinal or F-16) and owns /clock.

``vehicle: ghv_longitudinal`` is the chapter-4 truth plant of E5
(``stages/longitudinal_plant.py``); it has no inlet unstart model and no disturbance
input, so ``unstart_enabled`` must be false and ``disturbance_pulses`` empty (a configuration
error naming the parameter otherwise).

The plant is the only /clock publisher. At every output instant t_k = k·P (``graph.plant_rate_hz``,
100 Hz by default) it publishes /clock, ``truth/state`` and ``truth/actuators`` stamped t_k (in
lockstep truth/state first: the stages take a sample's stamp as evidence of time, so the chain
starts before /clock goes out); then it applies the velocity-level stage's latest command at or
before t_k, holds it (zero-order hold) and integrates [t_k, t_k + P) with the fixed step ``dt_s``
(1 ms, RK4; ``PlantComponent.advance``, one compiled call) — see
``ghv_ros/runtime/schedule.py`` for the latency semantics.

Clock modes (``graph.clock_mode``):
* lockstep: the plant advances past t_k only when every topic of ``lockstep_wait_for`` has its
  sample for t_k (by default the surface command): deterministic, as fast as the machine allows.
  In a recorded run it also stays within ``recorder_lag_max_s`` of what the recorder has written
  of every stream (``/ghv/recorder_progress``; README "Background nodes and lockstep flow control").
  While it waits longer than ``stall_warning_s`` of wall time it says what it is waiting for.
* realtime: simulated time is paced to the wall clock times ``rate_factor``, after
  ``start_delay_s`` of wall time at t = 0 for discovery. Each tick makes one instant t_k due; the
  plant advances past it as soon as the command of t_k has arrived, at the latest at the next
  tick, then with the last command held and the instant counted late (reported at shutdown). A
  run in which no instant is late integrates exactly the commands of the lockstep run. The end-of-run report also
  gives the timer's wall-interval jitter, the pacing lag (how far the last tick was behind
  t0 + t / rate_factor; rcl skips the periods a late timer missed, so each missed tick leaves one
  period of lag: the plant's "missed ticks") and the rate/latency watch of the surface command
  (``nodes/stage.py``: latency at the plant is 0 when the command of t arrived before the plant
  moved past t).

``actuators`` selects the GHV surface actuator model (``stages/plant.py``
``ACTUATOR_MODELS``): ``dissertation`` (default, section 1.4.1) or ``direct`` (E11, section 7.6,
with ``delay_s: 0.0`` and ``unstart_enabled: false`` as the text's E11 set-up).

``duration_s`` > 0 ends the run: the plant exits with status 0 when simulated time reaches it.

Commands pass the input gate (``runtime/input_gate.py``): a surface command with a NaN,
infinite or out-of-range (|δ| > 90 deg, throttle outside [0, 1]) value is rejected and counted,
and the last valid command is held; ``fault.drop_*`` may drop commands the same way.
"""

from __future__ import annotations

import time

from ghv_msgs.msg import ActuatorState, SurfaceCommand, VehicleState
from rosgraph_msgs.msg import Clock
from rclpy.clock import Clock as RclClock, ClockType
from rclpy.time import Time

from ghv_ros.runtime.input_gate import ACCEPT, REJECT, checker_for
from ghv_ros.runtime.schedule import InputSpec, TickInputs
from ghv_ros.graph import NODES, PRODUCER
from ghv_ros.nodes.base import plain_callback
from ghv_ros.nodes.ndi_common import declare_flight_condition
from ghv_ros.nodes.executable import LOCKSTEP_HISTORY, ConfigurationError, message_class, qos_for, run, say
from ghv_ros.nodes.stage import StageNode, stamp_ns
from ghv_ros.runtime.parameters import ParameterError
from ghv_ros.stages.plant_parameters import PLANT_PARAMETERS, check_plant_values, plant_component
from ghv_ros.topics import BY_NAME, DATA_TOPICS, INPUTS_READY, PUBLISH_COUNTS, RECORDER_PROGRESS, RECORDER_READY


class PlantNode(StageNode):
    def __init__(self) -> None:
        super().__init__("plant")
        v = self.declare_schema(PLANT_PARAMETERS)
        v["flight.mach"], v["flight.altitude_ft"] = declare_flight_condition(self)
        try:
            check_plant_values(v)  # before the model is built
        except ParameterError as exc:
            raise ConfigurationError(exc.located(self._where(exc.name))) from None
        self.rate_factor = v["rate_factor"]
        self.duration_ns = int(round(1e9 * v["duration_s"]))
        self.warmup_ns = max(self.period_ns, int(round(1e9 * v["realtime_warmup_s"])))
        self.start_delay_s = v["start_delay_s"]
        self.start_subscribers = v["start_when_subscribed"]
        self.wait_for_recorder = v["start_when_recorder_ready"]
        self._recorder_ready = not self.wait_for_recorder
        lag_max = v["recorder_lag_max_s"]
        limit = 0.9 * LOCKSTEP_HISTORY * self.period_ns * 1e-9
        if lag_max > limit:
            raise ConfigurationError(
                f"parameter 'recorder_lag_max_s' of node 'plant'{self._where('recorder_lag_max_s')} = {lag_max:g} s "
                f"must be in [0, {limit:g}] s: 90 % of the lockstep history of {LOCKSTEP_HISTORY} samples at the "
                f"plant's period of {self.period_ns * 1e-9:g} s")
        self.recorder_lag_max_ns = int(round(lag_max * 1e9))
        self._recorded_ns = 0  # the recorder's progress: every sample before it is written
        self._slowest_stream = "?"  # the stream that sets that progress
        self._inputs_awaited = {n.strip() for n in v["start_when_inputs_ready"].split(",") if n.strip()}
        unknown = sorted(self._inputs_awaited - set(NODES))
        if unknown:
            raise ConfigurationError(
                f"parameter 'start_when_inputs_ready' of node 'plant'{self._where('start_when_inputs_ready')} "
                f"names unknown nodes {unknown}; allowed: {list(NODES)}")
        self._inputs_ready: set[str] = set()
        self.stall_warning_s = v["stall_warning_s"]
        self.stall_timeout_s = v["stall_timeout_s"]
        wait_for = list(v["lockstep_wait_for"])
        unknown = [t for t in wait_for if t not in DATA_TOPICS]
        if unknown:
            raise ConfigurationError(f"parameter 'lockstep_wait_for' of node 'plant'{self._where('lockstep_wait_for')} "
                                     f"names unknown topics {unknown}; allowed: {sorted(DATA_TOPICS)}")
        dt_s = v["dt_s"]
        steps = round(self.period_ns * 1e-9 / dt_s)
        if steps < 1 or abs(steps * dt_s - self.period_ns * 1e-9) > 1e-12:
            raise ConfigurationError(
                f"parameter 'graph.plant_rate_hz' = {1e9 / self.period_ns:g} Hz must divide 1/dt_s = {1 / dt_s:g} Hz")
        self.steps_per_output = steps
        try:
            self.plant = plant_component(v)
        except ValueError as exc:
            raise ConfigurationError(f"node 'plant': {exc}") from None

        self.clock_pub = self.publisher(Clock, "/clock")
        self.state_pub = self.publisher(VehicleState, "truth/state")
        self.act_pub = self.publisher(ActuatorState, "truth/actuators")
        # The plant's inputs: the command (applied) and whatever else lockstep waits for.
        self.waits = TickInputs([])
        topics = set(wait_for) | {"control/surface_command"}
        for topic in sorted(topics):
            spec = InputSpec(topic, self.stage_periods_ns[PRODUCER[topic]], required=topic in wait_for)
            self.waits.add_spec(spec)
            if self.watch is not None:
                self.watch.add_stream(topic, spec.producer_period_ns)
            self.gate.add(topic, checker_for(BY_NAME[topic].msg_type.rsplit("/", 1)[1]))
            self.create_subscription(message_class(BY_NAME[topic].msg_type), topic,
                                     lambda m, t=topic: self._on_input(t, m), self._qos(topic))
        if self.wait_for_recorder:
            from std_msgs.msg import Header, String

            self.create_subscription(String, RECORDER_READY, self._on_recorder_ready, qos_for(PUBLISH_COUNTS))
            if self.clock_mode == "lockstep" and self.recorder_lag_max_ns:
                self.create_subscription(Header, RECORDER_PROGRESS, self._on_recorder_progress, 1)
        if self.clock_mode == "realtime" and self._inputs_awaited:
            from std_msgs.msg import String

            self.create_subscription(String, INPUTS_READY, lambda m: self._inputs_ready.add(m.data),
                                     qos_for(PUBLISH_COUNTS))
        self.rejected_commands = 0
        self.late_instants = 0
        self.t_ns = 0
        self._waiting_since = time.monotonic()
        self._last_reannounce = 0.0
        self._warned = False
        self._foreign_checks = 0
        self.create_timer(1.0, plain_callback(self._check_single_graph), clock=self._wall_clock())
        if self.clock_mode == "lockstep":
            self.create_timer(0.05, self._watchdog, clock=self._wall_clock())
        else:
            self._start_wall = time.monotonic() + self.start_delay_s
            self._t0_wall_ns = None
            self.pacing_lag_ns = 0
            self.create_timer(self.period_ns * 1e-9 / self.rate_factor, plain_callback(self._realtime_tick),
                              clock=self._wall_clock())

    def on_run_start(self) -> None:
        self._waiting_since = time.monotonic()
        if self.clock_mode == "lockstep":
            self._publish()  # t = 0 (transient local: a reader that matches later still gets it)
            self._lockstep_advance()
        else:
            self._start_wall = time.monotonic() + self.start_delay_s

    def health_counts(self) -> dict[str, int]:
        return {**super().health_counts(), "rejected_commands": self.rejected_commands,
                "reached_duration": int(self._reached_duration),
                "computed_instants": self.t_ns // self.period_ns}

    #: One-second checks in a row that see a second publisher of /clock before the run stops (a
    #: graph that refuses to start here may take some seconds to stop its nodes).
    FOREIGN_CHECKS = 10

    def _check_single_graph(self) -> None:
        """The plant is the one publisher of /clock on its domain: a second one is another graph (or
        a replay) whose samples would mix with this run's. (truth/state is not checked: a fault
        test injects samples into it on purpose, and the stages reject them.) Seen in
        ``FOREIGN_CHECKS`` checks in a row (a graph that refuses to start on this domain leaves
        within them), it stops the run, incomplete, naming the domain and the other nodes."""
        if self.run_complete:
            return
        others = [f"{i.node_namespace.rstrip('/')}/{i.node_name}"
                  for i in self.get_publishers_info_by_topic("/clock")
                  if not (i.node_name == self.get_name() and i.node_namespace == self.get_namespace())]
        self._foreign_checks = self._foreign_checks + 1 if others else 0
        if self._foreign_checks >= self.FOREIGN_CHECKS:
            import os

            domain = os.environ.get("ROS_DOMAIN_ID", "0") or "0"
            self.end_reason = (f"another graph: ROS_DOMAIN_ID={domain} has a second publisher of /clock "
                               f"({', '.join(sorted(set(others)))}); pick another domain "
                               "(export ROS_DOMAIN_ID=N) or unset ROS_DOMAIN_ID and let ghv launch pick a free one")
            self._end_incomplete()

    def _end_incomplete(self) -> None:
        self.get_logger().error(f"the run stops at t = {self.t_ns * 1e-9:.3f} s: {self.end_reason}")
        self.exit_status = 3
        self._at_end = self.run_complete = True

    _reached_duration = False

    def _qos(self, topic):
        return qos_for(topic, self.clock_mode)

    @staticmethod
    def _wall_clock():
        # The plant paces (or watches) itself on the wall clock: it is the source of /clock.
        return RclClock(clock_type=ClockType.STEADY_TIME)

    def _on_recorder_ready(self, _msg) -> None:
        if not self._recorder_ready:
            self._recorder_ready = True
            self.get_logger().info("recorder ready: every stream it records has matched its publisher")

    def _on_recorder_progress(self, msg) -> None:
        self._recorded_ns = max(self._recorded_ns, stamp_ns(msg.stamp))
        self._slowest_stream = msg.frame_id
        self._lockstep_advance()

    def _recorder_keeps_up(self) -> bool:
        """Lockstep with a recorder: t is within recorder_lag_max_s of what it has written."""
        return (not self.wait_for_recorder or not self.recorder_lag_max_ns
                or self.t_ns - self._recorded_ns < self.recorder_lag_max_ns)

    # -- inputs --------------------------------------------------------------------------
    def _on_input(self, topic: str, msg) -> None:
        stamp = stamp_ns(msg.header.stamp)
        verdict, why = self.gate.admit(topic, stamp, msg, self.t_ns, self.waits.inputs[topic].producer_period_ns)
        if verdict == ACCEPT:
            if self.waits.add(topic, stamp, msg) and self.watch is not None:
                self.watch.arrived(topic, stamp, self.t_ns)  # latency at the plant: 0 = in time
        else:
            self.waits.add_lost(topic, stamp)  # the last valid command is held (zero-order hold)
            if verdict == REJECT:
                self._report_rejection(topic, stamp, why)
        if self.clock_mode == "lockstep":
            self._lockstep_advance()
        elif self._due:
            self._realtime_advance()
        elif self._cold_start and self._t0_wall_ns is None:
            self._warmup_advance()

    def _apply_command(self, msg: SurfaceCommand | None) -> None:
        if msg is None:
            return
        try:
            names = tuple(self.plant.surface_names)
            if list(msg.names) and tuple(msg.names) != names:
                raise ValueError(f"surface names {list(msg.names)} != {list(names)}")
            self.plant.set_command(msg.deflection, msg.throttle)
        except ValueError as exc:
            self.rejected_commands += 1
            self.get_logger().warning(f"rejected surface command ({self.rejected_commands}): {exc}")

    # -- stepping ------------------------------------------------------------------------
    _first_advance_wall: float | None = None  # wall (monotonic) s of the first and last advance
    _last_advance_wall = 0.0
    #: Set at duration_s (or divergence): runtime.run then ends the node with exit status 0.
    run_complete = False
    _at_end = False  # simulated time has reached duration_s: no further advance

    def _advance_one(self) -> None:
        if self._first_advance_wall is None:
            self._first_advance_wall = time.monotonic()
        self._apply_command(self.waits.get("control/surface_command", self.t_ns))
        self.waits.release(self.t_ns)
        try:
            self.plant.advance(self.steps_per_output)
        except (FloatingPointError, ValueError) as exc:
            # A closed loop that diverges is a result, not a software fault: end the run here,
            # say so, and leave everything recorded up to now.
            say(f"[plant] DIVERGED at t = {self.t_ns * 1e-9:.3f} s: {exc}; the run ends", flush=True)
            self.end_reason = f"diverged: the closed loop diverged at t = {self.t_ns * 1e-9:.3f} s ({exc})"
            self._at_end = self.run_complete = True
            return
        self.t_ns += self.period_ns
        self._publish()
        self._waiting_since = time.monotonic()
        self._last_advance_wall = self._waiting_since
        self._warned = False
        if self.duration_ns and self.t_ns >= self.duration_ns:
            # The spin loop ends the node normally once run_complete is set (runtime.run). The
            # plant first waits for the inputs of the final instant (realtime: until the next
            # tick), so that its whole chain (down to the surface command) is computed and recorded.
            self._at_end = self._reached_duration = True

    def _graph_ready(self) -> bool:
        if self._at_end or not self.active:
            return False
        if self.t_ns > 0:
            return True
        return (self._recorder_ready and self.state_pub.get_subscription_count() >= self.start_subscribers
                and not self._stages_not_ready())

    def _stages_not_ready(self) -> list[str]:
        if self.clock_mode != "realtime":
            return []  # lockstep streams are transient-local: a late match still gets instant 0
        return sorted(self._inputs_awaited - self._inputs_ready)

    def _not_ready_reason(self) -> str:
        why = []
        if not self._recorder_ready:
            why.append(f"the recorder's announcement on {RECORDER_READY}")
        stages = self._stages_not_ready()
        if stages:
            why.append(f"the inputs of {', '.join(stages)} to match ({INPUTS_READY})")
        n = self.state_pub.get_subscription_count()
        if n < self.start_subscribers:
            why.append(f"truth/state subscribers ({n} of {self.start_subscribers} matched)")
        return " and ".join(why)

    def _lockstep_advance(self) -> None:
        while self._graph_ready() and self.waits.ready(self.t_ns) and self._recorder_keeps_up():
            self._advance_one()
        if self._at_end and not self.run_complete and self.waits.ready(self.t_ns):
            self.run_complete = True

    def _watchdog(self) -> None:
        if not self.active or self.run_complete:
            return
        self._lockstep_advance()
        waited = time.monotonic() - self._waiting_since
        if self._at_end and not self.run_complete and waited > self.stall_warning_s:
            say(f"[plant] duration reached; the inputs of the final instant t = {self.t_ns * 1e-9:.3f} s "
                  f"did not come within {self.stall_warning_s:g} s ({self.waits.missing(self.t_ns)}); "
                  "the run ends without them", flush=True)
            self.run_complete = True
            return
        if waited > 2.0 and time.monotonic() - self._last_reannounce > 2.0:
            # Re-announce the current instant every 2 s while waiting: insurance against a stage
            # that missed the clock sample (stages ignore repeated stamps; the recorder keeps them).
            self._last_reannounce = time.monotonic()
            self.clock_pub.publish(Clock(clock=Time(nanoseconds=self.t_ns).to_msg()))
        if waited > self.stall_warning_s and not self._warned:
            self._warned = True
            if not self._graph_ready():
                missing = self._not_ready_reason()
            elif self.waits.ready(self.t_ns) and not self._recorder_keeps_up():
                missing = (f"the recorder (every stream written up to t = {self._recorded_ns * 1e-9:.3f} s, the "
                           f"slowest {self._slowest_stream}; recorder_lag_max_s = {self.recorder_lag_max_ns * 1e-9:g})")
            else:
                missing = self.waits.missing(self.t_ns)
            self.get_logger().warning(
                f"lockstep: waited {waited:.1f} s at t = {self.t_ns * 1e-9:.3f} s for {missing}")
        if self.stall_timeout_s and waited > self.stall_timeout_s:
            self.end_reason = f"stalled: {self._stall_cause(waited)}"
            self._end_incomplete()

    def _stall_cause(self, waited: float) -> str:
        """What a stalled lockstep instant waits for, naming each topic's producing node."""
        at = f"no progress for {waited:.0f} s of wall time at t = {self.t_ns * 1e-9:.3f} s"
        if not self._graph_ready():
            return f"{at}, waiting for {self._not_ready_reason()}"
        missing = self.waits.missing(self.t_ns)
        if missing:
            return f"{at}: " + ", ".join(f"no {self.resolve_topic_name(t)} sample from node {PRODUCER[t]}"
                                          for t in missing)
        return (f"{at}: the recorder wrote every stream only up to t = {self._recorded_ns * 1e-9:.3f} s "
                f"(the slowest {self._slowest_stream})")

    def _realtime_tick(self) -> None:
        if self.run_complete or not self.active:
            return
        if self._at_end:  # duration reached: the final instant's command, or this tick ends the run
            self._due += 1
            self._realtime_advance()
            return
        if time.monotonic() < self._start_wall or not self._graph_ready():
            # Realtime streams are volatile: a sample published before its reader matched is lost
            # to it, and each stage computes instant 0 once, on its first inputs. So while the
            # graph discovers itself only /clock (t = 0) goes out; truth(0) starts the chain at
            # the first tick after start_delay_s with every truth/state reader matched.
            self.clock_pub.publish(Clock(clock=Time(nanoseconds=0).to_msg()))
            waited = time.monotonic() - self._start_wall
            if waited > self.stall_warning_s and not self._warned:
                self._warned = True
                self.get_logger().warning(f"realtime: t = 0 held {waited:.1f} s past start_delay_s, "
                                          f"waiting for {self._not_ready_reason()}")
            return
        now = time.monotonic_ns()
        self.timer_stats.tick(now)
        if self._t0_wall_ns is None:
            # Cold start: the first instants are the first calls of every node's code (slow, and
            # not what a run measures); see _warmup_advance.
            if not self._cold_start:
                self._cold_start = True
                self._warmup_since = time.monotonic()
                self._publish()  # truth(0): the chain of instant 0 starts now
            self._warmup_advance()
            return
        # Pacing: how far this tick is behind its wall-clock time t0 + t/rate_factor. rcl skips
        # the periods a late timer missed, so a missed tick leaves a lasting lag of one period.
        self.pacing_lag_ns = now - self._t0_wall_ns - int(self._ticks * self.period_ns / self.rate_factor)
        self._ticks += 1
        self._due += 1
        self.check_watch(self.t_ns)
        self._realtime_advance()

    first_late_ns: int | None = None  # realtime: the first instant advanced without its command
    _cold_start = False  # realtime: truth(0) is out, instant 0's command awaited
    _ticks = 0  # realtime ticks since the one that made t = 0 due
    _due = 0  # realtime: instants made due by a tick and not yet advanced past

    #: Realtime warm-up: wall s an instant waits for its command before pacing starts without it.
    WARMUP_WAIT_S = 2.0
    _warmup_since = 0.0

    def _count_late(self) -> None:
        self.late_instants += 1
        if self.first_late_ns is None:
            self.first_late_ns = self.t_ns

    def _warmup_advance(self) -> None:
        """Realtime warm-up: the instants before ``realtime_warmup_s`` (at least t = 0) advance as in
        lockstep, each once its command has arrived, unpaced and never late; pacing starts once
        the plant has advanced past them (the next tick makes the first paced instant due), or
        at once when an instant's command has not come within ``WARMUP_WAIT_S`` of wall time
        (counted late, logged: e.g. a plant launched without a velocity stage)."""
        while self.t_ns < self.warmup_ns and not self._at_end and self.waits.ready(self.t_ns):
            self._advance_one()
            self._warmup_since = time.monotonic()
        timed_out = time.monotonic() - self._warmup_since > self.WARMUP_WAIT_S
        if timed_out and self.t_ns < self.warmup_ns and not self._at_end:
            # no command for WARMUP_WAIT_S (e.g. no velocity stage launched): this instant is
            # late, and pacing starts now
            self.get_logger().warning(f"realtime warm-up: no command for t = {self.t_ns * 1e-9:.3f} s within "
                                      f"{self.WARMUP_WAIT_S:g} s of wall time; pacing starts without it")
            self._count_late()
            self._advance_one()
        if self.t_ns >= self.warmup_ns or self._at_end or timed_out:
            self._t0_wall_ns = time.monotonic_ns() - int(self.period_ns / self.rate_factor)
            self._ticks = 1

    def _realtime_advance(self) -> None:
        """Realtime: advance past each due instant t once its command (every topic of
        ``lockstep_wait_for``) has arrived, at the latest at the next tick: then with the last
        command held, counted late. An instant whose command arrives in time is integrated with
        exactly the command lockstep would use."""
        while self._due > 0 and not self.run_complete:
            ready = self.waits.ready(self.t_ns)
            if self._at_end:
                # the final instant: its command arrives (and is recorded), or the next tick ends it
                self.run_complete = ready or self._due >= 2
                return
            if not ready:
                if self._due < 2:
                    return  # wait for the command until the next tick
                self._count_late()
            self._due -= 1
            self._advance_one()

    def _publish(self) -> None:
        p = self.plant
        stamp = Time(nanoseconds=self.t_ns).to_msg()
        lockstep = self.clock_mode == "lockstep"
        if not lockstep:
            self.clock_pub.publish(Clock(clock=stamp))
        state = VehicleState()
        state.header.stamp = stamp
        state.header.frame_id = "body"
        state.vehicle = p.vehicle
        for name, value in p.truth_fields().items():
            setattr(state, name, float(value))
        self.state_pub.publish(state)
        if lockstep:
            # Lockstep: truth(t) first, so the estimator's chain starts before /clock(t) wakes
            # every node (a stage takes an input's stamp as evidence of time: nodes/stage.py).
            self.clock_pub.publish(Clock(clock=stamp))
        position, rate, commanded, pos_lim, rate_lim = p.actuator_state()
        act = ActuatorState()
        act.header.stamp = stamp
        act.names = list(p.surface_names)
        act.position = [float(v) for v in position]
        act.rate = [float(v) for v in rate]
        act.commanded = [float(v) for v in commanded]
        act.position_limited = [bool(v) for v in pos_lim]
        act.rate_limited = [bool(v) for v in rate_lim]
        act.throttle = float(p.throttle)
        self.act_pub.publish(act)

    def run_time_ns(self) -> int:
        return self.t_ns  # the plant is on the wall clock; its simulated time is its own

    def close(self) -> None:
        # print, not the logger: after SIGINT the context (and /rosout) is already shut down.
        first = "" if self.first_late_ns is None else f" (the first at t = {self.first_late_ns * 1e-9:.3f} s)"
        say(f"[plant] stopped at t = {self.t_ns * 1e-9:.3f} s ({self.clock_mode}); late instants "
              f"{self.late_instants}{first}, rejected commands {self.rejected_commands}; inputs: {self.gate.summary()}"
              + (f"; rate episodes {self.watch.rate_episodes}, latency episodes {self.watch.latency_episodes}"
                 if self.watch is not None else ""), flush=True)
        if self.clock_mode == "realtime":
            # the plant's missed ticks: its lasting lag behind the wall clock, in wall periods
            self.missed_ticks = max(0, round(self.pacing_lag_ns * self.rate_factor / self.period_ns))
            say(f"[plant] pacing: the last tick {self.pacing_lag_ns * 1e-6:.1f} ms behind its wall-clock time "
                  f"(t0 + t / rate_factor)", flush=True)
        elif self._first_advance_wall is not None and self._last_advance_wall > self._first_advance_wall:
            wall = self._last_advance_wall - self._first_advance_wall
            say(f"[plant] lockstep: {self.t_ns * 1e-9:.2f} s simulated in {wall:.2f} s wall from the first "
                  f"to the last advance ({self.t_ns * 1e-9 / wall:.2f}x real time, start-up excluded)", flush=True)
        self.print_realtime_report()


def main(args=None) -> int:
    return run(PlantNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
