"""Monte Carlo episodes of the robustness analyses E6 (section 4.7) and E8 (section 5.7).

Each episode is a pure function of its parameter dict (the seed included): the same dict
gives the same numbers. What an episode is (the text, sections 4.7 and 5.7):

* **E6** (Tables 4.2-4.4): the E5 law with the nonlinear observer of section 4.4; the
  assumed ĈL1 = (1 + ΔL1) Ĉ⁰L1 and Ĉmq = (1 + Δmq) Ĉ⁰mq, ΔL1, Δmq on the grid
  {−0.25, −0.125, 0, 0.125, 0.25}; per episode a pitch-attitude doublet of random
  magnitude U(1, 6) deg lasting 20 s in total, random noise variances U(50, 100) (ft/s)² on
  VT and U(0.01, 0.25) (deg/s)² on q; tf = 40 s; 30 episodes per cell; the tables give the
  cell averages (4.139) of ISE (4.138) of α̃ = α̂ − α [deg²], eθ [deg²] and eq [(deg/s)²].
* **E8** (Tables 5.2-5.9): the E7 law with the observer of section 5.4; ĈL1 = (1 + ΔL1)Ĉ⁰L1,
  ĈY1 = (1 + ΔY1)Ĉ⁰Y1 on the same grid; 60 episodes per cell, 20 each of φ, θ (U(1, 6) deg)
  and ψ (U(1, 3) deg) doublets of 20 s; noise as E6 on VT and p, q, r; tf = 40 s; ISE of α̃,
  β̃, eφ, eθ, eψ, ep, eq, er.

Choices where the text is silent (parameters of the episode dict): Ĉ⁰ is the fitted assumed
model (no further Table 4.1 / 5.1 draw: ``model_seed`` None; the laws' and observers'
bounds stay those of the tables); the doublet starts at 5 s (+A for 10 s, −A for 10 s, then
15 s of level flight), positive half first, with 2 s ramps (``doublet_ramp_s``); E8's
reversal +A → −A lasts 4 s (``doublet_reversal_s`` = 2·ramp: every edge of the doublet has
the slope A/ramp), E6's 2 s (the former shape, slope 2A/ramp). Why E8's (measured): the
ψ*d reversal of the former shape steps ψ̇*d by A per second, and through Bm = 15 the law asks
15·A deg/s² of yaw acceleration at once; along the law's allocation this truth vehicle gives
about 25 deg/s² (the V-tail ruddervators' rudder-equivalent hold at 20 deg) and the 100 deg/s
actuators cannot cancel the surfaces' roll in time, so for A above ~2.7 deg a roll limit
cycle started at the reversal (|p| 30-45 deg/s, rate-limited actuators on ~85 % of the
samples), and Kr1 (5.125), through the |xr|-driven bound Xa(t) (5.104), turned it into a
divergence at 21.7-29.0 s: the yaw draws 8, 11, 14, 41 (2.84-2.98 deg) of the study
(seed 1) in every cell; with the 4 s reversal the threshold is ~5 deg (E8's ψ: 1-3 deg).
ΔC̄m,δ by the "20_percent_of_trim" rule; the
variances are drawn once per episode (the text: "varied randomly through out each
episode" is read as per episode: one σ per channel and episode); the eθ, eq of the ISE are
the errors of the truth (θd − θ, qm − q); ``ise_q_meas`` (and p, r) is the law's own error
with the measured (noisy) rate, which the text's "higher impact of noisy measurement
signals on velocity-level states" suggests its tables contain — both are returned.
E5's truth plant is the fused 6-DOF model in symmetric flight (``plant="six_dof"``: the
same longitudinal equations as ``GhvLongitudinal``, ~3× faster per episode;
``test_observer_closed_loop`` checks the two give the same metrics).

Cost. An E6 episode runs the compiled fast path of its loop,
:mod:`ghv_ros.sim.observer_loop_kernel` (the same numbers as the component loop
``observer_loops.run_loop``, bit for bit, ``test/test_observer_loop_kernel.py``), which
returns the metrics without keeping the trajectory; ``fast=False`` runs the component loop.
E8 episodes likewise run :mod:`ghv_ros.sim.observer_loop_kernel_6dof` (bit for bit the
component loop, ``test/test_observer_loop_kernel_6dof.py``). Seconds per 40 s episode on one
core: ``python benchmarks/observer_closed_loop.py --episodes N``; the full campaigns:
``python benchmarks/bench_montecarlo.py [--study e8]``.
"""

from __future__ import annotations

import math
import time

import numpy as np

from ghv_ros.sim import observer_loop_kernel, observer_loop_kernel_6dof
from ghv_ros.sim.observer_loops import LoopParams, run_loop

__all__ = ["GRID", "run_e6_episode", "run_e8_episode", "e6_episode_params",
           "e8_episode_params", "cell_averages", "E6_METRICS", "E8_METRICS"]

#: E8: the doublet's +A → −A ramp lasts this many ramp times (every edge the slope A/ramp)
E8_REVERSAL_PER_RAMP = 2.0
#: ΔL1, Δmq (E6) and ΔL1, ΔY1 (E8) values of the grid
GRID = (-0.25, -0.125, 0.0, 0.125, 0.25)
E6_METRICS = ("ise_alpha", "ise_theta", "ise_q", "ise_q_meas")
E8_METRICS = ("ise_alpha", "ise_beta", "ise_phi", "ise_theta", "ise_psi", "ise_p", "ise_q",
              "ise_r", "ise_p_meas", "ise_q_meas", "ise_r_meas")
_COMMON = ("estimator", "tf_s", "doublet_start_s", "doublet_width_s", "doublet_ramp_s",
           "doublet_reversal_s", "cm_delta_bar_rule",
           "model_seed", "plant", "observer_gains", "estimator_nu", "law_rates")


def _draw(params: dict, rng: np.random.Generator, amp_range: tuple[float, float]) -> dict:
    """Amplitude, noise variances and the run's seeds: given ones kept, the others drawn."""
    amp = params.get("amplitude_deg")
    amp = float(rng.uniform(*amp_range)) if amp is None else float(amp)
    var_vt = params.get("var_vt_fps2")
    var_vt = float(rng.uniform(50.0, 100.0)) if var_vt is None else float(var_vt)
    var_w = params.get("var_rate_dps2")
    var_w = float(rng.uniform(0.01, 0.25)) if var_w is None else float(var_w)
    seeds = rng.integers(0, 2**31, size=2)
    return {"amplitude_deg": amp, "var_vt_fps2": var_vt, "var_rate_dps2": var_w,
            "sensor_seed": int(seeds[0]), "enkf_seed": int(seeds[1])}


def _episode(experiment: str, params: dict, scale: dict, axis: str | None,
             amp_range: tuple[float, float], metrics: tuple[str, ...],
             fast: bool | None = False) -> dict:
    if "seed" not in params:
        raise ValueError("an episode needs 'seed' (int) in its parameters")
    rng = np.random.default_rng(int(params["seed"]))
    drawn = _draw(params, rng, amp_range)
    loop = {"experiment": experiment, "case": "doublet", "estimator": "observer",
            "tf_s": 40.0, "model_seed": None, "cm_delta_bar_rule": "20_percent_of_trim",
            "plant": "six_dof", "assumed_scale": scale,
            "amplitude_deg": drawn["amplitude_deg"],
            "sigma_vt_fps": math.sqrt(drawn["var_vt_fps2"]),
            "sigma_rate_dps": math.sqrt(drawn["var_rate_dps2"]),
            "sensor_seed": drawn["sensor_seed"], "enkf_seed": drawn["enkf_seed"]}
    if axis is not None:
        loop["doublet_axis"] = axis
    loop.update({k: params[k] for k in _COMMON if k in params})
    if experiment == "E7" and "doublet_reversal_s" not in params:
        ramp = float(loop.get("doublet_ramp_s", LoopParams.doublet_ramp_s))
        loop["doublet_reversal_s"] = E8_REVERSAL_PER_RAMP * ramp if ramp > 0.0 else None
    t0 = time.perf_counter()
    p = LoopParams.from_dict(loop)
    kernel = observer_loop_kernel if experiment == "E5" else observer_loop_kernel_6dof
    reason = kernel.unsupported_reason(p)
    if fast and reason is not None:
        raise ValueError(f"fast=True, but the compiled loop cannot fly this episode: {reason}")
    if fast is not False and reason is None:
        m = kernel.run_summary(p)  # the metrics only, no trajectory
    else:
        m = run_loop(p).metrics()
    out = {k: m.get(k, math.nan) for k in metrics}
    out.update(drawn)
    out.update({"seed": int(params["seed"]), "diverged": m["diverged"],
                "diverged_at_s": m["diverged_at_s"], "alpha_rms": m.get("alpha_rms"),
                "wall_s": time.perf_counter() - t0})
    return out


def run_e6_episode(params: dict, fast: bool | None = None) -> dict:
    """One E6 episode; ISE values in deg²·s ((deg/s)²·s for q).

    ``fast``: None (default) flies the compiled loop (:mod:`~ghv_ros.sim.observer_loop_kernel`)
    when it supports the parameters, else the component loop; True requires the compiled
    loop; False the component loop (the reference: the same numbers, ~20× slower).

    Parameters (dict): ``seed`` (required), ``delta_L1``, ``delta_mq`` (default 0),
    optionally ``amplitude_deg``, ``var_vt_fps2``, ``var_rate_dps2`` (else drawn from the
    seed), and any of ``estimator`` ("observer"), ``tf_s`` (40), ``doublet_start_s`` (5),
    ``doublet_width_s`` (10), ``cm_delta_bar_rule``, ``model_seed`` (None), ``plant``
    ("six_dof"), ``observer_gains``, ``estimator_nu``, ``law_rates``.

    Returns ``ise_alpha``, ``ise_theta``, ``ise_q``, ``ise_q_meas``, the drawn values, the
    divergence flag and the episode's wall time (s).
    """
    scale = {"CL1": 1.0 + float(params.get("delta_L1", 0.0)),
             "Cmq": 1.0 + float(params.get("delta_mq", 0.0))}
    out = _episode("E5", params, scale, None, (1.0, 6.0), E6_METRICS, fast)
    out.update({"delta_L1": scale["CL1"] - 1.0, "delta_mq": scale["Cmq"] - 1.0})
    return out


def run_e8_episode(params: dict, fast: bool | None = None) -> dict:
    """One E8 episode; as :func:`run_e6_episode` with ``delta_L1``, ``delta_Y1`` and
    ``axis`` ("phi", "theta" (amplitude U(1, 6) deg) or "psi" (U(1, 3) deg); required).

    ``fast``: None (default) flies the compiled loop
    (:mod:`~ghv_ros.sim.observer_loop_kernel_6dof`) when it supports the parameters, else
    the component loop; True requires the compiled loop; False the component loop (the
    reference: the same numbers, ~20-30x slower, measured on 40 s episodes).

    Returns the ISE of α̃, β̃, eφ, eθ, eψ, ep, eq, er (and the measured-rate ep, eq, er)."""
    axis = params.get("axis")
    if axis not in ("phi", "theta", "psi"):
        raise ValueError(f"axis = {axis!r} must be 'phi', 'theta' or 'psi'")
    scale = {"CL1": 1.0 + float(params.get("delta_L1", 0.0)),
             "CY1": 1.0 + float(params.get("delta_Y1", 0.0))}
    amp = (1.0, 3.0) if axis == "psi" else (1.0, 6.0)
    out = _episode("E7", params, scale, axis, amp, E8_METRICS, fast)
    out.update({"delta_L1": scale["CL1"] - 1.0, "delta_Y1": scale["CY1"] - 1.0,
                "axis": axis})
    return out


def e6_episode_params(n_episodes: int = 30, base_seed: int = 0) -> list[dict]:
    """The E6 design: every (ΔL1, Δmq) cell of :data:`GRID` × ``n_episodes`` seeds."""
    out = []
    for i, dl in enumerate(GRID):
        for j, dm in enumerate(GRID):
            for e in range(n_episodes):
                out.append({"seed": base_seed + 1000 * (5 * i + j) + e, "delta_L1": dl,
                            "delta_mq": dm})
    return out


def e8_episode_params(n_episodes: int = 60, base_seed: int = 0) -> list[dict]:
    """The E8 design: every (ΔL1, ΔY1) cell × ``n_episodes`` (a third per axis)."""
    axes = ("phi", "theta", "psi")
    out = []
    for i, dl in enumerate(GRID):
        for j, dy in enumerate(GRID):
            for e in range(n_episodes):
                out.append({"seed": base_seed + 1000 * (5 * i + j) + e, "delta_L1": dl,
                            "delta_Y1": dy, "axis": axes[e % 3]})
    return out


def cell_averages(results: list[dict], row_key: str, col_key: str, metric: str) -> np.ndarray:
    """(4.139): the average of ``metric`` per (row, column) grid cell, shape (5, 5)
    (rows = ``row_key`` values of :data:`GRID`, columns = ``col_key``); NaN for an empty
    cell. Diverged episodes count with their (partial-run) ISE; see ``diverged``."""
    table = np.full((len(GRID), len(GRID)), np.nan)
    for i, rv in enumerate(GRID):
        for j, cv in enumerate(GRID):
            vals = [r[metric] for r in results
                    if math.isclose(r[row_key], rv, abs_tol=1e-12)
                    and math.isclose(r[col_key], cv, abs_tol=1e-12)]
            if vals:
                table[i, j] = float(np.mean(vals))
    return table
