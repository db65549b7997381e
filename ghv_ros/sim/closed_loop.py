"""Deterministic in-process closed loop of the GHV two-loop NDI controller (experiments E1-E4).

Timing and latency semantics (the lead's ROS graph follows the same order):

* the plant (:class:`~ghv_ros.components.plant.PlantComponent`) advances in fixed steps of
  ``plant.dt_s`` = 1 ms with the last command held (zero-order hold);
* every controller period T = 10 ms, at t_k = k·T, both NDI components run on the **same**
  state sample x(t_k), in the order position level -> velocity level -> plant command:
  ``PositionNdiComponent.step(t_k, x(t_k), [αcmd βcmd](t_k), inlet_unstarted(t_k))`` gives
  [pd qd rd]; ``VelocityNdiComponent.step(t_k, x(t_k), [pd qd rd])`` gives the surfaces and
  the throttle; ``PlantComponent.set_command`` holds them from t_k on. There is no extra
  sample of latency between the two levels (the velocity level uses the rate command computed
  at the same tick), and the command computed from x(t_k) acts on the plant from t_k, before
  the plant's own 0.01 s input delay and actuators;
* the plant then takes T / dt = 10 steps to t_{k+1}.
* ``inlet_unstarted(t_k)`` is the plant's inlet state at t_k (the unstart monitor: a perfect
  detector of the state of the unstart model).

Full-state feedback: x_hat is the truth state (E1-E4 use no observer).

Uncertainty: the controllers' assumed model is the least-squares fit of the truth database at
trim (``assumed_models_at_trim``) perturbed by ``perturbed(assumed, seed)``, i.e. every
coefficient moved uniformly within max(Table 5.1 bound, 20 % of its value) and the control
effectiveness rows scaled within ±20 % (Δḡ = 0.2), seeded by ``ExperimentConfig.uncertainty_seed``.

Commands: αcmd = α_trim + α-profile(t), βcmd = β-profile(t) (doublets are about the trim
point; the dissertation does not print their timing, the profiles below are our choice and are
stated in each factory).

Everything is recorded at the controller rate (one row per t_k, the state at t_k before the
command of t_k acts).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from functools import lru_cache

import numpy as np

from ghv_ros.components.plant import PlantComponent, PlantConfig
from ghv_ros.components.position_ndi import PositionNdiComponent, PositionNdiConfig
from ghv_ros.components.velocity_ndi import VelocityNdiComponent, VelocityNdiConfig
from ghv_ros.models.disturbances import (DisturbancePulse, DisturbanceSchedule,
                                         experiment_e2_alpha, experiment_e2_beta)
from ghv_ros.models.ghv.assumed_model import AssumedModel6Dof, assumed_models_at_trim, perturbed
from ghv_ros.scenarios.profiles import Constant, Doublet, RampHoldReturn

D2R = math.pi / 180.0


class DivergedError(FloatingPointError):
    """The closed loop left the plant's domain (non-finite state or atmosphere range)."""

    def __init__(self, t: float, x: np.ndarray):
        super().__init__(f"closed loop diverged after t = {t:.2f} s (state {np.round(x, 3)})")
        self.t = float(t)


@dataclass(frozen=True)
class ExperimentConfig:
    """One closed-loop run.

    Attributes
    ----------
    name : str
    position, velocity : component configs (their ``period_s`` must be equal and a whole
        number of plant steps).
    plant : PlantConfig
    alpha_profile, beta_profile : callables t (s) -> rad; αcmd = α_trim + alpha_profile(t),
        βcmd = beta_profile(t).
    t_final_s : float
        Duration, s (> 0).
    uncertainty_seed : int or None
        Seed of ``perturbed``; None = unperturbed assumed model (a reference case only).
    min_relative : float
        Relative floor of the coefficient perturbation (≥ 0.2 for E1-E4).
    forced_unstart_s : float or None
        If set, the inlet is switched to unstarted at the first sample t_k ≥ this time
        (a test hook isolating the recovery law of section 3.7.2: the hysteresis then keeps it
        unstarted until (α, β) enters the inner ellipse). Needs the unstart model enabled.
    """

    name: str
    position: PositionNdiConfig
    velocity: VelocityNdiConfig
    plant: PlantConfig = field(default_factory=lambda: PlantConfig(unstart_enabled=False))
    alpha_profile: object = Constant(0.0)
    beta_profile: object = Constant(0.0)
    t_final_s: float = 20.0
    uncertainty_seed: int | None = 1
    min_relative: float = 0.2
    forced_unstart_s: float | None = None

    def __post_init__(self):
        if not (self.t_final_s > 0.0 and math.isfinite(self.t_final_s)):
            raise ValueError(f"t_final_s = {self.t_final_s!r} must be finite and > 0")
        if abs(self.position.period_s - self.velocity.period_s) > 1e-12:
            raise ValueError("position.period_s and velocity.period_s must be equal "
                             f"({self.position.period_s} vs {self.velocity.period_s})")
        ratio = self.position.period_s / self.plant.dt_s
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise ValueError(f"controller period {self.position.period_s} s must be a whole "
                             f"number of plant steps dt_s = {self.plant.dt_s} s")
        if not (0.0 <= self.min_relative <= 1.0):
            raise ValueError(f"min_relative = {self.min_relative!r} must be in [0, 1]")
        if self.forced_unstart_s is not None and not self.plant.unstart_enabled:
            raise ValueError("forced_unstart_s needs plant.unstart_enabled = True")


@dataclass
class ClosedLoopResult:
    """Arrays at the controller rate, n = number of samples.

    t (n,) s; x (n, 12) state (``Ghv6Dof.state_names``); reference (n, 2) [αcmd βcmd] rad;
    body_rate_cmd (n, 3) rad/s; surfaces_cmd (n, 4) rad (clipped command);
    actuator_position (n, 4) rad; throttle (n,); unstarted (n,) bool;
    diagnostics: dict "position/<name>" and "velocity/<name>" -> (n,) or (n, k) arrays.
    """

    config: ExperimentConfig
    t: np.ndarray
    x: np.ndarray
    reference: np.ndarray
    body_rate_cmd: np.ndarray
    surfaces_cmd: np.ndarray
    actuator_position: np.ndarray
    throttle: np.ndarray
    unstarted: np.ndarray
    diagnostics: dict
    alpha_trim_rad: float

    @property
    def alpha_deg(self) -> np.ndarray:
        return np.degrees(self.x[:, 5])

    @property
    def beta_deg(self) -> np.ndarray:
        return np.degrees(self.x[:, 4])

    def ise(self, against: str = "reference_model") -> np.ndarray:
        """ISE ∫ e² dt of [α β], deg²·s (rectangle rule at T); e = ym − y (the tracking error of
        the position law) or, with ``against="command"``, e = [αcmd βcmd] − y."""
        if against == "reference_model":
            e = np.degrees(self.diagnostics["position/tracking_error"])
        elif against == "command":
            e = np.degrees(self.reference - self.x[:, [5, 4]])
        else:
            raise ValueError(f"against = {against!r} must be 'reference_model' or 'command'")
        dt = self.t[1] - self.t[0] if self.t.size > 1 else 0.0
        return np.sum(e**2, axis=0) * dt

    def summary(self) -> dict:
        """Peaks (deg), ISE (deg²·s), actuator peaks, unstart events."""
        a, b = self.alpha_deg, self.beta_deg
        uns = self.unstarted.astype(bool)
        out = {
            "alpha_max_deg": float(a.max()), "alpha_min_deg": float(a.min()),
            "beta_max_deg": float(b.max()), "beta_min_deg": float(b.min()),
            "ise_ref_model_deg2s": self.ise().tolist(),
            "ise_command_deg2s": self.ise("command").tolist(),
            "surface_cmd_peak_deg": float(np.degrees(np.abs(self.surfaces_cmd).max())),
            "actuator_peak_deg": float(np.degrees(np.abs(self.actuator_position).max())),
            "vt_min_fps": float(self.x[:, 0].min()), "vt_max_fps": float(self.x[:, 0].max()),
            "phi_peak_deg": float(np.degrees(np.abs(self.x[:, 1]).max())),
            "unstart_time_s": None, "restart_time_s": None, "time_unstarted_s": 0.0,
        }
        if uns.any():
            i0 = int(np.argmax(uns))
            out["unstart_time_s"] = float(self.t[i0])
            after = ~uns[i0:]
            if after.any():
                out["restart_time_s"] = float(self.t[i0 + int(np.argmax(after))])
            out["time_unstarted_s"] = float(uns.sum() * (self.t[1] - self.t[0]))
        return out


@lru_cache(maxsize=4)
def _nominal_assumed(mach: float, h_ft: float):
    tr, m6, _, _ = assumed_models_at_trim(mach, h_ft)
    return tr, m6


def controller_assumed_model(mach: float = 6.0, h_ft: float = 80_000.0, seed: int | None = 1,
                             min_relative: float = 0.2) -> tuple[object, AssumedModel6Dof]:
    """(GhvTrim, the controllers' assumed model) at a flight condition: the least-squares fit
    of the truth database at trim, perturbed by ``perturbed(·, seed)`` (Table 5.1 with a 20 %
    floor, Δḡ = 0.2); ``seed=None`` returns the unperturbed fit. Both NDI components of one
    run must share the same instance (one model of the vehicle)."""
    tr, m6 = _nominal_assumed(float(mach), float(h_ft))
    if seed is None:
        return tr, m6
    return tr, perturbed(m6, int(seed), min_relative=min_relative)


def build_assumed(config: ExperimentConfig) -> tuple[object, AssumedModel6Dof]:
    """(trim, controller's assumed model) of a run: fitted at trim, perturbed per Table 5.1."""
    return controller_assumed_model(config.plant.mach, config.plant.altitude_ft,
                                    config.uncertainty_seed, config.min_relative)


def run(config: ExperimentConfig) -> ClosedLoopResult:
    """Run one experiment (see the module docstring for the sample order)."""
    tr, assumed = build_assumed(config)
    plant = PlantComponent(config.plant)
    alpha_trim = float(plant.x[5])
    vel_cfg = replace(config.velocity, vt_cmd_fps=float(plant.x[0]),
                      throttle_trim=float(plant.throttle))
    pos_cfg = replace(config.position, throttle_default=float(plant.throttle))
    pos = PositionNdiComponent(pos_cfg, assumed)
    vel = VelocityNdiComponent(vel_cfg, assumed)
    T = pos_cfg.period_s
    n_sub = int(round(T / config.plant.dt_s))
    n = int(math.floor(config.t_final_s / T + 1e-9)) + 1

    t_log = np.empty(n)
    x_log = np.empty((n, 12))
    ref_log = np.empty((n, 2))
    rate_log = np.empty((n, 3))
    surf_log = np.empty((n, 4))
    act_log = np.empty((n, 4))
    thr_log = np.empty(n)
    uns_log = np.zeros(n, dtype=bool)
    diag: dict[str, list] = {}

    forced_pending = config.forced_unstart_s is not None
    for k in range(n):
        t = k * T
        x = plant.x.copy()
        if forced_pending and t >= config.forced_unstart_s - 1e-9:
            plant.inlet.reset(unstarted=True)
            plant.model.inlet_unstarted = True
            forced_pending = False
        unstarted = bool(plant.inlet is not None and plant.inlet.unstarted)
        ref = np.array([alpha_trim + config.alpha_profile(t), config.beta_profile(t)])
        po = pos.step(t, x, ref, unstarted, throttle=vel.throttle)
        vo = vel.step(t, x, po.body_rate_cmd)
        plant.set_command(vo.surfaces_rad, vo.throttle)
        t_log[k], x_log[k], ref_log[k] = t, x, ref
        rate_log[k], surf_log[k], thr_log[k] = po.body_rate_cmd, vo.surfaces_rad, vo.throttle
        act_log[k] = plant.actuators.position
        uns_log[k] = unstarted
        for prefix, d in (("position", po.diagnostics), ("velocity", vo.diagnostics)):
            for key, val in d.items():
                diag.setdefault(f"{prefix}/{key}", []).append(val)
        if k < n - 1:
            try:
                for _ in range(n_sub):
                    plant.step()
            except ValueError as err:  # e.g. altitude outside US76: the loop has diverged
                raise DivergedError(t, plant.x) from err
            if not np.all(np.isfinite(plant.x)):
                raise DivergedError(t, plant.x)
    diag_arr = {}
    for key, vals in diag.items():
        try:
            diag_arr[key] = np.asarray(vals, dtype=float)
        except ValueError:  # ragged (e.g. SMSC keys absent for some samples): skip
            continue
    return ClosedLoopResult(config, t_log, x_log, ref_log, rate_log, surf_log, act_log, thr_log,
                            uns_log, diag_arr, alpha_trim)


# ----------------------------------------------------------------------------------------------
# Experiment factories. Parameters from the SEED_GUIDE table and sections 1.4, 2.5, 3.6, 3.7;
# the doublet timing is not printed and is our choice (stated per factory).
# ----------------------------------------------------------------------------------------------

def _plant(unstart: bool, disturbance: DisturbanceSchedule | None = None) -> PlantConfig:
    """Mach 6, 80,000 ft; actuators ζ = 0.7, 25 Hz, ±30 deg, 100 deg/s; 0.01 s delay."""
    return PlantConfig(mach=6.0, altitude_ft=80_000.0, dt_s=0.001, delay_s=0.01,
                       actuator_zeta=0.7, actuator_wn_hz=25.0, position_limit_deg=30.0,
                       rate_limit_dps=100.0, unstart_enabled=unstart,
                       disturbance=DisturbanceSchedule() if disturbance is None else disturbance)


def _position(law: str, recovery: bool = False) -> PositionNdiConfig:
    if law == "tracking":
        return PositionNdiConfig(law="tracking", k_diag=(1.0, 4.0))       # E1: "as E2"
    if law == "smsc":
        return PositionNdiConfig(law="smsc", k_diag=(1.0, 4.0), k2_diag=(1.0, 4.0))  # (2.57)
    if law == "bfsc":
        return PositionNdiConfig(law="bfsc", k_diag=(1.0, 2.0), rho_alpha=2.0, rho_beta=3.0,
                                 recovery=recovery)                          # section 3.6
    raise ValueError(f"law = {law!r} must be one of ('tracking', 'smsc', 'bfsc')")


def e1_config(seed: int = 1, t_final_s: float = 24.0) -> ExperimentConfig:
    """E1 (section 1.4.1): tracking NDI on both levels, 4 deg α doublet (+4 deg on [1, 5) s,
    −4 deg on [5, 9) s) then a 2 deg β doublet (+2 on [11, 15) s, −2 on [15, 19) s)."""
    return ExperimentConfig(
        name="E1", position=_position("tracking"), velocity=VelocityNdiConfig(),
        plant=_plant(False), alpha_profile=Doublet(4.0 * D2R, start=1.0, width=4.0),
        beta_profile=Doublet(2.0 * D2R, start=11.0, width=4.0), t_final_s=t_final_s,
        uncertainty_seed=seed)


def _doublet_case(name: str, law: str, channel: str, amplitude_deg: float, disturbance: bool,
                  seed: int, t_final_s: float | None) -> ExperimentConfig:
    if channel not in ("alpha", "beta"):
        raise ValueError(f"channel = {channel!r} must be 'alpha' or 'beta'")
    if not (0.0 < amplitude_deg <= 20.0):
        raise ValueError(f"amplitude_deg = {amplitude_deg!r} must be in (0, 20]")
    if disturbance:
        # 5 deg doublets with the 1-s pulses of section 2.5.2 (α: 1250 lbf +z at 17 s;
        # β: 2000 lbf −y at 20 s), timed so the pulse falls on the negative half.
        if channel == "alpha":
            prof, dist, tf = Doublet(amplitude_deg * D2R, 9.0, 6.0), experiment_e2_alpha(), 26.0
        else:
            prof, dist, tf = Doublet(amplitude_deg * D2R, 12.0, 6.0), experiment_e2_beta(), 28.0
    else:
        prof, dist, tf = Doublet(amplitude_deg * D2R, 1.0, 5.0), None, 16.0
    zero = Constant(0.0)
    return ExperimentConfig(
        name=name, position=_position(law), velocity=VelocityNdiConfig(),
        plant=_plant(False, dist),
        alpha_profile=prof if channel == "alpha" else zero,
        beta_profile=prof if channel == "beta" else zero,
        t_final_s=tf if t_final_s is None else t_final_s, uncertainty_seed=seed)


def e2_config(law: str = "smsc", channel: str = "alpha", amplitude_deg: float = 10.0,
              disturbance: bool = False, seed: int = 1,
              t_final_s: float | None = None) -> ExperimentConfig:
    """E2 (section 2.5): SMSC (or, for comparison, "tracking") outer law, tracking inner law.

    Without disturbance: doublet of ``amplitude_deg`` (6 or 10) in one channel, +A on [1, 6) s,
    −A on [6, 11) s, 16 s. With ``disturbance``: 5 deg doublet, α case +A on [9, 15), −A on
    [15, 21) s with 1250 lbf +z at 17 s; β case +A on [12, 18), −A on [18, 24) s with 2000 lbf
    −y at 20 s. No unstart model (section 2.5.1).

    Known limitation: every β case (5, 6, 10 deg) diverges on this package's truth GHV, with
    any of the three outer laws, once β passes about 3.5 deg: holding that sideslip needs more
    than ±30 deg of surface (β = 2 deg already takes 18.6 deg), so the lateral axes saturate
    and the open-loop-unstable yaw mode departs. The α cases run.
    """
    if law not in ("smsc", "tracking"):
        raise ValueError(f"law = {law!r} must be 'smsc' or 'tracking' for E2")
    return _doublet_case("E2", law, channel, amplitude_deg, disturbance, seed, t_final_s)


def e3_config(law: str = "bfsc", channel: str = "alpha", amplitude_deg: float = 10.0,
              disturbance: bool = False, seed: int = 1,
              t_final_s: float | None = None) -> ExperimentConfig:
    """E3 (section 3.6): BFSC (or "tracking") outer law; the same cases as :func:`e2_config`."""
    if law not in ("bfsc", "tracking"):
        raise ValueError(f"law = {law!r} must be 'bfsc' or 'tracking' for E3")
    return _doublet_case("E3", law, channel, amplitude_deg, disturbance, seed, t_final_s)


#: E4 command (our design; Fig. 3.13 is not readable in the text): α and β ramp together from
#: trim to α = α_trim − 5.8 deg ≈ −4 deg and β = 1.8 deg over 3 s from t = 2 s, hold 12 s,
#: ramp back. The held point has outer-ellipse value ≈ 0.80 (near the unstart boundary, on the
#: side the text's disturbance pushes toward: "making angle-of-attack more negative") and is
#: inside the BFSC box. Larger |β| or α is not holdable on this package's truth GHV with
#: ±30 deg surfaces (β = 3.5 deg at α = 10.8 deg needs ~40 deg), so the point is lower than
#: the dissertation's Fig. 3.13 suggests.
E4_ALPHA = RampHoldReturn(-5.8 * D2R, start=2.0, ramp=3.0, hold=12.0)
E4_BETA = RampHoldReturn(1.8 * D2R, start=2.0, ramp=3.0, hold=12.0)


def e4_config(recovery: bool = False, disturbance_lbf: float | None = None, seed: int = 1,
              t_final_s: float = 22.0, disturbance_axis: str = "z",
              disturbance_kind: str = "force") -> ExperimentConfig:
    """E4 (section 3.7): BFSC with the inlet unstart model on.

    Prevention (``recovery=False``): 500 lbf along +z at 10.8 s for 1 s. Recovery
    (``recovery=True``): 2500 lbf, with the recovery bounding functions (3.58)-(3.59) selected
    while unstarted. ``disturbance_lbf`` overrides the magnitude (lbf, or lbf·ft with
    ``disturbance_kind="moment"``) - see the report: on this package's 200,000 lb vehicle a
    2500 lbf force at the c.g. changes α̇ by only 2500/(m VT) ≈ 7e-5 rad/s.
    """
    mag = (2500.0 if recovery else 500.0) if disturbance_lbf is None else float(disturbance_lbf)
    dist = DisturbanceSchedule([DisturbancePulse(disturbance_axis, 10.8, 1.0, mag,
                                                 kind=disturbance_kind)])
    return ExperimentConfig(
        name="E4-recovery" if recovery else "E4-prevention",
        position=_position("bfsc", recovery=recovery), velocity=VelocityNdiConfig(),
        plant=_plant(True, dist), alpha_profile=E4_ALPHA, beta_profile=E4_BETA,
        t_final_s=t_final_s, uncertainty_seed=seed)


def _cases():
    yield "E1 tracking (seed 2)", e1_config(seed=2)
    yield "E1 tracking (seed 1)", e1_config(seed=1)
    for amp in (6.0, 10.0):
        for ch in ("alpha", "beta"):
            yield f"E2 smsc {ch} {amp:g} deg", e2_config("smsc", ch, amp)
            yield f"E2 tracking {ch} {amp:g} deg", e2_config("tracking", ch, amp)
            yield f"E3 bfsc {ch} {amp:g} deg", e3_config("bfsc", ch, amp)
    for ch in ("alpha", "beta"):
        for law, f in (("smsc", e2_config), ("tracking", e2_config), ("bfsc", e3_config)):
            yield f"E2/E3 {law} {ch} 5 deg + disturbance", f(law, ch, 5.0, disturbance=True)
    yield "E4 prevention 500 lbf", e4_config(False)
    yield "E4 recovery 2500 lbf (text)", e4_config(True)
    yield "E4 recovery -1e7 ft·lbf pitch moment", e4_config(
        True, -1.0e7, disturbance_axis="y", disturbance_kind="moment")


def _main() -> None:  # pragma: no cover - report
    """Print peaks, ISE and unstart times of every E1-E4 case.

    Run as ``python -m ghv_ros.sim.closed_loop``."""
    print(f"{'case':42s} {'alpha min/max':>15s} {'beta min/max':>15s} {'ISE a,b (ym)':>15s} "
          f"{'act pk':>6s} {'VT min':>7s} {'phi pk':>6s}  unstart/restart")
    for name, cfg in _cases():
        try:
            s = run(cfg).summary()
        except DivergedError as err:
            print(f"{name:42s} DIVERGED after t = {err.t:.2f} s")
            continue
        ise = s["ise_ref_model_deg2s"]
        print(f"{name:42s} {s['alpha_min_deg']:7.2f}/{s['alpha_max_deg']:6.2f} "
              f"{s['beta_min_deg']:7.2f}/{s['beta_max_deg']:6.2f} {ise[0]:7.2f},{ise[1]:6.2f} "
              f"{s['actuator_peak_deg']:6.1f} {s['vt_min_fps']:7.0f} {s['phi_peak_deg']:6.1f}  "
              f"{s['unstart_time_s']}/{s['restart_time_s']}")


if __name__ == "__main__":  # pragma: no cover
    _main()
