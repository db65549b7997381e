"""Metrics of a run: tracking and estimation ISE, constraint exceedance, unstart events, actuator
saturation, and the timing of the graph (rates, jitter, latency, completeness).

Every metric is an accumulator fed a topic's samples chunk by chunk (``RunMetrics``,
``Timing``), so that ``ghv analyze`` computes them in one pass over a file in bounded memory
(``analysis.stream``) and a run in memory (``load.load_run``, ``load.run_from_sim``) goes
through the same code in one chunk (``run_metrics``). The results do not depend on the
chunking: extremes are exact, sums are exact sums rounded once (``exact_sum.ExactSum``), the
trapezoid terms are formed from consecutive samples across chunk boundaries and the truth is
interpolated at the reference's and the estimate's stamps as ``np.interp`` does
(``stream_interp.StreamInterp``). So the streaming analysis of a recorded run and the metrics
of the in-process arrays are equal (==) when the samples are.

All angles in the inputs are rad; metrics that a person reads are reported in degrees where
the name says ``_deg`` (ISE in deg²·s, as the dissertation's tables).
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from ghv_ros.analysis.exact_sum import ExactSum
from ghv_ros.analysis.stream_interp import StreamInterp

DEG = 180.0 / math.pi

#: The topics and fields ``run_metrics`` reads (``ghv analyze`` decodes only these and the
#: figures'; every topic's stamps are always read, for the timing table).
FIELDS: dict[str, tuple[str, ...]] = {
    "/truth/state": ("alpha", "beta", "phi", "theta", "psi", "p", "q", "r"),
    "/reference/command": ("alpha", "beta", "phi", "theta", "psi", "p", "q", "r"),
    "/estimate/state": ("alpha", "beta"),
    "/inlet/status": ("unstarted",),
    "/truth/actuators": ("position_limited", "rate_limited"),
}
#: channels whose tracking error is integrated, and the estimated ones
TRACKED = FIELDS["/reference/command"]
ESTIMATED = FIELDS["/estimate/state"]
#: the E2-E4 figure limits, deg (constraint set [-4.5, 13.5] for α, ±4.5 for β)
ALPHA_LIMITS_DEG = (-4.5, 13.5)
BETA_LIMITS_DEG = (-4.5, 4.5)


def _fold(old, new, ufunc):
    """Running extreme (np.maximum / np.minimum: a NaN stays, as in np.max of the whole)."""
    return new if old is None else ufunc(old, new)


# ------------------------------------------------------------------------ streaming pieces


class Trapezoid:
    """∫ y dt by the trapezoidal rule, samples fed in chunks: each term (t_k - t_k-1)·(y_k +
    y_k-1)/2 as ``np.trapezoid`` forms it (the last sample of a chunk carried to the next),
    summed exactly."""

    __slots__ = ("_sum", "_t", "_y")

    def __init__(self) -> None:
        self._sum = ExactSum()
        self._t: float | None = None
        self._y: float | None = None

    def add(self, t, y) -> None:
        t = np.asarray(t, dtype=float)
        y = np.asarray(y, dtype=float)
        if t.size == 0:
            return
        if self._t is not None:
            t, y = np.concatenate([[self._t], t]), np.concatenate([[self._y], y])
        if t.size >= 2:
            self._sum.add(np.diff(t) * (y[1:] + y[:-1]) / 2.0)
        self._t, self._y = float(t[-1]), float(y[-1])

    def value(self) -> float:
        return self._sum.value()


class TimeTrue:
    """Time (s) a sampled boolean is true, each sample holding until the next, fed in chunks."""

    __slots__ = ("_sum", "_t", "_f")

    def __init__(self) -> None:
        self._sum = ExactSum()
        self._t: float | None = None
        self._f = False

    def add(self, t, flag) -> None:
        t = np.asarray(t, dtype=float)
        f = np.asarray(flag, dtype=bool)
        if t.size == 0:
            return
        if self._t is not None:
            t, f = np.concatenate([[self._t], t]), np.concatenate([[self._f], f])
        self._sum.add(np.diff(t)[f[:-1]])
        self._t, self._f = float(t[-1]), bool(f[-1])

    def value(self) -> float:
        return self._sum.value()


class Events:
    """Intervals where a sampled boolean is true, fed in chunks: their number and the longest
    completed one (start: the first true sample; end: the first false one after it)."""

    __slots__ = ("count", "longest", "_start", "_f")

    def __init__(self) -> None:
        self.count = 0
        self.longest: float | None = None  # longest completed interval, s
        self._start: float | None = None
        self._f = False

    def add(self, t, flag) -> None:
        t = np.asarray(t, dtype=float)
        f = np.asarray(flag, dtype=bool)
        if t.size == 0:
            return
        prev = np.concatenate([[self._f], f[:-1]])
        for i in np.flatnonzero(f != prev):  # only the switching samples
            if f[i]:
                self._start = t[i]
                self.count += 1
            else:
                d = t[i] - self._start
                if self.longest is None or d > self.longest:  # as max() of the list
                    self.longest = d
                self._start = None
        self._f = bool(f[-1])

    def intervals_open(self) -> bool:
        return self._start is not None


class Timing:
    """Achieved rate (Hz), period jitter (std of the stamp differences, s), missing instants of
    the stage period and the recorder latency (receive time - stamp, s) of one topic, fed in
    chunks. The jitter is formed from exact sums of the differences less the first one (no
    cancellation: the differences vary in their last bits); the distinct instants round(t/P) are
    counted with a window of the ``window`` latest, exact when samples are less late than that."""

    def __init__(self, expected_period_s: float | None = None, window: int = 4096) -> None:
        self.period = expected_period_s or None
        self.window = window
        self.n = 0
        self.first: float | None = None
        self.last: float | None = None
        self._d0: float | None = None
        self._su, self._suu = ExactSum(), ExactSum()
        self._instants = 0
        self._recent = np.empty(0)
        self._lat_n = 0
        self._lat_sum = ExactSum()
        self._lat_max = None

    def add(self, t, log_t=None) -> None:
        t = np.asarray(t, dtype=float)
        if t.size == 0:
            return
        d = np.diff(t if self.last is None else np.concatenate([[self.last], t]))
        if d.size:
            if self._d0 is None:
                self._d0 = float(d[0])
            u = d - self._d0
            self._su.add(u)
            self._suu.add(u * u)
        if self.first is None:
            self.first = float(t[0])
        self.last = float(t[-1])
        self.n += t.size
        if self.period:
            self._count_instants(np.unique(np.round(t / self.period)))
        if log_t is not None:
            lat = np.asarray(log_t, dtype=float) - t
            self._lat_n += lat.size
            self._lat_sum.add(lat)
            self._lat_max = _fold(self._lat_max, np.max(lat), np.maximum)

    def _count_instants(self, k: np.ndarray) -> None:
        # An instant older than the window is counted as not seen before.
        self._instants += int(np.count_nonzero(~np.isin(k, self._recent)))
        self._recent = np.union1d(self._recent, k)[-self.window:]

    def timing(self) -> dict[str, float]:
        out = {"samples": float(self.n)}
        if self.n < 2:
            return out
        span = self.last - self.first
        out["rate_hz"] = float((self.n - 1) / span) if self.last > self.first else math.nan
        nd = self.n - 1
        su, suu = self._su.exact(), self._suu.exact()
        if isinstance(su, float) or isinstance(suu, float):
            out["period_jitter_s"] = math.nan
        else:
            out["period_jitter_s"] = math.sqrt(max(float((nd * suu - su * su) / (nd * nd)), 0.0))
        if self.period:
            expected = int(round(span / self.period)) + 1
            out["expected_samples"] = float(expected)
            out["missing_samples"] = float(expected - self._instants)
        return out

    def latency(self) -> dict[str, float]:
        if self._lat_n == 0:
            return {}
        return {"latency_mean_s": self._lat_sum.value() / self._lat_n, "latency_max_s": float(self._lat_max)}


# ------------------------------------------------------------------------ array forms


def ise(t: np.ndarray, e: np.ndarray) -> float:
    """Integrated square error (4.138), ∫ e² dt from the first sample to the last.

    Quadrature: the trapezoidal rule on the sample instants, Σ (t_k − t_k−1)·(e_k² + e_k−1²)/2
    over k = 1 … N−1, summed exactly (``Trapezoid``). This is the package's one ISE: ``ghv
    analyze`` and ``ghv sim`` (through ``RunMetrics``), the in-process loops and the Monte Carlo
    tables all compute it here. t: (N,) s; e: (N,) any unit; returns [e]²·s."""
    t = np.asarray(t, dtype=float)
    e = np.asarray(e, dtype=float)
    if t.shape != e.shape or t.ndim != 1:
        raise ValueError(f"t and e must be 1-D of the same length, got {t.shape} and {e.shape}")
    acc = Trapezoid()
    acc.add(t, e * e)
    return acc.value()


def reference_model_output(t, t_samples, y_star, r, bandwidth_rad_s: float) -> np.ndarray:
    """The chapter-7 reference-model output ym at the instants ``t``, between the law's samples.

    The laws of E10/E11 track ym of dym/dt = −λ ym + λ r with the command r_n held over each
    sample [t_n, t_n+1); at t_n, ym = y*_n, the law's desired output. Between samples ym is the
    exact solution ym(t) = r_n + e^(−λ (t − t_n)) (y*_n − r_n); after the last sample it goes on
    from it.

    Parameters
    ----------
    t : (N,) array, s
        Where ym is wanted, each ≥ t_samples[0].
    t_samples : (n,) array, s
        The law's sample instants, increasing.
    y_star, r : (n, k) arrays
        y*_n and r_n at those instants (rad/s for body rates).
    bandwidth_rad_s : float
        λ, 1/s (> 0).

    Returns
    -------
    (N, k) array, the unit of y_star.
    """
    t = np.asarray(t, dtype=float)
    ts = np.asarray(t_samples, dtype=float)
    ys, rs = np.atleast_2d(np.asarray(y_star, dtype=float)), np.atleast_2d(np.asarray(r, dtype=float))
    if ts.ndim != 1 or ts.size == 0 or ys.shape != (ts.size, rs.shape[1]) or rs.shape[0] != ts.size:
        raise ValueError(f"t_samples (n,), y_star and r (n, k) must agree, got {ts.shape}, {ys.shape}, {rs.shape}")
    if not bandwidth_rad_s > 0.0:
        raise ValueError(f"bandwidth_rad_s must be > 0, got {bandwidth_rad_s!r}")
    if t.size and t.min() < ts[0]:
        raise ValueError(f"t starts at {t.min()} s, before the first sample {ts[0]} s")
    n = np.searchsorted(ts, t, side="right") - 1
    decay = np.exp(-bandwidth_rad_s * (t - ts[n]))[:, None]
    return rs[n] + decay * (ys[n] - rs[n])


def rate_tracking_error(streams: Mapping, bandwidth_rad_s: float) -> tuple[np.ndarray, np.ndarray]:
    """The body-rate tracking error y − ym of a chapter-7 run in process (``ghv sim``'s
    ``SimResult.streams``): the truth's p, q, r at its outputs against
    :func:`reference_model_output` of the velocity stage's samples (``control/velocity_diagnostics``
    ``y_star``, ``r``). Returns (t (N,) s, e (N, 3) rad/s)."""
    from ghv_ros.models.ghv.state import BODY_RATES

    truth, diag = streams["truth/state"], streams["control/velocity_diagnostics"]
    t = np.asarray(truth["t"], dtype=float)
    ym = reference_model_output(t, diag["t"], diag["y_star"], diag["r"], bandwidth_rad_s)
    return t, np.asarray(truth["x"], dtype=float)[:, BODY_RATES] - ym


def rate_tracking_stable(t, e, peak_limit_rad_s: float = 5.0 * math.pi / 180.0,
                         settle_rms_limit_rad_s: float = 0.5 * math.pi / 180.0, settle_from_s: float = 8.0) -> bool:
    """Section 7.6's stability criterion of a sample-time sweep as this project reads it: the
    peak |e| below ``peak_limit_rad_s`` on every axis (E11: below the 5 deg/s roll command) and
    the RMS of e from ``settle_from_s`` (s; E11: one second after the last command change) below
    ``settle_rms_limit_rad_s``: no sustained oscillation. t (N,) s, e (N, k) rad/s from
    :func:`rate_tracking_error` of a run that did not diverge."""
    t, e = np.asarray(t, dtype=float), np.asarray(e, dtype=float)
    late = t >= settle_from_s
    if not late.any():
        raise ValueError(f"the run ends at {t[-1] if t.size else 0.0} s, before settle_from_s = {settle_from_s} s")
    return bool(np.all(np.max(np.abs(e), axis=0) < peak_limit_rad_s)
                and np.all(np.sqrt(np.mean(e[late] ** 2, axis=0)) < settle_rms_limit_rad_s))


def exceedance(y: np.ndarray, low: float, high: float) -> float:
    """Largest distance by which y leaves [low, high] (0 when it never does), units of y."""
    y = np.asarray(y, dtype=float)
    return float(max(0.0, np.max(y - high, initial=0.0), np.max(low - y, initial=0.0)))


def events(t: np.ndarray, flag: np.ndarray) -> list[tuple[float, float | None]]:
    """(start, end) of each interval where flag is true; end is None if still true at the end."""
    t = np.asarray(t, dtype=float)
    f = np.asarray(flag, dtype=bool)
    out: list[tuple[float, float | None]] = []
    start = None
    for ti, fi in zip(t, f):
        if fi and start is None:
            start = ti
        elif not fi and start is not None:
            out.append((start, ti))
            start = None
    if start is not None:
        out.append((start, None))
    return out


def time_true(t: np.ndarray, flag: np.ndarray) -> float:
    """Total time (s) a sampled boolean is true (each sample holds until the next)."""
    acc = TimeTrue()
    acc.add(t, flag)
    return acc.value()


def timing(t_stamp: np.ndarray, expected_period_s: float | None = None) -> dict[str, float]:
    """Achieved rate (Hz), period jitter (std of the stamp differences, s) and, given the stage's
    period, how many of its instants between the first and the last sample are missing."""
    acc = Timing(expected_period_s)
    acc.add(t_stamp)
    return acc.timing()


def latency(t_stamp: np.ndarray, t_log: np.ndarray) -> dict[str, float]:
    """Receive time at the recorder minus the sample's stamp, s (on the same clock)."""
    acc = Timing()
    acc.add(t_stamp, t_log)
    return acc.latency()


# ------------------------------------------------------------------------ the run's metrics


class RunMetrics:
    """``run_metrics`` of topic chunks fed in any order and any cut (``feed(topic, data)``,
    ``data`` a ``load.TopicData`` of some consecutive samples of that topic), then ``result()``.

    ``topics``: when known, the number of samples of each topic (a mapping; a file's summary
    gives it), or the topics that have samples: the truth is buffered for the reference /
    estimate comparison only when both will come, and once every truth sample has come the
    queries are answered as they arrive (none wait for the end)."""

    def __init__(self, topics=None) -> None:
        present = None if topics is None else {
            "/" + t.lstrip("/") for t in topics if not isinstance(topics, Mapping) or topics[t] > 0}
        self._expected = ({"/" + t.lstrip("/"): int(c) for t, c in topics.items()}
                          if isinstance(topics, Mapping) else {})
        self._n: dict[str, int] = {}
        self._t_first = self._t_last = None
        self._ext: dict[str, object] = {}  # alpha max, alpha min, |beta| max, exceedance maxima
        self._truth_missing: set[str] = set()
        self._ref_fields: tuple[str, ...] | None = None
        self._ref_finite = dict.fromkeys(TRACKED, False)
        self._ref_nonzero = dict.fromkeys(TRACKED, False)
        self._ise_ref = {f: Trapezoid() for f in TRACKED}
        self._ise_est = {f: Trapezoid() for f in ESTIMATED}
        self._est_err_max = dict.fromkeys(ESTIMATED)
        self._ref = self._est = None
        truth = present is None or "/truth/state" in present
        if truth and (present is None or "/reference/command" in present):
            self._ref = StreamInterp("truth/state at the reference/command stamps", len(TRACKED), len(TRACKED),
                                     self._ref_answer)
        if truth and (present is None or "/estimate/state" in present):
            self._est = StreamInterp("truth/state at the estimate/state stamps", len(ESTIMATED),
                                     len(ESTIMATED), self._est_answer)
        self._unstart = Events()
        self._saturation = {"position_limited": TimeTrue(), "rate_limited": TimeTrue()}
        self._saturation_ok = True
        self._surfaces: int | None = None
        self._done = False

    # feeding

    def feed(self, topic: str, data) -> None:
        n = len(data.t)
        if n == 0:
            return
        key = "/" + topic.lstrip("/")
        self._n[key] = self._n.get(key, 0) + n
        handler = {"/truth/state": self._truth, "/reference/command": self._reference,
                   "/estimate/state": self._estimate, "/inlet/status": self._inlet,
                   "/truth/actuators": self._actuators}.get(key)
        if handler is not None:
            handler(data)

    def _truth(self, s) -> None:
        if self._t_first is None:
            self._t_first = s.t[0]
        self._t_last = s.t[-1]
        a, b = np.asarray(s["alpha"], dtype=float), np.asarray(s["beta"], dtype=float)
        e = self._ext
        e["alpha_max"] = _fold(e.get("alpha_max"), np.max(a), np.maximum)
        e["alpha_min"] = _fold(e.get("alpha_min"), np.min(a), np.minimum)
        e["beta_abs_max"] = _fold(e.get("beta_abs_max"), np.max(np.abs(b)), np.maximum)
        for name, y, (low, high) in (("alpha", a * DEG, ALPHA_LIMITS_DEG), ("beta", b * DEG, BETA_LIMITS_DEG)):
            e[name + "_above"] = _fold(e.get(name + "_above"), np.max(y - high, initial=0.0), np.maximum)
            e[name + "_below"] = _fold(e.get(name + "_below"), np.max(low - y, initial=0.0), np.maximum)
        if self._ref is not None:
            cols = []
            for f in TRACKED:
                if f in s.fields:
                    cols.append(np.asarray(s[f], dtype=float))
                else:  # needed only if the reference commands f (checked in result)
                    self._truth_missing.add(f)
                    cols.append(np.full(len(s.t), np.nan))
            self._ref.add_source(s.t, np.column_stack(cols))
        if self._est is not None:
            self._est.add_source(s.t, np.column_stack([a, b]))
        if self._n["/truth/state"] == self._expected.get("/truth/state"):
            for interp in (self._ref, self._est):
                if interp is not None:
                    interp.end_source()

    def _reference(self, r) -> None:
        if self._ref_fields is None:
            self._ref_fields = tuple(f for f in TRACKED if f in r.fields)
        cols = []
        for f in TRACKED:
            if f in self._ref_fields:
                cmd = np.asarray(r[f], dtype=float)
                self._ref_finite[f] |= bool(np.any(np.isfinite(cmd)))
                self._ref_nonzero[f] |= bool(np.any(cmd != 0))
                cols.append(cmd)
            else:
                cols.append(np.full(len(r.t), np.nan))
        if self._ref is not None:
            self._ref.add_query(r.t, np.column_stack(cols))

    def _ref_answer(self, x, y, cmd) -> None:
        for j, f in enumerate(TRACKED):
            e = (y[:, j] - np.nan_to_num(cmd[:, j])) * DEG
            self._ise_ref[f].add(x, e * e)

    def _estimate(self, est) -> None:
        if self._est is not None:
            self._est.add_query(est.t, np.column_stack([np.asarray(est[f], dtype=float) for f in ESTIMATED]))

    def _est_answer(self, x, y, est) -> None:
        for j, f in enumerate(ESTIMATED):
            err = (est[:, j] - y[:, j]) * DEG
            self._ise_est[f].add(x, err * err)
            self._est_err_max[f] = _fold(self._est_err_max[f], np.max(np.abs(err)), np.maximum)

    def _inlet(self, i) -> None:
        self._unstart.add(i.t, i["unstarted"])

    def _actuators(self, a) -> None:
        flags = {}
        for name in self._saturation:
            limited = np.asarray(a[name], dtype=bool)
            if limited.ndim != 2 or (self._surfaces is not None and limited.shape[1] != self._surfaces):
                self._saturation_ok = False  # one flag per surface, the same surfaces throughout
                return
            flags[name] = limited
        self._surfaces = flags["position_limited"].shape[1]
        for name, limited in flags.items():
            self._saturation[name].add(a.t, limited.any(axis=1))

    # the result

    def _finish(self) -> None:
        if not self._done:
            for interp in (self._ref, self._est):
                if interp is not None:
                    interp.finish()
            self._done = True

    def result(self) -> dict[str, float]:
        """The metrics of everything fed (see ``run_metrics``)."""
        self._finish()
        m: dict[str, float] = {}
        n = self._n
        if n.get("/truth/state"):
            e = self._ext
            m["duration_s"] = float(self._t_last - self._t_first)
            m["alpha_max_deg"] = float(e["alpha_max"] * DEG)
            m["alpha_min_deg"] = float(e["alpha_min"] * DEG)
            m["beta_max_abs_deg"] = float(e["beta_abs_max"] * DEG)
            m["alpha_exceedance_deg"] = float(max(0.0, e["alpha_above"], e["alpha_below"]))
            m["beta_exceedance_deg"] = float(max(0.0, e["beta_above"], e["beta_below"]))
            if n.get("/reference/command") and self._ref is not None:
                for f in self._ref_fields:
                    if self._ref_finite[f] and self._ref_nonzero[f]:
                        if f in self._truth_missing:
                            raise KeyError(f"truth/state has no field {f!r}, needed for the ISE of the {f} command")
                        m[f"ise_{f}_deg2s"] = self._ise_ref[f].value()
        if n.get("/estimate/state") and n.get("/truth/state") and self._est is not None:
            for f in ESTIMATED:
                m[f"ise_{f}_estimate_deg2s"] = self._ise_est[f].value()
                m[f"{f}_estimate_error_max_deg"] = float(self._est_err_max[f])
        if n.get("/inlet/status"):
            m["unstart_events"] = float(self._unstart.count)
            if self._unstart.longest is not None:
                m["time_to_restart_s"] = float(self._unstart.longest)
        if n.get("/truth/actuators") and self._saturation_ok:
            m["time_position_saturated_s"] = self._saturation["position_limited"].value()
            m["time_rate_saturated_s"] = self._saturation["rate_limited"].value()
        return m


def run_metrics(run) -> dict[str, float]:
    """The metrics of a run (``ghv analyze``'s metrics.json): α, β extremes and the exceedance of
    the E2-E4 figure limits (deg), ISE of every commanded channel's tracking error (4.138, deg²·s),
    ISE and peak of the α̂, β̂ estimation errors, unstart events and the longest time to restart
    (s), time with any surface at its position / rate limit (s).

    ``run``: a recorded run (``load.load_run``) or the in-process runner's arrays in the same
    form (``load.run_from_sim``); a topic without samples, or a reference field not present,
    is left out. Each topic goes through ``RunMetrics`` in one chunk: the same numbers (==) as
    the streaming analysis of the file (``analysis.stream``)."""
    acc = RunMetrics({t: len(d) for t, d in run.topics.items()})
    for topic, data in run.topics.items():
        acc.feed(topic, data)
    return acc.result()
