"""Figures of a run in the manner of the dissertation's: α, β, surfaces and VT; Euler angles and
body rates; adaptive parameters; the α-β plane with the inlet unstart ellipses. PNG files, Agg
backend (no display needed). Angles are plotted in degrees."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ghv_ros.analysis.load import Run  # noqa: E402

DEG = 180.0 / math.pi

#: The topics and fields the figures read (see ``metrics.FIELDS``).
FIELDS: dict[str, tuple[str, ...]] = {
    "/truth/state": ("alpha", "beta", "airspeed", "phi", "theta", "psi", "p", "q", "r"),
    "/truth/actuators": ("position", "names"),
    "/reference/command": ("alpha", "beta"),
    "/control/body_rate_command": ("p", "q", "r"),
    "/control/position_diagnostics": ("weight_column_norms",),
    "/control/velocity_diagnostics": ("weight_column_norms",),
}


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _reference(run: Run, field: str):
    if not run.has("reference/command"):
        return None
    ref = run["reference/command"]
    y = np.asarray(ref[field], dtype=float)
    return (ref.t, y) if np.any(np.isfinite(y)) else None


def aero_angles_surfaces_speed(runs: list[Run], labels: list[str], out: Path) -> Path:
    fig, ax = plt.subplots(4, 1, figsize=(8, 9), sharex=True)
    for run, label in zip(runs, labels):
        s = run["truth/state"]
        ax[0].plot(s.t, s["alpha"] * DEG, label=label)
        ax[1].plot(s.t, s["beta"] * DEG, label=label)
        ax[3].plot(s.t, s["airspeed"], label=label)
        if run.has("truth/actuators"):
            a = run["truth/actuators"]
            pos = np.asarray(a["position"]) * DEG
            names = a["names"][0] if a["names"] else []
            for i in range(pos.shape[1]):
                ax[2].plot(a.t, pos[:, i], label=f"{label} {names[i] if i < len(names) else i}")
    for i, field in ((0, "alpha"), (1, "beta")):
        ref = _reference(runs[0], field)
        if ref is not None:
            ax[i].plot(ref[0], ref[1] * DEG, "k--", lw=0.8, label="command")
    for a_, name in zip(ax, ("α, deg", "β, deg", "surfaces, deg", "VT, ft/s")):
        a_.set_ylabel(name)
        a_.grid(True, alpha=0.3)
    ax[0].legend(fontsize=7)
    ax[2].legend(fontsize=6, ncol=2)
    ax[3].set_xlabel("t, s")
    return _save(fig, out)


def euler_and_rates(runs: list[Run], labels: list[str], out: Path) -> Path:
    fig, ax = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for run, label in zip(runs, labels):
        s = run["truth/state"]
        for f in ("phi", "theta", "psi"):
            ax[0].plot(s.t, s[f] * DEG, label=f"{label} {f}")
        for f in ("p", "q", "r"):
            ax[1].plot(s.t, s[f] * DEG, label=f"{label} {f}")
        if run.has("control/body_rate_command"):
            c = run["control/body_rate_command"]
            for f in ("p", "q", "r"):
                ax[1].plot(c.t, c[f] * DEG, "--", lw=0.8, label=f"{label} {f} desired")
    ax[0].set_ylabel("Euler angles, deg")
    ax[1].set_ylabel("body rates, deg/s")
    ax[1].set_xlabel("t, s")
    for a_ in ax:
        a_.grid(True, alpha=0.3)
        a_.legend(fontsize=6, ncol=3)
    return _save(fig, out)


def adaptive_parameters(runs: list[Run], labels: list[str], out: Path) -> Path | None:
    topics = ("control/position_diagnostics", "control/velocity_diagnostics")
    if not any(r.has(t) for r in runs for t in topics):
        return None
    fig, ax = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for run, label in zip(runs, labels):
        for a_, topic in zip(ax, topics):
            if run.has(topic):
                d = run[topic]
                norms = d["weight_column_norms"]
                if isinstance(norms, np.ndarray) and norms.ndim == 2:
                    for i in range(norms.shape[1]):
                        a_.plot(d.t, norms[:, i], label=f"{label} ‖Ŵ col {i}‖")
    ax[0].set_ylabel("position level")
    ax[1].set_ylabel("velocity level")
    ax[1].set_xlabel("t, s")
    for a_ in ax:
        a_.grid(True, alpha=0.3)
        a_.legend(fontsize=6, ncol=3)
    return _save(fig, out)


def alpha_beta_plane(runs: list[Run], labels: list[str], out: Path, mach: float = 6.0) -> Path:
    from ghv_ros.models.ghv.unstart import InletUnstartModel

    model = InletUnstartModel()
    fig, ax = plt.subplots(figsize=(6, 6))
    th = np.linspace(0.0, 2.0 * math.pi, 400)
    for inner, style in ((False, "r-"), (True, "g-")):
        a_max, a_min, b_max = model.limits_rad(mach, inner=inner)
        centre, semi = 0.5 * (a_max + a_min), 0.5 * (a_max - a_min)
        ax.plot(b_max * np.sin(th) * DEG, (centre + semi * np.cos(th)) * DEG, style,
                label=("inner (restart)" if inner else "outer (unstart)") + f" ellipse, Mach {mach:g}")
    for run, label in zip(runs, labels):
        s = run["truth/state"]
        ax.plot(s["beta"] * DEG, s["alpha"] * DEG, lw=1.0, label=label)
    ax.set_xlabel("β, deg")
    ax.set_ylabel("α, deg")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)
    ax.set_aspect("equal", adjustable="datalim")
    return _save(fig, out)
