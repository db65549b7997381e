"""What a stage does with an incoming message before its law sees it (ROS-free): validation
against physical bounds, clipping of reference commands, seeded message-loss injection, and the
staleness of its input streams. README, "Faults", has the table of what each fault does.

Admission (``InputGate.admit``), in this order:

1. **drop** (fault injection, ``fault.drop_topics``, ``fault.drop_fraction``, ``fault.drop_seed``):
   the message is discarded as if the network had lost it. The decision is a function of
   (seed, topic, sample stamp) only, so every subscriber that applies the same parameters loses
   the same samples (like a loss at the publisher) and a lockstep run stays deterministic. A
   topic's first sample at a subscriber is never dropped (a stage needs one valid sample of
   each input before it can compute).
2. **reject**: NaN, infinite or out-of-range fields (bounds below) reject the message; so does
   a stamp that is not an instant of the producer's period, or that lies more than
   ``max_stamp_ahead_s`` (1 s) after the consumer's clock (no stage needs such a sample, and
   storing them would let a stray publisher crowd out the samples it does need).
3. **clip**: a reference command beyond the consumer's command limits is clipped to them
   (and counted); beyond the physical bounds it is rejected.

A dropped or rejected message still tells a lockstep stage that its producer has passed that
instant: the stage computes it with its last valid sample of the topic (``TickInputs.add_lost``),
so the graph never waits for a sample that will not come, and nothing invalid reaches a law (or
an adaptive weight). A valid message of the same stamp arriving later still wins if the stage has
not computed that instant yet.

Physical bounds (rad, rad/s, ft/s, ft; the plant and estimator messages use the same):

* airspeed VT in (0, 30,000) ft/s (Mach ~30 at 80,000 ft: beyond any vehicle here);
* |α|, |β| < 90 deg; |θ| <= 90 deg (3-2-1 Euler angles); φ, ψ finite;
* |p|, |q|, |r| <= 20 rad/s (1146 deg/s; the F-16 of E10 stays below 5 rad/s even diverging);
* altitude in [-2,000, 400,000] ft; Mach in (0, 30); dynamic pressure >= 0;
* surface commands |δ| <= 90 deg, throttle in [0, 1] or NaN (NaN: keep the last throttle);
* body-rate commands as the rates; their derivatives finite;
* inlet status: levels >= 0 and finite, Mach in (0, 30).

Staleness (``StaleMonitor``): an input is stale at instant t when t minus the stamp of its
latest *valid* sample exceeds the stage's ``stale_timeout_s`` (simulated time). What the stage
does then is its own (the NDI nodes hold their last output and freeze adaptation; the others
publish nothing), see the node modules.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, field
from typing import Callable

DEG = math.pi / 180.0

MAX_AIRSPEED_FPS = 30_000.0
MAX_AERO_ANGLE_RAD = 90.0 * DEG
MAX_PITCH_RAD = 90.0 * DEG
MAX_RATE_RAD_S = 20.0
ALTITUDE_RANGE_FT = (-2_000.0, 400_000.0)
MAX_MACH = 30.0
MAX_SURFACE_RAD = 90.0 * DEG

# ReferenceCommand.command_type values (ghv_msgs/msg/ReferenceCommand)
ANGLES_AERO, ANGLES_EULER, BODY_RATES = 0, 1, 2


@dataclass(frozen=True)
class Bound:
    """Allowed values of one numeric field: finite and in [low, high] (open ends where
    ``open_low``/``open_high``); NaN allowed only with ``allow_nan``."""

    name: str
    low: float = -math.inf
    high: float = math.inf
    open_low: bool = False
    open_high: bool = False
    allow_nan: bool = False

    def violation(self, value) -> str | None:
        try:
            v = float(value)
        except (TypeError, ValueError):
            return f"{self.name} = {value!r} is not a number"
        if math.isnan(v):
            return None if self.allow_nan else f"{self.name} is NaN"
        if math.isinf(v):
            return f"{self.name} is {v}"
        too_low = v <= self.low if self.open_low else v < self.low
        too_high = v >= self.high if self.open_high else v > self.high
        if too_low or too_high:
            lo, hi = ("(" if self.open_low else "["), (")" if self.open_high else "]")
            return f"{self.name} = {v:.6g} is outside {lo}{self.low:.6g}, {self.high:.6g}{hi}"
        return None


def _aero(name):
    return Bound(name, -MAX_AERO_ANGLE_RAD, MAX_AERO_ANGLE_RAD, open_low=True, open_high=True)


def _rate(name):
    return Bound(name, -MAX_RATE_RAD_S, MAX_RATE_RAD_S)


_AIRSPEED = Bound("airspeed", 0.0, MAX_AIRSPEED_FPS, open_low=True, open_high=True)
_ATTITUDE = (Bound("phi"), Bound("theta", -MAX_PITCH_RAD, MAX_PITCH_RAD), Bound("psi"))
_RATES = (_rate("p"), _rate("q"), _rate("r"))
_ALTITUDE = Bound("altitude", *ALTITUDE_RANGE_FT)
_MACH = Bound("mach", 0.0, MAX_MACH, open_low=True, open_high=True)

#: message type name -> bounds of its numeric scalar fields
FIELD_BOUNDS: dict[str, tuple[Bound, ...]] = {
    "VehicleState": (_AIRSPEED, _aero("alpha"), _aero("beta"), *_ATTITUDE, *_RATES, Bound("north"),
                     Bound("east"), _ALTITUDE, _MACH, Bound("dynamic_pressure", 0.0),
                     Bound("engine_power", 0.0, 100.0, allow_nan=True), Bound("throttle", 0.0, 1.0)),
    "StateEstimate": (_AIRSPEED, _aero("alpha"), _aero("beta"), *_ATTITUDE, *_RATES, _ALTITUDE),
    "BodyRateCommand": (*_RATES, Bound("p_dot"), Bound("q_dot"), Bound("r_dot")),
    "InletStatus": (Bound("outer_level", 0.0), Bound("inner_level", 0.0), _MACH),
}


def _check_fields(msg, bounds) -> str | None:
    for b in bounds:
        why = b.violation(getattr(msg, b.name))
        if why is not None:
            return why
    return None


def check_surface_command(msg) -> str | None:
    """SurfaceCommand: every deflection finite with |δ| <= 90 deg; throttle in [0, 1] or NaN."""
    deflection = list(msg.deflection)
    if not deflection:
        return "deflection is empty"
    names = list(msg.names)
    if names and len(names) != len(deflection):
        return f"{len(names)} names for {len(deflection)} deflections"
    for i, d in enumerate(deflection):
        why = Bound(f"deflection[{i}]", -MAX_SURFACE_RAD, MAX_SURFACE_RAD).violation(d)
        if why is not None:
            return why
    return Bound("throttle", 0.0, 1.0, allow_nan=True).violation(msg.throttle)


def check_measurement(msg) -> str | None:
    """Measurement: the groups it says it has must be finite and in bounds (the others are NaN)."""
    groups = (("has_airspeed", (_AIRSPEED,)), ("has_attitude", _ATTITUDE), ("has_rates", _RATES),
              ("has_alpha_beta", (_aero("alpha"), _aero("beta"))), ("has_altitude", (_ALTITUDE,)))
    for flag, bounds in groups:
        if getattr(msg, flag):
            why = _check_fields(msg, bounds)
            if why is not None:
                return why
    return None


def reference_checker(expected_type: int | None = None) -> Callable[[object], str | None]:
    """ReferenceCommand check for a consumer of ``expected_type`` (None: any type): the fields
    of its command type finite and within the physical bounds (others are NaN by design);
    airspeed NaN (hold trim) or a valid VT."""

    def check(msg) -> str | None:
        kind = int(msg.command_type)
        if kind not in (ANGLES_AERO, ANGLES_EULER, BODY_RATES):
            return f"command_type = {kind} is not one of 0 (angles_aero), 1 (euler), 2 (body_rates)"
        if expected_type is not None and kind != expected_type:
            return f"command_type = {kind}; this consumer needs {expected_type}"
        bounds = {ANGLES_AERO: (_aero("alpha"), _aero("beta")), ANGLES_EULER: _ATTITUDE, BODY_RATES: _RATES}[kind]
        why = _check_fields(msg, bounds)
        if why is not None:
            return why
        return Bound("airspeed", 0.0, MAX_AIRSPEED_FPS, open_low=True, open_high=True,
                     allow_nan=True).violation(msg.airspeed)

    return check


#: message types no stage reads numbers from (e.g. a lockstep wait on them): not checked
UNCHECKED_TYPES = ("ActuatorState", "AdaptiveDiagnostics", "Disturbance")


def checker_for(msg_type: str, expected_reference_type: int | None = None) -> Callable[[object], str | None]:
    """The validity check of a message type (its ROS name, e.g. 'VehicleState'): returns None
    for a valid message, else why it is not."""
    if msg_type in UNCHECKED_TYPES:
        return lambda msg: None
    if msg_type == "ReferenceCommand":
        return reference_checker(expected_reference_type)
    if msg_type == "SurfaceCommand":
        return check_surface_command
    if msg_type == "Measurement":
        return check_measurement
    if msg_type in FIELD_BOUNDS:
        bounds = FIELD_BOUNDS[msg_type]
        return lambda msg: _check_fields(msg, bounds)
    raise ValueError(f"no validity check for message type {msg_type!r}; known: "
                     f"{sorted([*FIELD_BOUNDS, 'ReferenceCommand', 'SurfaceCommand', 'Measurement'])}")


@dataclass(frozen=True)
class CommandLimits:
    """Limits a reference consumer clips its commands to (the consumer's parameters).

    alpha_rad, beta_rad : (low, high), rad — absolute α, β commands (ANGLES_AERO);
    rate_rad_s : float — |p|, |q|, |r| commands (BODY_RATES), rad/s.
    """

    alpha_rad: tuple[float, float] = (-10.0 * DEG, 20.0 * DEG)
    beta_rad: tuple[float, float] = (-8.0 * DEG, 8.0 * DEG)
    rate_rad_s: float = 200.0 * DEG

    def __post_init__(self):
        for name in ("alpha_rad", "beta_rad"):
            lo, hi = getattr(self, name)
            if not (-MAX_AERO_ANGLE_RAD < lo < hi < MAX_AERO_ANGLE_RAD):
                raise ValueError(f"{name} = {(lo, hi)!r} must satisfy -90 deg < low < high < 90 deg")
        if not (0.0 < self.rate_rad_s <= MAX_RATE_RAD_S):
            raise ValueError(f"rate_rad_s = {self.rate_rad_s!r} must be in (0, {MAX_RATE_RAD_S}] rad/s")


def clip_reference(msg, limits: CommandLimits) -> list[str]:
    """Clip a (valid) ReferenceCommand in place to ``limits``; returns the clipped fields."""
    clipped = []
    kind = int(msg.command_type)
    if kind == ANGLES_AERO:
        pairs = (("alpha", limits.alpha_rad), ("beta", limits.beta_rad))
    elif kind == BODY_RATES:
        r = limits.rate_rad_s
        pairs = (("p", (-r, r)), ("q", (-r, r)), ("r", (-r, r)))
    else:
        pairs = ()
    for name, (lo, hi) in pairs:
        v = float(getattr(msg, name))
        c = min(max(v, lo), hi)
        if c != v:
            setattr(msg, name, c)
            clipped.append(name)
    return clipped


def _norm(topic: str) -> str:
    return topic.lstrip("/")


class DropInjector:
    """Seeded loss of a fraction of the samples of chosen topics (fault injection).

    ``drops(topic, stamp_ns)`` is True for a fraction ``fraction`` of the stamps, decided by a
    hash of (seed, topic, stamp) alone: every subscriber with the same parameters drops the same
    samples, whatever the delivery order.
    """

    def __init__(self, fraction: float = 0.0, seed: int = 0, topics=()) -> None:
        if not (0.0 <= fraction <= 1.0):
            raise ValueError(f"drop fraction = {fraction!r} must be in [0, 1]")
        self.fraction = float(fraction)
        self.seed = int(seed)
        self.topics = frozenset(_norm(t) for t in topics if t)

    @property
    def active(self) -> bool:
        return self.fraction > 0.0 and bool(self.topics)

    def applies_to(self, topic: str) -> bool:
        return self.active and _norm(topic) in self.topics

    def uniform(self, topic: str, stamp_ns: int) -> float:
        """The sample's draw in [0, 1): a hash of (seed, topic, stamp)."""
        h = hashlib.blake2b(f"{self.seed}|{_norm(topic)}|{int(stamp_ns)}".encode(), digest_size=8).digest()
        return int.from_bytes(h, "little") / 2.0**64

    def drops(self, topic: str, stamp_ns: int) -> bool:
        return self.applies_to(topic) and self.uniform(topic, stamp_ns) < self.fraction


ACCEPT, DROP, REJECT = "accept", "drop", "reject"


def reason_kind(why: str) -> str:
    """A short class of a rejection reason, for the counts: 'alpha NaN', 'q inf', 'airspeed out of
    range', 'stamp off grid', 'stamp ahead', 'command_type', ..."""
    name = why.split(" ", 1)[0]
    if why.endswith(" is NaN"):
        return f"{name} NaN"
    if why.endswith((" is inf", " is -inf")):
        return f"{name} inf"
    if " is outside " in why:
        return f"{name} out of range"
    if "not an instant of its producer" in why:
        return "stamp off grid"
    if "ahead of this node's clock" in why:
        return "stamp ahead"
    if why.startswith("command_type"):
        return "command_type"
    return why[:40]


@dataclass
class TopicHealth:
    """Per-input counters of a stage (numbers of messages)."""

    received: int = 0
    accepted: int = 0
    dropped: int = 0
    rejected: int = 0
    clipped: int = 0
    last_reason: str = ""
    reasons: dict[str, int] = field(default_factory=dict)  # rejection reason (field part) -> count


class InputGate:
    """Admission of a stage's incoming messages: drop (fault injection), reject, clip; counted
    per topic. See the module docstring for the order and the semantics."""

    def __init__(self, drop: DropInjector | None = None, max_ahead_ns: int = 1_000_000_000) -> None:
        self.drop = drop or DropInjector()
        self.max_ahead_ns = int(max_ahead_ns)
        self._checks: dict[str, Callable[[object], str | None]] = {}
        self._limits: dict[str, CommandLimits] = {}
        self.health: dict[str, TopicHealth] = {}

    def add(self, topic: str, check: Callable[[object], str | None], clip_to: CommandLimits | None = None) -> None:
        """Guard ``topic`` with ``check`` (None: valid, else the reason) and, for reference
        commands, clip to ``clip_to``."""
        self._checks[topic] = check
        if clip_to is not None:
            self._limits[topic] = clip_to
        self.health[topic] = TopicHealth()

    def admit(self, topic: str, stamp_ns: int, msg, now_ns: int | None = None,
              producer_period_ns: int | None = None) -> tuple[str, str]:
        """(verdict, reason): ACCEPT (msg may have been clipped in place), DROP or REJECT.

        Besides the values, the sample's stamp must be an instant of its producer (a multiple of
        ``producer_period_ns``) and not more than ``max_ahead_ns`` after the consumer's clock
        ``now_ns`` (a stage never needs a sample from further ahead; storing such samples would
        let a stray publisher crowd out the ones it needs)."""
        h = self.health[topic]
        h.received += 1
        if h.accepted > 0 and self.drop.drops(topic, stamp_ns):
            h.dropped += 1
            return DROP, "dropped by fault injection"
        why = self._checks[topic](msg)
        if why is None and producer_period_ns and stamp_ns % producer_period_ns:
            why = (f"stamp {stamp_ns * 1e-9:.9f} s is not an instant of its producer "
                   f"(period {producer_period_ns * 1e-9:g} s)")
        if why is None and now_ns is not None and self.max_ahead_ns > 0 and stamp_ns > now_ns + self.max_ahead_ns:
            why = (f"stamp {stamp_ns * 1e-9:.3f} s is {(stamp_ns - now_ns) * 1e-9:.3f} s ahead of this "
                   f"node's clock (max_stamp_ahead_s = {self.max_ahead_ns * 1e-9:g})")
        if why is not None:
            h.rejected += 1
            h.last_reason = why
            key = reason_kind(why)
            h.reasons[key] = h.reasons.get(key, 0) + 1
            return REJECT, why
        limits = self._limits.get(topic)
        if limits is not None:
            clipped = clip_reference(msg, limits)
            if clipped:
                h.clipped += 1
                h.accepted += 1
                return ACCEPT, f"clipped {', '.join(clipped)} to the command limits"
        h.accepted += 1
        return ACCEPT, ""

    def totals(self) -> dict[str, int]:
        return {k: sum(getattr(h, k) for h in self.health.values())
                for k in ("received", "accepted", "dropped", "rejected", "clipped")}

    def summary(self) -> str:
        """One line: per input, rejected/dropped/clipped counts (what the end-of-run line shows)."""
        parts = []
        for topic, h in self.health.items():
            s = f"{topic}: rejected {h.rejected}, dropped {h.dropped}"
            if topic in self._limits:
                s += f", clipped {h.clipped}"
            if h.rejected:
                s += f" ({', '.join(f'{k} {n}' for k, n in sorted(h.reasons.items()))})"
            parts.append(s)
        return "; ".join(parts)


class StaleMonitor:
    """Which inputs are stale at an instant: t - (stamp of the latest valid sample) > timeout.

    ``timeout_ns`` <= 0 disables it. Counts the instants spent stale and the stale episodes
    (onset instant, topics, age of the newest sample at the onset).
    """

    def __init__(self, timeout_ns: int) -> None:
        self.timeout_ns = int(timeout_ns)
        self.stale_instants = 0
        self.episodes: list[tuple[int, tuple[str, ...], int]] = []
        self.current: tuple[str, ...] = ()

    def check(self, t_ns: int, latest_valid: dict[str, int | None]) -> tuple[str, ...]:
        if self.timeout_ns <= 0:
            return ()
        ages = {topic: t_ns - s for topic, s in latest_valid.items() if s is not None}
        stale = tuple(sorted(topic for topic, age in ages.items() if age > self.timeout_ns))
        if stale:
            self.stale_instants += 1
            if not self.current:
                self.episodes.append((int(t_ns), stale, max(ages[t] for t in stale)))
        self.current = stale
        return stale
