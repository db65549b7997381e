"""Watching a stage's input streams for rate and latency (ROS-free), and its timer's jitter.

Issue 10: "the rates and latencies of the graph are watched" in the same way as stale data.
A stage (``nodes/stage.py``) tells ``RateWatch`` of every *valid* sample it admits (one that
passed its input gate, ``runtime/input_gate.py``; a dropped or rejected sample is not a
usable sample, so it does not count) and checks the watch at each of its timer callbacks.

Per input stream, over a sliding window of ``window_ns`` of the node's clock (simulated time,
``use_sim_time``):

* **achieved rate** = number of valid samples (distinct stamps) that arrived within the window,
  divided by the window, Hz; compared with the producer's set rate 1/P_producer
  (``schedule.InputSpec.producer_period_ns``). The stream is **slow** when the achieved rate is
  below ``min_rate_fraction`` of the set rate; it recovers when it is back at or above the middle
  between that fraction and 1 (hysteresis: with the default 0.9, at 0.95), so a rate hovering at
  the threshold is one episode, not many. A stream is judged only once a full window has passed
  since its first sample (start-up is not a rate problem).
* **latency** of a sample = the node's clock when it arrives minus the sample's own stamp,
  simulated s; at rate factor 1 that is the transport and compute delay of everything upstream
  (the stamp is the instant of the plant sample it derives from). The node's clock is the last
  /clock it received, so latency is quantised to the /clock period (10 ms at 100 Hz): a sample
  arriving before the /clock of the next instant reads 0. A sample arriving before the /clock of
  its own instant would read negative; it counts as 0. The stream is **late** when more than
  ``max_late_fraction`` of the window's samples were older than ``max_latency_ns`` on arrival
  (the window's 90th percentile above the limit, with the default 0.1); it recovers when at most
  half that fraction are.

Each onset of a slow or late condition is an *episode* (counted per stream and kind, onsets
kept); ``check`` returns the onsets and recoveries since the last call so that the node can log
them once each. What the graph does about it is only this report (log, diagnostics, end-of-run
summary): the safe action (hold the last command, freeze adaptation) is triggered by the stale
timeout (``StaleMonitor``), which a stream that stops reaches anyway.

Realtime mode only. In lockstep a stage's rate is the machine's speed and nothing is late by
construction (each instant waits for its inputs), so the stage does not create a watch there.

``IntervalStats``: the wall-clock intervals between consecutive timer callbacks of a stage
(histogram of 10 µs bins up to 1 s, fixed memory whatever the run's length) and their jitter,
|interval − median interval|, as p50/p99/max: the timer's own regularity, measured by the node.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field

import numpy as np

NS_PER_S = 1_000_000_000


@dataclass(frozen=True)
class WatchConfig:
    """Thresholds of the watch (the node parameters ``watch.*``)."""

    window_ns: int = 2 * NS_PER_S          # watch.window_s: sliding window, simulated time
    min_rate_fraction: float = 0.9         # watch.min_rate_fraction: slow below this x set rate
    max_latency_ns: int = 50_000_000       # watch.max_latency_s: a sample older than this is late
    max_late_fraction: float = 0.1         # watch.max_late_fraction: stream late above this share

    def __post_init__(self) -> None:
        if not (self.window_ns > 0):
            raise ValueError(f"watch.window_s must be > 0 s, got {self.window_ns * 1e-9!r}")
        if not (0.0 < self.min_rate_fraction <= 1.0):
            raise ValueError(f"watch.min_rate_fraction must be in (0, 1], got {self.min_rate_fraction!r}")
        if not (self.max_latency_ns > 0):
            raise ValueError(f"watch.max_latency_s must be > 0 s, got {self.max_latency_ns * 1e-9!r}")
        if not (0.0 <= self.max_late_fraction < 1.0):
            raise ValueError(f"watch.max_late_fraction must be in [0, 1), got {self.max_late_fraction!r}")


@dataclass
class StreamState:
    """One watched input: its set period and what arrived within the window."""

    topic: str
    period_ns: int
    first_ns: int | None = None
    arrivals: deque = field(default_factory=deque)   # (arrival_ns, latency_ns, late)
    latency_sum_ns: int = 0
    late_count: int = 0
    slow: bool = False
    late: bool = False
    rate_onsets: list = field(default_factory=list)     # (t_ns, achieved Hz)
    latency_onsets: list = field(default_factory=list)  # (t_ns, late fraction, mean latency s)
    min_rate_hz: float = math.inf
    max_latency_ns: int = 0

    @property
    def set_rate_hz(self) -> float:
        return NS_PER_S / self.period_ns


@dataclass(frozen=True)
class WatchEvent:
    """An onset or a recovery, for the node's log."""

    topic: str
    kind: str            # "slow", "rate ok", "late", "latency ok"
    t_ns: int
    rate_hz: float
    set_rate_hz: float
    late_fraction: float
    mean_latency_s: float

    def describe(self, cfg: WatchConfig) -> str:
        t = f"t = {self.t_ns * 1e-9:.3f} s"
        rate = (f"achieved {self.rate_hz:.1f} Hz of its set {self.set_rate_hz:g} Hz "
                f"({100 * self.rate_hz / self.set_rate_hz:.0f} %) over the last {cfg.window_ns * 1e-9:g} s")
        lat = (f"{100 * self.late_fraction:.0f} % of its samples over the last {cfg.window_ns * 1e-9:g} s older "
               f"than watch.max_latency_s = {cfg.max_latency_ns * 1e-9:g} s on arrival "
               f"(mean latency {self.mean_latency_s * 1e3:.0f} ms)")
        if self.kind == "slow":
            return (f"input {self.topic} SLOW at {t}: {rate} < watch.min_rate_fraction = "
                    f"{cfg.min_rate_fraction:g}; reported only (the stale timeout triggers the hold)")
        if self.kind == "rate ok":
            return f"input {self.topic} rate recovered at {t}: {rate}"
        if self.kind == "late":
            return (f"input {self.topic} LATE at {t}: {lat} > watch.max_late_fraction = "
                    f"{cfg.max_late_fraction:g}; reported only (the stale timeout triggers the hold)")
        return f"input {self.topic} latency recovered at {t}: {lat}"


class RateWatch:
    """Rate and latency of a stage's input streams (see the module docstring)."""

    def __init__(self, config: WatchConfig | None = None) -> None:
        self.config = config or WatchConfig()
        self.streams: dict[str, StreamState] = {}

    def add_stream(self, topic: str, period_ns: int) -> None:
        if period_ns <= 0:
            raise ValueError(f"period of {topic} must be > 0 ns, got {period_ns}")
        self.streams[topic] = StreamState(topic, int(period_ns))

    def arrived(self, topic: str, stamp_ns: int, now_ns: int) -> None:
        """A valid sample of ``topic`` stamped ``stamp_ns`` arrived when the node's clock read
        ``now_ns`` (both simulated ns). Call once per distinct stamp."""
        s = self.streams[topic]
        lat = max(0, int(now_ns) - int(stamp_ns))
        late = lat > self.config.max_latency_ns
        s.arrivals.append((int(now_ns), lat, late))
        s.latency_sum_ns += lat
        s.late_count += late
        s.max_latency_ns = max(s.max_latency_ns, lat)
        if s.first_ns is None:
            s.first_ns = int(now_ns)

    def _expire(self, s: StreamState, now_ns: int) -> None:
        start = now_ns - self.config.window_ns
        a = s.arrivals
        while a and a[0][0] <= start:
            _, lat, late = a.popleft()
            s.latency_sum_ns -= lat
            s.late_count -= late

    def judged(self, topic: str, now_ns: int) -> bool:
        """Whether a full window has passed since the stream's first sample."""
        s = self.streams[topic]
        return s.first_ns is not None and now_ns - s.first_ns >= self.config.window_ns

    def rate_hz(self, topic: str, now_ns: int) -> float:
        """Achieved rate over the window ending at ``now_ns``, Hz (NaN before a full window)."""
        s = self.streams[topic]
        self._expire(s, now_ns)
        if not self.judged(topic, now_ns):
            return math.nan
        return len(s.arrivals) * NS_PER_S / self.config.window_ns

    def mean_latency_s(self, topic: str, now_ns: int) -> float:
        """Mean latency of the window's samples, simulated s (NaN before a full window / none)."""
        s = self.streams[topic]
        self._expire(s, now_ns)
        if not self.judged(topic, now_ns) or not s.arrivals:
            return math.nan
        return s.latency_sum_ns / len(s.arrivals) * 1e-9

    def late_fraction(self, topic: str, now_ns: int) -> float:
        s = self.streams[topic]
        self._expire(s, now_ns)
        return s.late_count / len(s.arrivals) if s.arrivals else 0.0

    def check(self, now_ns: int) -> list[WatchEvent]:
        """Update every stream's slow/late state at ``now_ns``; returns the onsets and recoveries."""
        cfg = self.config
        events = []
        for topic, s in self.streams.items():
            if not self.judged(topic, now_ns):
                continue
            rate = self.rate_hz(topic, now_ns)
            frac = self.late_fraction(topic, now_ns)
            mean = self.mean_latency_s(topic, now_ns)
            s.min_rate_hz = min(s.min_rate_hz, rate)
            ratio = rate / s.set_rate_hz

            def event(kind):
                return WatchEvent(topic, kind, int(now_ns), rate, s.set_rate_hz, frac,
                                  0.0 if math.isnan(mean) else mean)

            if not s.slow and ratio < cfg.min_rate_fraction:
                s.slow = True
                s.rate_onsets.append((int(now_ns), rate))
                events.append(event("slow"))
            elif s.slow and ratio >= 0.5 * (1.0 + cfg.min_rate_fraction):
                s.slow = False
                events.append(event("rate ok"))
            if not s.late and frac > cfg.max_late_fraction:
                s.late = True
                s.latency_onsets.append((int(now_ns), frac, mean))
                events.append(event("late"))
            elif s.late and frac <= 0.5 * cfg.max_late_fraction:
                s.late = False
                events.append(event("latency ok"))
        return events

    # -- reporting ------------------------------------------------------------------------
    @property
    def slow_inputs(self) -> list[str]:
        return [t for t, s in self.streams.items() if s.slow]

    @property
    def late_inputs(self) -> list[str]:
        return [t for t, s in self.streams.items() if s.late]

    @property
    def rate_episodes(self) -> int:
        return sum(len(s.rate_onsets) for s in self.streams.values())

    @property
    def latency_episodes(self) -> int:
        return sum(len(s.latency_onsets) for s in self.streams.values())

    def summary(self) -> str:
        """One line for the node's end-of-run report: episodes per stream and kind, with the
        lowest achieved rate and the largest single latency seen."""
        parts = []
        for topic, s in self.streams.items():
            lowest = "n/a (never a full window)" if math.isinf(s.min_rate_hz) else f"{s.min_rate_hz:.1f} Hz"
            part = (f"{topic}: rate episodes {len(s.rate_onsets)}, latency episodes {len(s.latency_onsets)} "
                    f"(lowest rate {lowest} of {s.set_rate_hz:g} Hz, largest latency "
                    f"{s.max_latency_ns * 1e-6:.0f} ms)")
            onsets = sorted([t for t, _ in s.rate_onsets] + [t for t, _, _ in s.latency_onsets])
            if onsets:
                part += " onsets at " + ", ".join(f"{t * 1e-9:.2f} s" for t in onsets[:5]) + \
                        (" ..." if len(onsets) > 5 else "")
            parts.append(part)
        return "; ".join(parts)


class IntervalStats:
    """Wall-clock intervals between consecutive callbacks (ns in, ms out), in fixed memory.

    A histogram of 10 µs bins from 0 to 1 s (100,000 counters, allocated zeroed: only the pages
    of the bins used become resident) plus an overflow count and the exact maximum. ``jitter``
    is |interval − median interval| (the median stands for the nominal period P / rate_factor,
    which a stage on simulated time does not know); its quantiles have 10 µs resolution."""

    BIN_NS = 10_000
    BINS = 100_000

    def __init__(self) -> None:
        self.counts = np.zeros(self.BINS + 1, dtype=np.int64)  # last bin: >= 1 s
        self.n = 0
        self.max_ns = 0
        self.min_ns: int | None = None
        self._last_ns: int | None = None

    def tick(self, wall_ns: int) -> None:
        """A callback at ``wall_ns`` (monotonic clock, ns)."""
        if self._last_ns is not None:
            d = int(wall_ns) - self._last_ns
            self.add(d)
        self._last_ns = int(wall_ns)

    def add(self, interval_ns: int) -> None:
        self.counts[min(max(0, interval_ns) // self.BIN_NS, self.BINS)] += 1
        self.n += 1
        self.max_ns = max(self.max_ns, int(interval_ns))
        self.min_ns = int(interval_ns) if self.min_ns is None else min(self.min_ns, int(interval_ns))

    def _centres_ms(self) -> np.ndarray:
        return (np.arange(self.BINS + 1) + 0.5) * self.BIN_NS * 1e-6

    @staticmethod
    def _quantile(values: np.ndarray, weights: np.ndarray, q: float) -> float:
        order = np.argsort(values, kind="stable")
        c = np.cumsum(weights[order])
        return float(values[order][np.searchsorted(c, q * c[-1])])

    def stats(self) -> dict[str, float]:
        """interval p50 (ms), jitter |interval − median| p50 / p99 / max (ms), count."""
        if self.n == 0:
            return {"intervals": 0}
        used = np.nonzero(self.counts)[0]
        centres = self._centres_ms()[used]
        w = self.counts[used]
        median = self._quantile(centres, w, 0.5)
        dev = np.abs(centres - median)
        return {"intervals": self.n, "interval_p50_ms": median,
                "jitter_p50_ms": self._quantile(dev, w, 0.5), "jitter_p99_ms": self._quantile(dev, w, 0.99),
                "jitter_max_ms": max(abs(self.max_ns * 1e-6 - median), abs(self.min_ns * 1e-6 - median))}

    def summary(self) -> str:
        s = self.stats()
        if not s["intervals"]:
            return "no timer intervals"
        return (f"wall interval p50 {s['interval_p50_ms']:.3f} ms, jitter p50 {s['jitter_p50_ms']:.3f} ms "
                f"p99 {s['jitter_p99_ms']:.3f} ms max {s['jitter_max_ms']:.3f} ms ({s['intervals']} intervals)")
