"""Figures of a run in the manner of the dissertation's: α, β, surfaces and VT; Euler angles and
body rates; adaptive parameters; the α-β plane with the inlet unstart ellipses. PNG files, Agg
backend (no display needed). Angles are plotted in degrees.

The figures draw ``traces.FigureTraces``: each series decimated to the minimum and maximum of
every time bucket (at most 4,096 points a series, every sample of a short run), which the
streaming analysis builds in one pass over a file; a run in memory (``load.Run``) is turned
into them on the way (``traces.traces_of``)."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ghv_ros.analysis.load import Run  # noqa: E402
from ghv_ros.analysis.traces import FIELDS, FigureTraces, traces_of  # noqa: E402,F401 - FIELDS: this module's API

DEG = 180.0 / math.pi


def _traces(runs) -> list[FigureTraces]:
    return [traces_of(r) if isinstance(r, Run) else r for r in runs]


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    # Agg rasterises a line's whole path at once: a dense min/max envelope (every column spanning
    # the band) takes ~25 MB more than a path cut into pieces. The pieces leave hairline gaps where
    # they join, so the cut is at 10,000 vertices: above the ~4,100 of an envelope series (2,048
    # buckets, min and max), so its line stays whole; it only cuts full-resolution arrays.
    with plt.rc_context({"agg.path.chunksize": 10_000}):
        fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _plot(ax, tr: FigureTraces, topic: str, field: str, column=None, scale: float = 1.0, *args, **kw) -> None:
    xy = tr.series(topic, field, column)
    if xy is not None:
        ax.plot(xy[0], xy[1] * scale, *args, **kw)


def aero_angles_surfaces_speed(runs, labels: list[str], out: Path) -> Path:
    runs = _traces(runs)
    fig, ax = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    for tr, label in zip(runs, labels):
        _plot(ax[0], tr, "truth/state", "alpha", None, DEG, label=label)
        _plot(ax[1], tr, "truth/state", "beta", None, DEG, label=label)
        _plot(ax[3], tr, "truth/state", "airspeed", None, 1.0, label=label)
        names = tr.labels("truth/actuators")
        for i in tr.columns("truth/actuators", "position"):
            _plot(ax[2], tr, "truth/actuators", "position", i, DEG,
                  label=f"{label} {names[i] if i < len(names) else i}")
    for i, field in ((0, "alpha"), (1, "beta")):
        _plot(ax[i], runs[0], "reference/command", field, None, DEG, "k--", lw=0.8, label="command")
    for a_, name in zip(ax, ("α, deg", "β, deg", "surfaces, deg", "VT, ft/s")):
        a_.set_ylabel(name)
        a_.grid(True, alpha=0.3)
    ax[0].legend(fontsize=7)
    if ax[2].lines:
        ax[2].legend(fontsize=6, ncol=2)
    ax[3].set_xlabel("t, s")
    return _save(fig, out)


def euler_and_rates(runs, labels: list[str], out: Path) -> Path:
    runs = _traces(runs)
    fig, ax = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for tr, label in zip(runs, labels):
        for f in ("phi", "theta", "psi"):
            _plot(ax[0], tr, "truth/state", f, None, DEG, label=f"{label} {f}")
        for f in ("p", "q", "r"):
            _plot(ax[1], tr, "truth/state", f, None, DEG, label=f"{label} {f}")
        for f in ("p", "q", "r"):
            _plot(ax[1], tr, "control/body_rate_command", f, None, DEG, "--", lw=0.8, label=f"{label} {f} desired")
    ax[0].set_ylabel("Euler angles, deg")
    ax[1].set_ylabel("body rates, deg/s")
    ax[1].set_xlabel("t, s")
    for a_ in ax:
        a_.grid(True, alpha=0.3)
        a_.legend(fontsize=6, ncol=3)
    return _save(fig, out)


def adaptive_parameters(runs, labels: list[str], out: Path) -> Path | None:
    runs = _traces(runs)
    topics = ("control/position_diagnostics", "control/velocity_diagnostics")
    if not any(tr.has(t) for tr in runs for t in topics):
        return None
    fig, ax = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for tr, label in zip(runs, labels):
        for a_, topic in zip(ax, topics):
            for i in tr.columns(topic, "weight_column_norms"):
                if i is not None:  # an array per sample: one line per column of Ŵ
                    _plot(a_, tr, topic, "weight_column_norms", i, 1.0, label=f"{label} ‖Ŵ col {i}‖")
    ax[0].set_ylabel("position level")
    ax[1].set_ylabel("velocity level")
    ax[1].set_xlabel("t, s")
    for a_ in ax:
        a_.grid(True, alpha=0.3)
        if a_.lines:
            a_.legend(fontsize=6, ncol=3)
    return _save(fig, out)


def alpha_beta_plane(runs, labels: list[str], out: Path, mach: float = 6.0) -> Path:
    # the ellipses' numbers only: not the model module (it loads numba)
    from ghv_ros.models.ghv.unstart_limits import ellipse_limits_rad

    runs = _traces(runs)
    fig, ax = plt.subplots(figsize=(6, 6))
    th = np.linspace(0.0, 2.0 * math.pi, 400)
    for inner, style in ((False, "r-"), (True, "g-")):
        a_max, a_min, b_max = ellipse_limits_rad(mach, inner=inner)
        centre, semi = 0.5 * (a_max + a_min), 0.5 * (a_max - a_min)
        ax.plot(b_max * np.sin(th) * DEG, (centre + semi * np.cos(th)) * DEG, style,
                label=("inner (restart)" if inner else "outer (unstart)") + f" ellipse, Mach {mach:g}")
    for tr, label in zip(runs, labels):
        ba = tr.pairs("truth/state", "beta", "alpha")
        if ba is None:
            continue
        if ba[0].size == tr.samples("truth/state"):  # every sample kept: the trajectory
            ax.plot(ba[0] * DEG, ba[1] * DEG, lw=1.0, label=label)
        else:  # decimated: the extreme samples as dots (a line would join them by chords)
            ax.plot(ba[0] * DEG, ba[1] * DEG, ".", ms=2.0,
                    label=f"{label} (α, β extremes of every {tr.bucket_width_s('truth/state'):g} s)")
    ax.set_xlabel("β, deg")
    ax.set_ylabel("α, deg")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)
    ax.set_aspect("equal", adjustable="datalim")
    return _save(fig, out)
