"""Closed loops of the observer-based NDI control-law tests (E5, E7, E9); not a test module.

A thin layer over :mod:`ghv_ros.sim.observer_loops` (the plants, sensors and loop order live
there) that keeps the call shape these tests use: a component built by the test, run with
the **stand-in** estimator (``estimator="standin"``: α̂ = α + 0.5 deg·e^(−t/1 s) + n_α,
β̂ = β + 0.1 deg·e^(−t/1 s) + n_β, n white with σ = 0.05 / 0.02 deg), which isolates a
control law from any estimator. The closed loops with the real observers and the EnKF are
tested in ``test_observer_closed_loop.py``.

Sensor noise on VT and the body rates: white, σ = 7.07 ft/s, 0.1 deg/s (E5/E7 low noise)
or 3.16 ft/s, 0.1 deg/s (E9), one draw per controller sample; attitude and altitude exact.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys

import numpy as np

from ghv_ros.sim.observer_loops import DEG, STANDIN_SIGMA, LoopParams, simulate

#: σ of the stand-in estimate noise, rad, ordered (α, β)
EST_SIGMA = np.array([STANDIN_SIGMA[1], STANDIN_SIGMA[0]])


def _params(comp, tf, sigma, seed) -> LoopParams:
    return LoopParams(experiment=comp.config.experiment, estimator="standin", tf_s=tf,
                      sigma_vt_fps=float(sigma[0]), sigma_rate_dps=math.degrees(sigma[1]),
                      sensor_seed=100 + seed, standin_seed=200 + seed)


def run_longitudinal(comp, tf, sigma=(7.07, 0.1 * DEG), seed=0):
    """E5 loop (truth ``GhvLongitudinal``); rows [t, θ*d, θ, α, Kq1, a(t), surfaces (4)] at
    the controller samples (truth at t_k, the law's outputs of t_k)."""
    res = simulate(comp, _params(comp, tf, sigma, seed))
    if res.diverged:
        raise ValueError(res.divergence)
    r = res.rows
    return np.column_stack([res.t, r["cmd"][:, 0], r["x"][:, 2], r["x"][:, 5], r["k_1"][:, 0],
                            r["xa_bound"][:, 1], r["surfaces"]])


def run_six_dof(comp, tf, sigma, record, seed=0, log=None):
    """E7/E9 loop; ``record(t, x, out)`` gives one row per sample (x after it). A run that
    leaves the models' domain raises ValueError after its rows so far are in ``log``."""
    res = simulate(comp, _params(comp, tf, sigma, seed), record=record)
    rows = list(res.extra)
    if log is not None:
        log.extend(rows)
    if res.diverged:
        raise ValueError(res.divergence)
    return np.array(rows)


def plain_python_episode(episode: str, params: dict, keys: tuple[str, ...]):
    """Run ``ghv_ros.sim.montecarlo_episodes.<episode>`` with ``fast=True`` and ``fast=False`` in a
    fresh interpreter with ``GHV_ROS_NO_NUMBA=1`` (the kernels as plain Python); return both
    metric lists of ``keys`` (the kernel tests compare them)."""
    script = (
        "import json\n"
        "from ghv_ros.models import _jit\n"
        f"from ghv_ros.sim.montecarlo_episodes import {episode}\n"
        "assert not _jit.NUMBA_AVAILABLE\n"
        f"p, keys = {params!r}, {keys!r}\n"
        f"a, b = {episode}(dict(p), fast=True), {episode}(dict(p), fast=False)\n"
        "print(json.dumps([[a[k] for k in keys], [b[k] for k in keys]]))\n")
    res = subprocess.run([sys.executable, "-P", "-c", script], env=dict(os.environ, GHV_ROS_NO_NUMBA="1"),
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr[-2000:]
    fast, ref = json.loads(res.stdout.splitlines()[-1])
    return fast, ref
