"""The graph's sampling schedule and latency semantics, shared by the ROS nodes and `ghv sim`.

Time is simulated time in integer nanoseconds (no floating-point drift over long runs). Every
stage s runs at the instants t = k·P_s of its period P_s. The latency semantics of the graph:

* A stage running at t consumes, from each producer p it reads, the output of the producer's
  **latest sample at or before t**, i.e. stamped ``floor(t / P_p)·P_p``. A producer that also
  runs at t therefore hands over its sample of the same instant: the chain plant -> sensors ->
  estimator -> position-level NDI -> velocity-level NDI adds no sample delay of its own.
* The plant publishes its state at every output instant, then holds the latest surface command
  (the velocity-level stage's latest sample at or before t) over [t, t + P_plant) (zero-order
  hold). The only delays in the loop are those modelled in the plant (the input time delay and
  actuator dynamics) and the sample-and-hold of each stage.
* Every output is stamped with the instant of the sample it belongs to.

In lockstep mode a stage waits until every input it needs for t has arrived (exactly those
stamps); the plant waits for the command it needs before advancing. In realtime mode stages use
whatever arrived last and the lateness is counted (see ``ghv_ros/nodes``). The in-process runner
(``ghv_ros.sim``) evaluates the same schedule directly, so both give the same numbers.
"""

from __future__ import annotations

from dataclasses import dataclass

NS_PER_S = 1_000_000_000


def seconds_to_ns(t: float) -> int:
    return int(round(t * NS_PER_S))


def period_ns(rate_hz: float | None = None, period_s: float | None = None) -> int:
    """Period of a stage in ns, from its rate (Hz) or its period (s); must be a whole number of µs."""
    if (rate_hz is None) == (period_s is None):
        raise ValueError("give exactly one of rate_hz and period_s")
    if rate_hz is not None and not (rate_hz > 0.0):
        raise ValueError(f"rate must be > 0 Hz, got {rate_hz!r}")
    p = period_s if period_s is not None else 1.0 / rate_hz
    if not (p > 0.0):
        raise ValueError(f"period must be > 0 s, got {p!r}")
    ns = seconds_to_ns(p)
    if ns % 1000:
        if rate_hz is not None:
            lo, hi = nearest_whole_rates(rate_hz)
            raise ValueError(f"rate {rate_hz:g} Hz has the period {p * 1e6:.4f} us, not a whole number of "
                             f"microseconds; the nearest rates that have one: {lo:.6g} Hz and {hi:.6g} Hz")
        raise ValueError(f"period {p!r} s must be a whole number of microseconds")
    return ns


def nearest_whole_rates(rate_hz: float) -> tuple[float, float]:
    """Rates, Hz, below and above ``rate_hz`` whose period is a whole number of µs and that are
    written exactly in a few decimals: the divisors d of 10^6 (1, 2, 4, 5, 8, 10, ... Hz) and
    their inverses 1/d (0.5, 0.25, 0.2, 0.125, ... Hz)."""
    divisors = {d for i in range(1, 1001) if 1_000_000 % i == 0 for d in (i, 1_000_000 // i)}
    candidates = sorted(divisors | {1.0 / d for d in divisors})
    below = max((c for c in candidates if c < rate_hz), default=candidates[0])
    above = min((c for c in candidates if c > rate_hz), default=candidates[-1])
    return below, above


def latest_sample(t_ns: int, producer_period_ns: int) -> int:
    """Stamp (ns) of the producer's latest sample at or before t."""
    return (t_ns // producer_period_ns) * producer_period_ns


def is_due(t_ns: int, stage_period_ns: int) -> bool:
    return t_ns % stage_period_ns == 0


@dataclass(frozen=True)
class InputSpec:
    """An input of a stage: the topic and the period of the stage that produces it."""

    topic: str
    producer_period_ns: int
    required: bool = True  # False: use the latest value, never wait (e.g. an optional disturbance)
    #: the stage consumes the producer's sample ``lag_samples`` producer periods before the
    #: latest one at or before t (the estimator's use of the surface command applied one sample
    #: late); before the producer's first sample (t − lag·P < 0) nothing is needed (None).
    lag_samples: int = 0


class TickInputs:
    """Per-stage bookkeeping of received inputs by stamp, and the readiness rule of lockstep.

    Keeps, per topic, the messages of the few most recent stamps; ``ready(t)`` is True when every
    required input's latest sample at or before t has arrived; ``get(topic, t)`` returns it.

    A sample that arrived but cannot be used (dropped by fault injection, or rejected as invalid)
    is marked with ``add_lost``: it counts as arrived for ``ready`` (the producer has passed that
    instant; nothing else will come for it), and ``get`` then returns the newest valid sample
    before it (the stage holds its last valid input). A valid sample of that stamp arriving later
    replaces the mark.
    """

    def __init__(self, inputs: list[InputSpec], keep: int = 256) -> None:
        self.keep = keep
        self.inputs: dict[str, InputSpec] = {}
        self._by_topic: dict[str, dict[int, object]] = {}
        self._lost: dict[str, set[int]] = {}
        self.latest: dict[str, tuple[int, object] | None] = {}
        for spec in inputs:
            self.add_spec(spec)

    def add_spec(self, spec: InputSpec) -> None:
        self.inputs[spec.topic] = spec
        self._by_topic[spec.topic] = {}
        self._lost[spec.topic] = set()
        self.latest[spec.topic] = None

    def add_lost(self, topic: str, stamp_ns: int) -> None:
        """Mark the sample of ``stamp_ns`` as arrived but unusable (dropped or rejected)."""
        lost = self._lost[topic]
        if stamp_ns in self._by_topic[topic]:
            return  # a valid sample of this stamp is already here: it stays
        lost.add(stamp_ns)
        if len(lost) > self.keep:
            lost.discard(min(lost))

    def release(self, t_ns: int) -> None:
        """Forget what instants after t no longer need: per topic, every sample older than the
        one t needs except the newest valid one (it stands in for a lost sample), and the lost
        marks before it. Called by the stage after it has computed t."""
        for topic in self.inputs:
            want = self.needed_stamp(topic, t_ns)
            store = self._by_topic[topic]
            older = [s for s in store if s < want]
            if older:
                hold = want if want in store else max(older)
                for s in older:
                    if s != hold:
                        del store[s]
            lost = self._lost[topic]
            if lost:
                self._lost[topic] = {s for s in lost if s >= want}

    def lost_at(self, t_ns: int) -> list[str]:
        """Inputs whose sample for t arrived but is unusable (dropped or rejected): t is computed
        with an older one."""
        return [topic for topic in self.inputs
                if (want := self.needed_stamp(topic, t_ns)) in self._lost[topic] and want not in self._by_topic[topic]]

    def latest_valid_stamp(self, topic: str) -> int | None:
        """Stamp (ns) of the newest valid sample of ``topic`` received, None before the first."""
        latest = self.latest[topic]
        return None if latest is None else latest[0]

    def add(self, topic: str, stamp_ns: int, value: object) -> bool:
        """Store a received value; returns False for a duplicate stamp (already stored)."""
        store = self._by_topic[topic]
        if stamp_ns in store:
            return False
        store[stamp_ns] = value
        if len(store) > self.keep:
            del store[min(store)]
        if self.latest[topic] is None or stamp_ns >= self.latest[topic][0]:
            self.latest[topic] = (stamp_ns, value)
        return True

    def needed_stamp(self, topic: str, t_ns: int) -> int:
        """Stamp of the sample of ``topic`` that instant t uses (negative: none exists yet)."""
        spec = self.inputs[topic]
        return latest_sample(t_ns, spec.producer_period_ns) - spec.lag_samples * spec.producer_period_ns

    def needed(self, topic: str, t_ns: int) -> bool:
        """Whether instant t uses a sample of ``topic`` at all (False only for a lagged input
        before its producer's first sample)."""
        return self.needed_stamp(topic, t_ns) >= 0

    def missing(self, t_ns: int) -> list[str]:
        """Required inputs whose sample for t has not arrived."""
        return [
            topic for topic, spec in self.inputs.items()
            if spec.required and self.needed(topic, t_ns)
            and self.needed_stamp(topic, t_ns) not in self._by_topic[topic]
            and self.needed_stamp(topic, t_ns) not in self._lost[topic]
        ]

    def ready(self, t_ns: int) -> bool:
        return not self.missing(t_ns)

    def get(self, topic: str, t_ns: int):
        """The input for t: the exact latest sample if present (and valid), else the newest valid
        one not after t (None if there is none)."""
        store = self._by_topic[topic]
        want = self.needed_stamp(topic, t_ns)
        if want < 0:
            return None
        if want in store:
            return store[want]
        older = [s for s in store if s <= want]
        return store[max(older)] if older else None
