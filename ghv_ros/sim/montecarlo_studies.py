"""The dissertation's two Monte Carlo studies as :class:`~ghv_ros.sim.montecarlo.Study` values.

E6 (section 4.7, Tables 4.2-4.4): the longitudinal observer-based NDI law of E5 with the
nonlinear observer; assumed ĈL1 = (1 + ΔL1)·Ĉ⁰L1 and Ĉmq = (1 + Δmq)·Ĉ⁰mq on a 5×5 grid
ΔL1, Δmq ∈ {−0.25, −0.125, 0, 0.125, 0.25}; 30 episodes per cell, each a pitch-angle doublet
of a random size in [1, 6] deg lasting 20 s, with random noise variances, VT in [50, 100]
(ft/s)², q in [0.01, 0.25] (deg/s)²; tf = 40 s; ISE (4.138) of α̃, eθ and eq averaged (4.139).

The episodes themselves are :mod:`ghv_ros.sim.montecarlo_episodes` (its docstring says what the
text leaves open and how it was chosen); a diverged episode is a failed episode here.

E8 (section 5.7, Tables 5.2-5.9): the 6-DOF observer-based NDI law of E7; ΔL1 and ΔY1 on the
same grid; 60 episodes per cell, 20 each of roll, pitch and yaw-angle doublets (sizes in
[1, 6], [1, 6] and [1, 3] deg); noise variances VT in [50, 100] (ft/s)² and each body rate in
[0.01, 0.25] (deg/s)²; ISE of α̃, β̃, eφ, eθ, eψ, ep, eq, er.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ghv_ros.sim.divergence import DivergedError
from ghv_ros.sim.montecarlo import GridAxis, Metric, Study

GRID = (-0.25, -0.125, 0.0, 0.125, 0.25)
"""The parameter errors Δ of both studies (fractions of the best initial estimate)."""

E8_AXES = ("phi", "theta", "psi")


def sample_e6(rng: np.random.Generator, k: int) -> dict:
    """Random inputs of an E6 episode (section 4.7, steps 2(a)-(c))."""
    return {"amplitude_deg": float(rng.uniform(1.0, 6.0)),
            "var_vt_fps2": float(rng.uniform(50.0, 100.0)),
            "var_rate_dps2": float(rng.uniform(0.01, 0.25))}


def sample_e8(rng: np.random.Generator, k: int) -> dict:
    """Random inputs of an E8 episode (section 5.7): episode k flies a doublet on axis
    ``E8_AXES[k % 3]`` (an even split of the episodes); one rate-noise variance for p, q, r
    ("between 0.01 and 0.25 (deg/s)² for all angular rate measurements")."""
    axis = E8_AXES[k % 3]
    hi = 3.0 if axis == "psi" else 6.0
    return {"axis": axis,
            "amplitude_deg": float(rng.uniform(1.0, hi)),
            "var_vt_fps2": float(rng.uniform(50.0, 100.0)),
            "var_rate_dps2": float(rng.uniform(0.01, 0.25))}


#: study metric key -> key of the episode functions of ``montecarlo_episodes``
_E6_KEYS = {"ise_alpha_tilde": "ise_alpha", "ise_e_theta": "ise_theta", "ise_e_q": "ise_q",
            "ise_e_q_meas": "ise_q_meas"}
_E8_KEYS = {"ise_alpha_tilde": "ise_alpha", "ise_beta_tilde": "ise_beta", "ise_e_phi": "ise_phi",
            "ise_e_theta": "ise_theta", "ise_e_psi": "ise_psi", "ise_e_p": "ise_p",
            "ise_e_q": "ise_q", "ise_e_r": "ise_r"}


def _adapt(result: dict, keys: dict) -> dict:
    if result.get("diverged"):
        t = result.get("diverged_at_s")
        raise DivergedError(float("nan") if t is None else float(t), "episode stopped")
    return {k: float(result[v]) for k, v in keys.items()}


def e6_episode(params: dict) -> dict:
    """An E6 episode of :func:`ghv_ros.sim.montecarlo_episodes.run_e6_episode`, with the
    study's metric names; a diverged loop raises :class:`~ghv_ros.sim.divergence.DivergedError`."""
    from ghv_ros.sim.montecarlo_episodes import run_e6_episode

    return _adapt(run_e6_episode(params), _E6_KEYS)


def e8_episode(params: dict) -> dict:
    """An E8 episode of :func:`ghv_ros.sim.montecarlo_episodes.run_e8_episode`."""
    from ghv_ros.sim.montecarlo_episodes import run_e8_episode

    return _adapt(run_e8_episode(params), _E8_KEYS)


E6 = Study(
    name="e6",
    title="Longitudinal controller robustness (Tables 4.2-4.4)",
    episode="ghv_ros.sim.montecarlo_studies:e6_episode",
    rows=GridAxis("delta_mq", "Δmq", GRID),
    cols=GridAxis("delta_L1", "ΔL1", GRID),
    episodes_per_cell=30,
    tf_s=40.0,
    sampler="ghv_ros.sim.montecarlo_studies:sample_e6",
    metrics=(Metric("ise_alpha_tilde", "angle-of-attack estimation error", "deg²"),
             Metric("ise_e_theta", "pitch angle tracking error", "deg²"),
             Metric("ise_e_q", "pitch rate tracking error", "(deg/s)²"),
             Metric("ise_e_q_meas", "pitch rate tracking error against the measured (noisy) rate",
                    "(deg/s)²")),
    fixed={"estimator": "observer"},
)

E8 = Study(
    name="e8",
    title="6-DOF controller robustness (Tables 5.2-5.9)",
    episode="ghv_ros.sim.montecarlo_studies:e8_episode",
    rows=GridAxis("delta_Y1", "ΔY1", GRID),
    cols=GridAxis("delta_L1", "ΔL1", GRID),
    episodes_per_cell=60,
    tf_s=40.0,
    sampler="ghv_ros.sim.montecarlo_studies:sample_e8",
    metrics=(Metric("ise_alpha_tilde", "angle-of-attack estimation error", "deg²"),
             Metric("ise_beta_tilde", "sideslip angle estimation error", "deg²"),
             Metric("ise_e_phi", "roll angle tracking error", "deg²"),
             Metric("ise_e_theta", "pitch angle tracking error", "deg²"),
             Metric("ise_e_psi", "yaw angle tracking error", "deg²"),
             Metric("ise_e_p", "roll rate tracking error", "(deg/s)²"),
             Metric("ise_e_q", "pitch rate tracking error", "(deg/s)²"),
             Metric("ise_e_r", "yaw rate tracking error", "(deg/s)²")),
    fixed={"estimator": "observer"},
)

STUDIES = {s.name: s for s in (E6, E8)}


def study(name: str, episodes: int | None = None, tf_s: float | None = None,
          rows: tuple[float, ...] | None = None, cols: tuple[float, ...] | None = None,
          estimator: str | None = None) -> Study:
    """A study by name, optionally reduced (fewer episodes, shorter tf, a sub-grid) or with
    another estimator; the changed definition is what the result file's sidecar records."""
    if name not in STUDIES:
        raise ValueError(f"study {name!r} is not known; allowed: {sorted(STUDIES)}")
    s = STUDIES[name]
    changes = {}
    if episodes is not None:
        changes["episodes_per_cell"] = int(episodes)
    if tf_s is not None:
        changes["tf_s"] = float(tf_s)
    for key, values in (("rows", rows), ("cols", cols)):
        if values is not None:
            axis = getattr(s, key)
            changes[key] = dataclasses.replace(axis, values=tuple(float(v) for v in values))
    if estimator is not None:
        if estimator not in ("observer", "enkf", "truth"):
            raise ValueError(f"estimator = {estimator!r} must be observer, enkf or truth")
        changes["fixed"] = dict(s.fixed, estimator=estimator)
    return dataclasses.replace(s, **changes) if changes else s
