"""Metrics of a run: tracking and estimation ISE, constraint exceedance, unstart events, actuator
saturation, and the timing of the graph (rates, jitter, latency, completeness).

All angles in the inputs are rad; metrics that a person reads are reported in degrees where the
name says ``_deg`` (ISE in deg²·s, as the dissertation's tables).
"""

from __future__ import annotations

import math

import numpy as np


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
