"""Deterministic in-process sampled-data loop for E10 (F-16) and E11 (GHV), chapter 7.

The plant is integrated with a fixed step ``dt`` (1 ms, RK4); the controller
(:class:`~ghv_ros.stages.sampled_data_velocity_ndi.SampledDataVelocityNdi`) runs every
T = ``controller.period_s`` (a whole number of plant steps) and the plant holds its command
in between (zero-order hold).

Latency semantics (what "sample n" means here):

* at t_n = nT the controller reads the plant state x(t_n) exactly (full-state measurement,
  no noise, as assumed in 7.2.2), computes u_n and the plant uses it from t_n on: zero
  computation delay, the instant-ZOH of (7.7) where u_n acts over [nT, (n+1)T);
* the rate command r(t_n) is sampled at t_n and held over the sample (it feeds the reference
  model of both laws);
* F-16: the held command passes through the surface actuators (first-order lag 0.0495 s,
  rate and position limits, ``F16Actuators``); GHV: through second-order actuators with
  **no** input time delay (7.6) and no inlet unstart model; E11 uses near-direct surfaces
  by default (``GHV_ACTUATORS["direct"]``, see there why). The actuators are not part of
  the law's model (they are model error).

F-16 step (``stages/f16_plant.F16LoopPlant``, shared with the plant node): the actuator
positions are advanced exactly over dt (exponential lag, the change clipped to the rate limit
times dt, positions clipped to the stops) and the airframe takes one ``F16Model.step_rk4_seq``
step with the mid-step surface positions held (second-order accurate coupling, the numba fast
path). GHV step: ``FusedGhvPlant.advance`` (compiled).

The record is taken at every plant step: y(t) is compared with the reference-model output
ym(t) advanced exactly at dt with the same held r, which coincides with the controller's
y*_n at the sample instants. ISE = ∫ (y − ym)² dt per axis, (rad/s)²·s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ghv_ros.analysis.metrics import ise
from ghv_ros.stages.f16_plant import F16LoopPlant  # noqa: F401 (re-exported)
from ghv_ros.stages.plant import ACTUATOR_MODELS
from ghv_ros.stages.sampled_data_velocity_ndi import (  # noqa: F401 (re-exported)
    E11_TRAJECTORY, GhvContext, RateTrajectory, SampledDataVelocityNdi, e10_config,
    e11_config, e11_controller, ghv_context, make_f16_adapter, make_ghv_adapter)
from ghv_ros.control.reference_model import ReferenceModel
from ghv_ros.models.ghv.state import ALPHA, BETA, BODY_RATES

DEG = math.pi / 180.0


# ---------------------------------------------------------------------------------------------
# plants
# ---------------------------------------------------------------------------------------------
class GhvLoopPlant:
    """GHV 6-DOF with second-order actuators, no input delay, no unstart (``FusedGhvPlant``).

    Parameters
    ----------
    x0 : array_like, shape (12,)
    surfaces0 : array_like, shape (4,)
        Initial actuator positions = initial command, rad.
    throttle0 : float
    model : Ghv6Dof, optional
    dt : float
        Plant step, s.
    actuator_wn_hz, actuator_zeta, position_limit_deg, rate_limit_dps : float
        Surface actuators (default: the dissertation's 25 Hz, 0.7, ±30 deg, 100 deg/s;
        ``GHV_ACTUATORS["direct"]`` for the "digital control signal" of E11).
    """

    def __init__(self, x0, surfaces0, throttle0: float, model=None, dt: float = 1e-3,
                 actuator_wn_hz: float = 25.0, actuator_zeta: float = 0.7,
                 position_limit_deg: float = 30.0, rate_limit_dps: float = 100.0):
        from ghv_ros.models.actuators import SecondOrderActuators
        from ghv_ros.models.ghv.plant_loop import FusedGhvPlant
        if not (0.0 < dt <= 0.01):
            raise ValueError(f"dt must be in (0, 0.01] s, got {dt!r}")
        if not (0.1 <= actuator_wn_hz <= 1000.0):
            raise ValueError(f"actuator_wn_hz must be in [0.1, 1000] Hz, got {actuator_wn_hz!r}")
        self.dt = float(dt)
        act = SecondOrderActuators(n=4, zeta=actuator_zeta, wn_rps=2.0 * math.pi * actuator_wn_hz,
                                   position_limit_deg=position_limit_deg,
                                   rate_limit_dps=rate_limit_dps, initial_position_rad=surfaces0)
        self.fused = FusedGhvPlant(x0, surfaces0, throttle0, dt=self.dt, model=model,
                                   actuators=act, delay_s=0.0, unstart=None)

    @property
    def x(self) -> np.ndarray:
        return self.fused.x.copy()

    @property
    def t(self) -> float:
        return self.fused.t

    @property
    def surfaces(self) -> np.ndarray:
        return self.fused.actuators.position.copy()

    @property
    def throttle(self) -> float:
        return self.fused.throttle

    def set_command(self, surfaces_rad, throttle: float | None = None) -> None:
        self.fused.set_command(surfaces_rad, throttle)

    def advance(self) -> None:
        self.fused.advance(1)

    def diverged(self) -> bool:
        """Non-finite state, |rate| > 2 rad/s, |α| or |β| > 30 deg."""
        x = self.fused.x
        if not np.all(np.isfinite(x)):
            return True
        return bool(np.max(np.abs(x[BODY_RATES])) > 2.0 or abs(x[ALPHA]) > 30 * DEG or abs(x[BETA]) > 30 * DEG)


# ---------------------------------------------------------------------------------------------
# loop and result
# ---------------------------------------------------------------------------------------------
@dataclass
class LoopResult:
    """Arrays of one closed-loop run.

    Plant-step record (length N + 1): ``t`` s, ``x`` (N+1, ns) state, ``ym`` (N+1, 3) the
    reference output rad/s, ``surfaces`` (N+1, m) actuator positions rad, ``command``
    (N+1, m) held surface command rad (its value over the step that ends at t).
    Sample record (length n_samples): ``t_samples``, ``y_star`` (.., 3), ``e_samples``
    (.., 3) = y(nT) − y*_n, ``u_samples`` (.., m), ``throttle_samples``, ``diag`` dict of
    stacked diagnostics. ``diverged``: the run was stopped at ``t_stop`` (s) by the
    plant's divergence test (or a failed inversion).
    """

    period_s: float
    law: str
    vehicle: str
    t: np.ndarray
    x: np.ndarray
    ym: np.ndarray
    surfaces: np.ndarray
    command: np.ndarray
    t_samples: np.ndarray
    y_star: np.ndarray
    e_samples: np.ndarray
    u_samples: np.ndarray
    throttle_samples: np.ndarray
    diag: dict = field(default_factory=dict)
    diverged: bool = False
    t_stop: float = math.nan
    reason: str = ""

    @property
    def y(self) -> np.ndarray:
        """Body rates [p, q, r] at the plant steps, rad/s."""
        return self.x[:, BODY_RATES]  # GHV and F-16 alike: the F-16's BODY_RATES is the same slice

    @property
    def error(self) -> np.ndarray:
        """y(t) − ym(t), rad/s, (N+1, 3)."""
        return self.y - self.ym

    def peak_error_rad_s(self) -> np.ndarray:
        """max |y − ym| per axis over the run, rad/s (inf if diverged)."""
        if self.diverged:
            return np.full(3, np.inf)
        return np.max(np.abs(self.error), axis=0)

    def ise(self) -> np.ndarray:
        """ISE (4.138) ∫ (y − ym)² dt per axis, (rad/s)²·s (inf if diverged)."""
        if self.diverged:
            return np.full(3, np.inf)
        return np.array([ise(self.t, e) for e in self.error.T])

    def rms_error_after(self, t0: float) -> np.ndarray:
        """RMS of y − ym per axis over t ≥ t0, rad/s (inf if diverged)."""
        if self.diverged:
            return np.full(3, np.inf)
        sel = self.t >= t0
        return np.sqrt(np.mean(self.error[sel] ** 2, axis=0))

    def summary(self) -> dict:
        """Peak error and ISE in deg/s and (deg/s)²·s, for reports."""
        r2d = 180.0 / math.pi
        return {"vehicle": self.vehicle, "law": self.law, "T_s": self.period_s,
                "diverged": self.diverged, "t_stop_s": self.t_stop,
                "peak_error_deg_s": (self.peak_error_rad_s() * r2d).tolist(),
                "ise_deg2_s": (self.ise() * r2d ** 2).tolist()}


def run_sampled_data_loop(controller: SampledDataVelocityNdi, plant, trajectory, t_final: float,
                          vehicle: str = "") -> LoopResult:
    """Run the controller every T against the plant (held command) until ``t_final``.

    Parameters
    ----------
    controller : SampledDataVelocityNdi
    plant : F16LoopPlant or GhvLoopPlant
        Its ``dt`` must divide T.
    trajectory : callable
        ``trajectory(t) -> [p, q, r]`` rad/s, sampled at the controller instants.
    t_final : float
        Duration, s (> 0).

    Returns
    -------
    LoopResult
    """
    T, dt = controller.period_s, plant.dt
    n_sub = int(round(T / dt))
    if n_sub < 1 or abs(n_sub * dt - T) > 1e-9 * T:
        raise ValueError(f"controller period {T} s must be a whole multiple of the plant step {dt} s")
    if not t_final > 0.0:
        raise ValueError(f"t_final must be > 0 s, got {t_final!r}")
    n_samples = int(math.floor(t_final / T + 1e-9))
    ref = controller.reference
    fine = ReferenceModel(ref.Am, ref.Bm, dt, ym0=ref.ym)
    ts, xs, yms, surf, cmds = [0.0], [plant.x], [fine.ym.copy()], [plant.surfaces], \
        [plant.surfaces]
    ts_s, ystar, es, us, thr, diags = [], [], [], [], [], []
    diverged, reason, t_stop = False, "", math.nan
    for n in range(n_samples):
        t_n = n * T
        x = plant.x
        r = np.asarray(trajectory(t_n), dtype=float)
        try:
            out = controller.step(t_n, x, r)
        except np.linalg.LinAlgError as exc:   # control effectiveness lost
            diverged, reason, t_stop = True, f"inversion failed: {exc}", t_n
            break
        if not np.all(np.isfinite(out.surfaces_rad)):
            diverged, reason, t_stop = True, "non-finite command", t_n
            break
        plant.set_command(out.surfaces_rad, out.throttle)
        d = out.diagnostics
        ts_s.append(t_n)
        ystar.append(d["y_star_rad_s"])
        es.append(d["e_rad_s"])
        us.append(d["u"])
        thr.append(out.throttle)
        diags.append(d)
        cmd = np.asarray(out.surfaces_rad, dtype=float)
        for k in range(n_sub):
            plant.advance()
            fine.step(r)
            ts.append((n * n_sub + k + 1) * dt)
            xs.append(plant.x)
            yms.append(fine.ym.copy())
            surf.append(plant.surfaces)
            cmds.append(cmd)
            if plant.diverged():
                diverged, reason, t_stop = True, "state out of range", ts[-1]
                break
        if diverged:
            break
    stacked = {}
    if diags:
        for key in diags[0]:
            stacked[key] = np.array([dd[key] for dd in diags])
    return LoopResult(period_s=T, law=controller.config.law, vehicle=vehicle or controller.config.vehicle,
                      t=np.array(ts), x=np.array(xs), ym=np.array(yms), surfaces=np.array(surf),
                      command=np.array(cmds), t_samples=np.array(ts_s),
                      y_star=np.array(ystar).reshape(-1, 3), e_samples=np.array(es).reshape(-1, 3),
                      u_samples=np.array(us).reshape(-1, controller.adapter.m),
                      throttle_samples=np.array(thr), diag=stacked, diverged=diverged,
                      t_stop=t_stop, reason=reason)


# ---------------------------------------------------------------------------------------------
# experiment set-ups
# ---------------------------------------------------------------------------------------------
@dataclass
class F16Context:
    """E10 pieces built once: airframe, trim, assumed-model adapter."""

    model: object
    trim: object
    adapter: object


def f16_context(backend: str = "auto") -> F16Context:
    """F-16 at xcg = 0.25 c̄ trimmed wings-level at VT = 750 ft/s, h = 20,000 ft (E10), with the
    7.5.1 assumed model (inertia errors +10, +20, +20, +5 slug ft²)."""
    from ghv_ros.models.f16 import F16Model, trim_wings_level
    model = F16Model(xcg=0.25, backend=backend)
    tr = trim_wings_level(model, 750.0, 20_000.0)
    if not tr.success:
        raise RuntimeError(f"F-16 E10 trim failed (residual {tr.max_abs_residual})")
    return F16Context(model=model, trim=tr, adapter=make_f16_adapter(model))


def run_e10(period_s: float, law: str = "sampled_data", t_final: float = 10.0,
            trajectory: RateTrajectory | None = None, context: F16Context | None = None,
            **overrides) -> LoopResult:
    """E10: F-16 rate tracking with the law at sample time ``period_s`` (s)."""
    ctx = f16_context() if context is None else context
    tr = ctx.trim
    cfg = e10_config(period_s, law, throttle_trim=float(tr.u[0]), **overrides)
    surf0 = tr.u[1:4]
    ctrl = SampledDataVelocityNdi(cfg, ctx.adapter, u_trim=ctx.adapter.controls(surf0))
    plant = F16LoopPlant(ctx.model, tr.x, surf0, float(tr.u[0]))
    return run_sampled_data_loop(ctrl, plant, RateTrajectory() if trajectory is None else trajectory,
                                 t_final, vehicle="f16")


#: GHV surface models of :func:`run_e11`: the plant's table (``stages.plant.
#: ACTUATOR_MODELS``, see there why E11 uses "direct"), the plant node's ``actuators`` parameter.
GHV_ACTUATORS = ACTUATOR_MODELS


def run_e11(period_s: float, law: str = "sampled_data", t_final: float = 10.0,
            trajectory: RateTrajectory | None = None, context: GhvContext | None = None,
            seed: int = 0, uncertain: bool = True, actuators: str = "direct",
            **overrides) -> LoopResult:
    """E11: GHV rate tracking at sample time ``period_s`` (s); the assumed model is perturbed
    (Table 5.1, seeded by ``seed``) unless ``uncertain`` is False; ``actuators`` is a key of
    :data:`GHV_ACTUATORS`."""
    if actuators not in GHV_ACTUATORS:
        raise ValueError(f"actuators must be one of {sorted(GHV_ACTUATORS)}, got {actuators!r}")
    ctx = ghv_context() if context is None else context
    tr = ctx.trim
    ctrl = e11_controller(period_s, law, seed, uncertain, ctx, **overrides)
    plant = GhvLoopPlant(tr.x, tr.u[:4], float(tr.u[4]), model=ctx.model,
                         **GHV_ACTUATORS[actuators])
    return run_sampled_data_loop(ctrl, plant, E11_TRAJECTORY if trajectory is None else trajectory,
                                 t_final, vehicle="ghv")


# ---------------------------------------------------------------------------------------------
# stability sweep
# ---------------------------------------------------------------------------------------------
def is_stable(result: LoopResult, peak_limit_rad_s: float, settle_rms_limit_rad_s: float,
              settle_from_s: float) -> bool:
    """A run counts as stable when it was not stopped, its peak |y − ym| stays below
    ``peak_limit_rad_s`` on every axis and its RMS error after ``settle_from_s`` is below
    ``settle_rms_limit_rad_s`` (no sustained oscillation once the commands end)."""
    if result.diverged:
        return False
    return bool(np.all(result.peak_error_rad_s() < peak_limit_rad_s)
                and np.all(result.rms_error_after(settle_from_s) < settle_rms_limit_rad_s))


def largest_stable_period(run, periods, peak_limit_rad_s: float = 5.0 * DEG,
                          settle_rms_limit_rad_s: float = 0.5 * DEG, settle_from_s: float = 8.0):
    """Largest T of ``periods`` whose closed loop is stable (:func:`is_stable`).

    The default limits suit E11 (``E11_TRAJECTORY``: peak error below the 5 deg/s roll
    command, RMS below 0.5 deg/s from 8 s, one second after the last command change).

    Parameters
    ----------
    run : callable
        ``run(T) -> LoopResult``.
    periods : sequence of float
        Sample times to try, s.

    Returns
    -------
    (float or None, dict)
        The largest stable T (None if none is) and ``{T: (stable, LoopResult)}`` for all.
    """
    periods = sorted(float(T) for T in periods)
    if not periods:
        raise ValueError("periods must hold at least one sample time")
    results = {}
    best = None
    for T in periods:
        res = run(T)
        ok = is_stable(res, peak_limit_rad_s, settle_rms_limit_rad_s, settle_from_s)
        results[T] = (ok, res)
        if ok:
            best = T
    return best, results
