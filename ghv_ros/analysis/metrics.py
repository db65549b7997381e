"""Metrics of a run: tracking and estimation ISE, constraint exceedance, unstart events, actuator
saturation, and the timing of the graph (rates, jitter, latency, completeness).

``run_metrics(run)`` computes all of them for a run, recorded (``load.load_run``) or in process
(``load.run_from_sim``): one metric code for the graph and ``ghv sim``. All angles in the inputs
are rad; metrics that a person reads are reported in degrees where the name says ``_deg`` (ISE in deg²·s, as the dissertation's tables).
"""

from __future__ import annotations

import math

import numpy as np

DEG = 180.0 / math.pi

#: The topics and fields ``run_metrics`` reads (``load.load_run(fields=...)`` of ``ghv analyze``
#: keeps only these and the figures'; every topic's stamps are always kept).
FIELDS: dict[str, tuple[str, ...]] = {
    "/truth/state": ("alpha", "beta", "phi", "theta", "psi", "p", "q", "r"),
    "/reference/command": ("alpha", "beta", "phi", "theta", "psi", "p", "q", "r"),
    "/estimate/state": ("alpha", "beta"),
    "/inlet/status": ("unstarted",),
    "/truth/actuators": ("position_limited", "rate_limited"),
}


def ise(t: np.ndarray, e: np.ndarray) -> float:
    """Integrated square error ∫ e² dt over the samples (4.138), trapezoidal rule. Units: [e]²·s."""
    t = np.asarray(t, dtype=float)
    e = np.asarray(e, dtype=float)
    if t.shape != e.shape or t.ndim != 1:
        raise ValueError(f"t and e must be 1-D of the same length, got {t.shape} and {e.shape}")
    if len(t) < 2:
        return 0.0
    return float(np.trapezoid(e * e, t))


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
    t = np.asarray(t, dtype=float)
    f = np.asarray(flag, dtype=bool)
    if len(t) < 2:
        return 0.0
    dt = np.diff(t)
    return float(np.sum(dt[f[:-1]]))


def timing(t_stamp: np.ndarray, expected_period_s: float | None = None) -> dict[str, float]:
    """Achieved rate (Hz), period jitter (std of the stamp differences, s) and, given the stage's
    period, how many of its instants between the first and the last sample are missing."""
    t = np.asarray(t_stamp, dtype=float)
    out = {"samples": float(len(t))}
    if len(t) < 2:
        return out
    d = np.diff(t)
    out["rate_hz"] = float((len(t) - 1) / (t[-1] - t[0])) if t[-1] > t[0] else math.nan
    out["period_jitter_s"] = float(np.std(d))
    if expected_period_s:
        expected = int(round((t[-1] - t[0]) / expected_period_s)) + 1
        out["expected_samples"] = float(expected)
        out["missing_samples"] = float(expected - len(np.unique(np.round(t / expected_period_s))))
    return out


def latency(t_stamp: np.ndarray, t_log: np.ndarray) -> dict[str, float]:
    """Receive time at the recorder minus the sample's stamp, s (on the same clock)."""
    lat = np.asarray(t_log, dtype=float) - np.asarray(t_stamp, dtype=float)
    if lat.size == 0:
        return {}
    return {"latency_mean_s": float(np.mean(lat)), "latency_max_s": float(np.max(lat))}


def run_metrics(run) -> dict[str, float]:
    """The metrics of a run (``ghv analyze``'s metrics.json): α, β extremes and the exceedance of
    the E2-E4 figure limits (deg), ISE of every commanded channel's tracking error (4.138, deg²·s),
    ISE and peak of the α̂, β̂ estimation errors, unstart events and the longest time to restart
    (s), time with any surface at its position / rate limit (s).

    ``run``: a recorded run (``load.load_run``) or the in-process runner's arrays in the same
    form (``load.run_from_sim``); a topic without samples, or a reference field not present,
    is left out."""
    m: dict[str, float] = {}
    if run.has("truth/state"):
        s = run["truth/state"]
        m["duration_s"] = float(s.t[-1] - s.t[0]) if len(s) else 0.0
        m["alpha_max_deg"] = float(np.max(s["alpha"]) * DEG)
        m["alpha_min_deg"] = float(np.min(s["alpha"]) * DEG)
        m["beta_max_abs_deg"] = float(np.max(np.abs(s["beta"])) * DEG)
        # Constraint set of E2-E4 with the dissertation's figure limits ([-4.5, 13.5], ±4.5 deg).
        m["alpha_exceedance_deg"] = exceedance(s["alpha"] * DEG, -4.5, 13.5)
        m["beta_exceedance_deg"] = exceedance(s["beta"] * DEG, -4.5, 4.5)
        ref = run["reference/command"] if run.has("reference/command") else None
        if ref is not None:
            for f in ("alpha", "beta", "phi", "theta", "psi", "p", "q", "r"):
                if f not in ref.fields:
                    continue
                cmd = np.asarray(ref[f], dtype=float)
                if np.any(np.isfinite(cmd)) and np.any(cmd != 0):
                    y = np.interp(ref.t, s.t, s[f])
                    m[f"ise_{f}_deg2s"] = ise(ref.t, (y - np.nan_to_num(cmd)) * DEG)
    if run.has("estimate/state") and run.has("truth/state"):
        e, s = run["estimate/state"], run["truth/state"]
        for f in ("alpha", "beta"):
            err = (np.asarray(e[f]) - np.interp(e.t, s.t, s[f])) * DEG
            m[f"ise_{f}_estimate_deg2s"] = ise(e.t, err)
            m[f"{f}_estimate_error_max_deg"] = float(np.max(np.abs(err))) if len(err) else 0.0
    if run.has("inlet/status"):
        i = run["inlet/status"]
        ev = events(i.t, i["unstarted"])
        m["unstart_events"] = float(len(ev))
        restarts = [b - a for a, b in ev if b is not None]
        if restarts:
            m["time_to_restart_s"] = float(max(restarts))
    if run.has("truth/actuators"):
        a = run["truth/actuators"]
        pl = np.asarray(a["position_limited"], dtype=bool)
        rl = np.asarray(a["rate_limited"], dtype=bool)
        if pl.ndim == 2:
            m["time_position_saturated_s"] = time_true(a.t, pl.any(axis=1))
            m["time_rate_saturated_s"] = time_true(a.t, rl.any(axis=1))
    return m
