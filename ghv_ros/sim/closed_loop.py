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
effectiveness rows scaled within ±20 % (Δḡ = 0.2), seeded by ``ExperimentConfig.uncertainty_seed``
(``ghv_ros.components.assumed_model.controller_assumed_model``, shared with the NDI nodes).

Commands: αcmd = α_trim + α-profile(t), βcmd = β-profile(t) (doublets are about the trim
point; the dissertation does not print their timing, the profiles below are our choice and are
stated in each factory).

Everything is recorded at the controller rate (one row per t_k, the state at t_k before the
command of t_k acts).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from ghv_ros.components.assumed_model import controller_assumed_model  # noqa: F401 (re-exported)
from ghv_ros.components.plant import PlantComponent, PlantConfig
from ghv_ros.components.position_ndi import PositionNdiComponent, PositionNdiConfig
from ghv_ros.components.velocity_ndi import VelocityNdiComponent, VelocityNdiConfig
from ghv_ros.models.disturbances import DisturbancePulse, DisturbanceSchedule
from ghv_ros.models.ghv.assumed_model import AssumedModel6Dof
from ghv_ros.models.ghv.state import ALPHA, BETA, PHI, VT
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
        return np.degrees(self.x[:, ALPHA])

    @property
    def beta_deg(self) -> np.ndarray:
        return np.degrees(self.x[:, BETA])

    def ise(self, against: str = "reference_model") -> np.ndarray:
        """ISE ∫ e² dt of [α β], deg²·s (rectangle rule at T); e = ym − y (the tracking error of
        the position law) or, with ``against="command"``, e = [αcmd βcmd] − y."""
        if against == "reference_model":
            e = np.degrees(self.diagnostics["position/tracking_error"])
        elif against == "command":
            e = np.degrees(self.reference - self.x[:, [ALPHA, BETA]])
        else:
            raise ValueError(f"against = {against!r} must be 'reference_model' or 'command'")
        dt = self.t[1] - self.t[0] if self.t.size > 1 else 0.0
        return np.sum(e**2, axis=0) * dt

    def surface_activity(self) -> tuple[float, float]:
        """(total variation of the four surface commands, deg; RMS actuator rate, deg/s): the
        smoothness measure of the E2/E3 comparison (summed over the four surfaces)."""
        cmd = np.degrees(self.surfaces_cmd)
        tv = float(np.abs(np.diff(cmd, axis=0)).sum())
        if self.t.size < 2:
            return tv, 0.0
        rate = np.diff(np.degrees(self.actuator_position), axis=0) / (self.t[1] - self.t[0])
        return tv, float(np.sqrt(np.mean(np.sum(rate**2, axis=1))))

    def summary(self) -> dict:
        """Peaks (deg), ISE (deg²·s), actuator peaks, surface activity, unstart events."""
        a, b = self.alpha_deg, self.beta_deg
        uns = self.unstarted.astype(bool)
        tv, rate_rms = self.surface_activity()
        out = {
            "alpha_max_deg": float(a.max()), "alpha_min_deg": float(a.min()),
            "beta_max_deg": float(b.max()), "beta_min_deg": float(b.min()),
            "ise_ref_model_deg2s": self.ise().tolist(),
            "ise_command_deg2s": self.ise("command").tolist(),
            "surface_cmd_peak_deg": float(np.degrees(np.abs(self.surfaces_cmd).max())),
            "actuator_peak_deg": float(np.degrees(np.abs(self.actuator_position).max())),
            "vt_min_fps": float(self.x[:, VT].min()), "vt_max_fps": float(self.x[:, VT].max()),
            "vt_drop_fps": float(self.x[0, VT] - self.x[:, VT].min()),
            "surface_total_variation_deg": tv, "actuator_rate_rms_dps": rate_rms,
            "phi_peak_deg": float(np.degrees(np.abs(self.x[:, PHI]).max())),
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


def build_assumed(config: ExperimentConfig) -> tuple[object, AssumedModel6Dof]:
    """(trim, controller's assumed model) of a run: fitted at trim, perturbed per Table 5.1."""
    return controller_assumed_model(config.plant.mach, config.plant.altitude_ft,
                                    config.uncertainty_seed, config.min_relative)


def run(config: ExperimentConfig) -> ClosedLoopResult:
    """Run one experiment (see the module docstring for the sample order)."""
    tr, assumed = build_assumed(config)
    plant = PlantComponent(config.plant)
    alpha_trim = float(plant.x[ALPHA])
    vel_cfg = replace(config.velocity, vt_cmd_fps=float(plant.x[VT]),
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
                plant.advance(n_sub)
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


#: Equivalent disturbance pulses of the E2/E3 disturbance cases (section 2.5.2), lbf. The
#: text's 1250 lbf (+z, α case) and 2000 lbf (−y, β case) at the c.g. of this 200,000 lb
#: vehicle change α̇, β̇ by F/(m VT) ≈ 3.4e-5 and 5.5e-5 rad/s (0.002-0.003 deg/s): nothing.
#: Kept: the kind (a force at the c.g., which acts on α̇, β̇ directly and is corrected by the
#: position level; a moment pulse is rejected by the velocity level and does not tell the
#: outer laws apart), the axis, the sign, the 1-s duration and the start times. Scaled so that
#: the unconstrained tracking law leaves the set: α above αmax + δ = 13.5 deg (+z raises α by
#: (1.32), see ``models/ghv/six_dof``), β beyond the HIFiRE unstart value −5.4 deg. Measured
#: (seed 1): α case tracking 13.86, SMSC 13.99, BFSC 13.46 deg; β case tracking −5.44,
#: SMSC −4.94, BFSC −4.54 deg (mechanisms: docs/results.md, section E2 / E3).
E2_ALPHA_DISTURBANCE_LBF = 6.5e6
E2_BETA_DISTURBANCE_LBF = -1.1e6


def _doublet_case(name: str, law: str, channel: str, amplitude_deg: float, disturbance: bool,
                  seed: int, t_final_s: float | None,
                  disturbance_lbf: float | None = None) -> ExperimentConfig:
    if channel not in ("alpha", "beta"):
        raise ValueError(f"channel = {channel!r} must be 'alpha' or 'beta'")
    if not (0.0 < amplitude_deg <= 20.0):
        raise ValueError(f"amplitude_deg = {amplitude_deg!r} must be in (0, 20]")
    if disturbance:
        # 5 deg doublets with the 1-s pulses of section 2.5.2 at the printed times (α: +z at
        # 17 s, β: −y at 20 s), the doublets timed so that the pulse pushes the output toward
        # the limit it is closest to: α +A on [13, 19) (the pulse raises α on the positive
        # half), β −A on [13, 22) (the pulse lowers β on the negative half).
        if channel == "alpha":
            mag = E2_ALPHA_DISTURBANCE_LBF if disturbance_lbf is None else float(disturbance_lbf)
            prof, tf = Doublet(amplitude_deg * D2R, 13.0, 6.0), 30.0
            dist = DisturbanceSchedule([DisturbancePulse("z", 17.0, 1.0, mag)])
        else:
            mag = E2_BETA_DISTURBANCE_LBF if disturbance_lbf is None else float(disturbance_lbf)
            prof, tf = Doublet(amplitude_deg * D2R, 4.0, 9.0), 28.0
            dist = DisturbanceSchedule([DisturbancePulse("y", 20.0, 1.0, mag)])
    elif channel == "alpha":
        prof, dist, tf = Doublet(amplitude_deg * D2R, 1.0, 5.0), None, 16.0
    else:
        # 8-s halves: the β̇ limit of the position level (2 deg/s, ``PositionNdiConfig``)
        # takes 6 s for the 12 deg swing of the 6 deg doublet.
        prof, dist, tf = Doublet(amplitude_deg * D2R, 1.0, 8.0), None, 22.0
    zero = Constant(0.0)
    return ExperimentConfig(
        name=name, position=_position(law), velocity=VelocityNdiConfig(),
        plant=_plant(False, dist),
        alpha_profile=prof if channel == "alpha" else zero,
        beta_profile=prof if channel == "beta" else zero,
        t_final_s=tf if t_final_s is None else t_final_s, uncertainty_seed=seed)


def e2_config(law: str = "smsc", channel: str = "alpha", amplitude_deg: float = 10.0,
              disturbance: bool = False, seed: int = 1,
              t_final_s: float | None = None,
              disturbance_lbf: float | None = None) -> ExperimentConfig:
    """E2 (section 2.5): SMSC (or, for comparison, "tracking") outer law, tracking inner law.

    Without disturbance: doublet of ``amplitude_deg`` (6 or 10) in one channel: α +A on
    [1, 6) s, −A on [6, 11) s, 16 s; β +A on [1, 9) s, −A on [9, 17) s, 22 s. With
    ``disturbance``: 5 deg doublet, α case +A on [13, 19), −A on [19, 25) s with a +z force
    pulse at 17 s for 1 s; β case +A on [4, 13), −A on [13, 22) s with a −y force pulse at
    20 s for 1 s; magnitudes :data:`E2_ALPHA_DISTURBANCE_LBF`, :data:`E2_BETA_DISTURBANCE_LBF`
    (``disturbance_lbf`` overrides, e.g. the text's 1250 or −2000). No unstart model
    (section 2.5.1).

    What the β cases need on this package's truth GHV (measured, seed 1; see the report):
    the velocity level limits the ruddervator differential to 28.28 deg
    (``VelocityNdiConfig``: where the truth holds its equivalent rudder at ±20 deg, so a larger
    differential adds no yaw) and the position level limits
    the desired β̇ to 2 deg/s (``PositionNdiConfig.output_rate_limit_dps``: a faster β̇ asks
    more yaw acceleration than the ±30 deg surfaces give, the inner loop saturates and β
    overshoots the constraint by 0.5-4 deg or departs). With both: tracking β ±6.0 / −6.1 to
    +10.0 deg, SMSC within [−4.53, 4.68] deg, BFSC within ±4.45 deg (6 and 10 deg doublets).
    SMSC aims at yth = ±(βmax + δ) = ±4.5 deg itself, so its inner-loop lag carries it
    0.1-0.2 deg beyond Y; BFSC holds inside with margin but limit-cycles in its transition band
    (1.25 Hz, 0.59 deg peak to peak in the hold of the 6 deg doublet), so its surface activity
    is 4 times SMSC's (total variation 4159 / 4144 deg against 1050 / 1306 deg, 6 / 10 deg).
    Cause (measured, see ``control/bfsc`` and test_ghv_closed_loop): (3.16) as printed presents
    in the band the output gain Kβ + (ẏm + Kβ ym)∂F′*/∂β (``BFSC.loop_gain``), 39 / 35 1/s at
    the hold equilibrium and up to 41 / 68 1/s inside [4, 4.5] deg; this vehicle's β loop
    (velocity level, 0.01 s delay, 25 Hz actuators, yaw authority) carries about 35 1/s
    small-signal (inner-loop phase −90 deg at 20 rad/s with gain 0.59) and falls into the same
    cycle from about 20 1/s when β arrives at the 2 deg/s limit: the tracking law with Kβ = 40
    held at β = 4.2 deg cycles identically (0.61 deg, 1.29 Hz). Parameters the text leaves open
    do not change it (controller period 2 ms: 4237 deg; β̇ limit 1 deg/s: 1643 deg, and the
    −6 deg half no longer reaches the limit); widening the band to δβ = 1.5 deg with
    βmax = 3 deg (the same Y; not the text's (3.57)) does: 776 / 839 deg, |β| ≤ 3.6 / 3.9 deg.

    α cases: the negative half is authority-limited: α = −4.47 deg already takes +30 deg of
    surface (the database's pitch moment at negative α), so the tracking law stops there
    with saturated surfaces (α −4.47, SMSC −4.42, BFSC −4.23 deg at 10 deg, seed 1).
    """
    if law not in ("smsc", "tracking"):
        raise ValueError(f"law = {law!r} must be 'smsc' or 'tracking' for E2")
    return _doublet_case("E2", law, channel, amplitude_deg, disturbance, seed, t_final_s,
                         disturbance_lbf)


def e3_config(law: str = "bfsc", channel: str = "alpha", amplitude_deg: float = 10.0,
              disturbance: bool = False, seed: int = 1,
              t_final_s: float | None = None,
              disturbance_lbf: float | None = None) -> ExperimentConfig:
    """E3 (section 3.6): BFSC (or "tracking") outer law; the same cases as :func:`e2_config`."""
    if law not in ("bfsc", "tracking"):
        raise ValueError(f"law = {law!r} must be 'bfsc' or 'tracking' for E3")
    return _doublet_case("E3", law, channel, amplitude_deg, disturbance, seed, t_final_s,
                         disturbance_lbf)


#: E4 command (our design; Fig. 3.13 is not readable in the text): α and β ramp together from
#: trim to α = α_trim − 5.8 deg ≈ −3.4 deg and β = 2.5 deg over 3 s from t = 2 s, hold 12 s,
#: ramp back. The held point has outer-ellipse value 0.81 (near the unstart boundary, on the
#: side the text's disturbance pushes toward: "making angle-of-attack more negative") and is
#: inside the BFSC box. With the c.g. at the moment reference the vehicle holds β up to
#: 10 deg, but a larger β would not help here: at α = −3.4 deg the outer ellipse ends at
#: |β| = 3.4 deg, and beyond β ≈ 2.6 deg the corner of the BFSC box, α = −4.5 deg, lies
#: outside the ellipse (the box stops protecting the inlet). 2.5 deg is close to that edge.
E4_ALPHA = RampHoldReturn(-5.8 * D2R, start=2.0, ramp=3.0, hold=12.0)
E4_BETA = RampHoldReturn(2.5 * D2R, start=2.0, ramp=3.0, hold=12.0)

#: E4 pitch-moment pulses (lbf·ft, body y, nose down), 10.8 s for 1 s, in place of the text's
#: +z forces of 500 lbf (prevention) and 2500 lbf (recovery), which change α̇ by
#: F/(m VT) ≤ 7e-5 rad/s on this vehicle. A force does not serve here either: the held α is
#: 1 deg above the authority floor (α ≈ −4.4 deg needs +30 deg of surface), so a force
#: large enough to unstart leaves the vehicle at saturated surfaces until the command ramps
#: back (measured: −1.3e7 lbf, restart only at 18.8 s). Measured (seed 1): prevention
#: −5e6 lbf·ft, α ≥ −4.22 deg, ellipse ≤ 0.94, no unstart; recovery −1e7 lbf·ft, unstart
#: 11.00 s, restart 12.08 s (1.08 s; the text: 0.83 s), tracking again after.
E4_PREVENTION_MOMENT_LBF_FT = -5.0e6
E4_RECOVERY_MOMENT_LBF_FT = -1.0e7


def e4_config(recovery: bool = False, disturbance_lbf: float | None = None, seed: int = 1,
              t_final_s: float = 22.0, disturbance_axis: str = "y",
              disturbance_kind: str = "moment") -> ExperimentConfig:
    """E4 (section 3.7): BFSC with the inlet unstart model on.

    Prevention (``recovery=False``): pitch-moment pulse :data:`E4_PREVENTION_MOMENT_LBF_FT`
    at 10.8 s for 1 s, no unstart. Recovery (``recovery=True``):
    :data:`E4_RECOVERY_MOMENT_LBF_FT`, unstart, with the recovery bounding functions
    (3.58)-(3.59) selected while unstarted, restart, tracking again. ``disturbance_lbf``
    overrides the magnitude (lbf·ft, or lbf with ``disturbance_kind="force"``; the text's
    pulses are ``disturbance_kind="force", disturbance_axis="z"`` with 500 or 2500).
    """
    if disturbance_lbf is None:
        mag = E4_RECOVERY_MOMENT_LBF_FT if recovery else E4_PREVENTION_MOMENT_LBF_FT
    else:
        mag = float(disturbance_lbf)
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
    yield "E4 prevention -5e6 ft·lbf", e4_config(False)
    yield "E4 prevention 500 lbf +z (text)", e4_config(False, 500.0, disturbance_axis="z",
                                                       disturbance_kind="force")
    yield "E4 recovery -1e7 ft·lbf", e4_config(True)
    yield "E4 recovery 2500 lbf +z (text)", e4_config(True, 2500.0, disturbance_axis="z",
                                                      disturbance_kind="force")


def _main() -> None:  # pragma: no cover - report
    """Print peaks (α, β, surface command "cmd pk" and actuator "act pk", deg), surface activity
    (total variation of the four commands "TV", deg; RMS actuator rate, deg/s), VT drop and
    unstart times of every E1-E4 case.

    Run as ``python -m ghv_ros.sim.closed_loop``."""
    print(f"{'case':42s} {'alpha min/max':>15s} {'beta min/max':>15s} {'cmd pk':>6s} {'act pk':>6s} "
          f"{'TV deg':>7s} {'rate rms':>8s} {'VT drop':>7s} {'phi pk':>6s}  unstart/restart")
    for name, cfg in _cases():
        try:
            s = run(cfg).summary()
        except DivergedError as err:
            print(f"{name:42s} DIVERGED after t = {err.t:.2f} s")
            continue
        print(f"{name:42s} {s['alpha_min_deg']:7.2f}/{s['alpha_max_deg']:6.2f} "
              f"{s['beta_min_deg']:7.2f}/{s['beta_max_deg']:6.2f} {s['surface_cmd_peak_deg']:6.1f} "
              f"{s['actuator_peak_deg']:6.1f} "
              f"{s['surface_total_variation_deg']:7.0f} {s['actuator_rate_rms_dps']:8.1f} "
              f"{s['vt_drop_fps']:7.1f} {s['phi_peak_deg']:6.1f}  "
              f"{s['unstart_time_s']}/{s['restart_time_s']}")


if __name__ == "__main__":  # pragma: no cover
    _main()
