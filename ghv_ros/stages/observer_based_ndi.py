"""Observer-based NDI controller components of experiments E5 (chapter 4), E7 (chapter 5) and
E9 (chapter 6), ROS-free.

Each component owns the assumed model (fitted to the truth at the trim point, then perturbed
with a seeded Table 4.1 / Table 5.1 draw), the control law, the VT PID on throttle
(``ghv_vt_pid``) and the command trajectory of its experiment. ``step(t, x_meas, ...)`` is
called once per ``period_s`` with the measured state and the estimator's aerodynamic-angle
estimates (the estimators live in ``ghv_ros.estimation``); it returns the four surface
commands (rad), the throttle and a diagnostics dict.

Parameters the dissertation does not print, chosen here (documented in the configs): the
controller sample time (0.01 s), the rate limits q̄d and x̄r,d, γ of the time-varying gains
(4.115)/(5.125), VT,min, the projection bounds of Ŵ, and the experiment spans (ramp, hold and
doublet durations; the printed experiments hold ~20 s, shortened where a test says so).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np

from ghv_ros.control.bfsc import BFSC
from ghv_ros.control.bounding_function import BoundingFunctionSet
from ghv_ros.control.adaptive_estimates import AdaptiveEstimates
from ghv_ros.control.observer_based_bfsc import C_P, ObserverBasedBFSC
from ghv_ros.control.observer_based_ndi_6dof import (AeroAngleBound, EulerRateCommand,
                                                     ObserverBasedNDI6Dof, ObserverBasedRateLaw)
from ghv_ros.control.observer_based_ndi_longitudinal import ObserverBasedNDILongitudinal
from ghv_ros.control.reference_model import ReferenceModel
from ghv_ros.models.ghv.assumed_model import (TABLE_4_1, TABLE_5_1, assumed_models_at_trim,
                                              perturbed)
from ghv_ros.models.ghv.state import ALPHA, BETA, LON_H, LON_Q, LON_THETA, LON_VT, PHI, PSI, THETA, VT
from ghv_ros.models.ghv.vt_pid import ghv_vt_pid
from ghv_ros.scenarios.profiles import Doublet, RampHoldReturn, profile_rate

DEG = math.pi / 180.0
#: ΓW,v of (5.144): 1e-5 (4), 1 (7), 1e-3 (6)
GAMMA_W_5_144 = tuple([1e-5] * 4 + [1.0] * 7 + [1e-3] * 6)
#: ΓW of section 4.6: the text prints 5 values [1e-5 1e-5 1 1 1e-3] for the 6 weights of
#: (4.56); the 6th (α̂³ entry) is taken equal to the 5th, as (5.144) gives all α-power
#: entries the same gain.
GAMMA_W_4_6 = (1e-5, 1e-5, 1.0, 1.0, 1e-3, 1e-3)


def cm_delta_bar_bound_20_percent(assumed, trim_surfaces_rad) -> float:
    """20 % of the trim-deflection pitch-moment coefficient |Ĥ δ̄|/c̄ of the fitted model.

    (4.10) defines C̄m,δ as the effect of the trim deflections on Cm; the fitted model writes
    that effect as H·δ (total deflection, C̄m,δ ≈ 0, see ``assumed_model``), so the "at least
    20 % of the assumed value" rule of section 4.6 is applied to |Ĥ δ̄|/c̄ (≈ 1.75e-3 at Mach 6,
    80,000 ft → 3.5e-4). The printed absolute 0.018 is a pitch acceleration worth ~20 deg
    (19.8) of collective surface on this truth vehicle (``test_control_observer_based_
    longitudinal`` checks the number) and, through Ĉm1 = −0.063, the moment of 16 deg of α;
    the laws still track with it, with larger errors.
    """
    delta = np.asarray(trim_surfaces_rad, dtype=float).reshape(4)
    return 0.2 * abs(float(assumed.coeffs.H[1] @ delta) / assumed.known.vehicle.c_ft)


CM_DELTA_BAR_RULES = ("table", "20_percent_of_trim")


@dataclass
class ObserverBasedNdiConfig:
    """Settings of one observer-based NDI component; build with :func:`e5_config`,
    :func:`e7_config` or :func:`e9_config`.

    experiment : "E5" (chapter 4, longitudinal state [VT, θ, α, q, h]), "E7" (chapter 5) or
        "E9" (chapter 6), 6-DOF state in ``Ghv6Dof.state_names`` order.
    period_s : controller sample time, s.
    seed : seed of the Table 4.1 / 5.1 perturbation (None: the fitted model unperturbed).
    uncertainty : bounds by coefficient name (Table 4.1 / 5.1).
    cm_delta_bar_rule : "table" (ΔC̄m,δ = the printed 0.018) or "20_percent_of_trim" (ΔC̄m,δ =
        20 % of |Ĥδ̄|/c̄ ≈ 3.5e-4, see :func:`cm_delta_bar_bound_20_percent`).
    Profiles (``ghv_ros.scenarios.profiles``, offsets from trim, rad): theta_profile (E5),
    roll_profile / pitch_profile / yaw_profile (E7), alpha_doublet / beta_doublet (E9);
    doublet_reference (E9): "trim" (α command = α_trim + doublet) or "zero" (the doublet's
    value is the absolute α command while it is non-zero, α_trim otherwise: the text's trim
    is α = 0, so its 6 deg α doublet commands +6 then −6 deg).

    Not printed in the dissertation, chosen here: period_s = 0.01 s; γ = gamma_tv = 1e-3 of
    (4.115)/(5.125) (keeps Kq1, Kr1 below ~1 in the tests; with γ = 1 the conservative bounds
    a(t), Xa(t) drove Kq1 past 1e3 and the E5 loop diverged); vt_min_fps = 5000 ft/s
    (Assumption 4.2.1, trim 5866 ft/s); q̄d = 10 deg/s, x̄r,d = 20 deg/s per axis; Ŵ norm bounds
    w_bound (normalised weights: coefficient units for E5, coefficient·ft for E7/E9) and
    wp_bound; dβ is printed (1.2), dΘ = 1.4 enters only the analysis.

    E9 options (our additions, off by default: the printed law (6.8)):
    position_rate_limit_dps : (α̇, β̇) limits of the position level, deg/s, each in [0, 100]
        (0: no limit): the desired [α̇ β̇] of (6.8) is clipped before the inversion
        (``TrackingNDI.set_output_rate_limit``), as the E2/E3 position level does with
        (0, 2) (``stages/position_ndi``). E9's 6 deg β doublet file selects (0, 2).
    roll_hold_gain : kφ of the roll-angle hold in the null space of Cp gp, 1/s, in [0, 20]
        (0: φ free, the printed minimum-norm command; see ``control.observer_based_bfsc``).
        E9's 6 deg β doublet file selects 1.
    """

    experiment: str = "E7"
    period_s: float = 0.01
    seed: int | None = 0
    mach: float = 6.0
    altitude_ft: float = 80_000.0
    uncertainty: dict = field(default_factory=lambda: dict(TABLE_5_1))
    cm_delta_bar_rule: str = "table"
    delta_g_bar: float = 0.2
    gamma_tv: float = 1e-3
    vt_min_fps: float = 5000.0
    w_bound: float = 1e4
    # chapter 4
    a_q: float = -15.0
    b_q: float = 15.0
    k_q: float = 20.0
    k_theta: float = 2.0
    q_limit_rps: float = 10.0 * DEG
    gamma_w_long: tuple = GAMMA_W_4_6
    # chapters 5 and 6 (rate level)
    Am: tuple = (-15.0, -15.0, -15.0)
    Bm: tuple = (15.0, 15.0, 15.0)
    Kr: tuple = (15.0, 15.0, 15.0)
    k_phi: tuple = (5.0, 5.0, 5.0)
    rate_limit_rps: tuple = (20.0 * DEG, 20.0 * DEG, 20.0 * DEG)
    d_beta: float = 1.2
    gamma_w_rate: tuple = GAMMA_W_5_144
    xa_hat0_offset: tuple = (0.1 * DEG, 0.5 * DEG)
    xa_err0_max: tuple = (0.5 * DEG, 1.0 * DEG)
    # chapter 6 (position level)
    Apm: tuple = (-1.0, -1.0)
    Bpm: tuple = (1.0, 1.0)
    Kp: tuple = (1.0, 2.0)
    gamma_wp: float = 1e-3
    wp_bound: float = 10.0
    constraints_deg: tuple = (13.0, -4.0, 0.5, 4.0, -4.0, 0.5)
    rho: tuple = (2.0, 3.0)
    position_rate_limit_dps: tuple = (0.0, 0.0)
    roll_hold_gain: float = 0.0
    # commands (offsets from trim; rad)
    theta_profile: RampHoldReturn | None = None
    roll_profile: RampHoldReturn | None = None
    pitch_profile: RampHoldReturn | None = None
    yaw_profile: RampHoldReturn | None = None
    alpha_doublet: Doublet | None = None
    beta_doublet: Doublet | None = None
    doublet_reference: str = "trim"

    def validate(self) -> None:
        if self.experiment not in ("E5", "E7", "E9"):
            raise ValueError(f"experiment must be 'E5', 'E7' or 'E9'; got {self.experiment!r}")
        if not (1e-4 <= self.period_s <= 0.1):
            raise ValueError(f"period_s must lie in [1e-4, 0.1] s; got {self.period_s!r}")
        if self.cm_delta_bar_rule not in CM_DELTA_BAR_RULES:
            raise ValueError(f"cm_delta_bar_rule must be one of {CM_DELTA_BAR_RULES}; "
                             f"got {self.cm_delta_bar_rule!r}")
        if not (0.0 <= self.delta_g_bar < 1.0):
            raise ValueError(f"delta_g_bar must lie in [0, 1); got {self.delta_g_bar!r}")
        lim = tuple(float(v) for v in self.position_rate_limit_dps)
        if len(lim) != 2 or not all(0.0 <= v <= 100.0 for v in lim):
            raise ValueError("position_rate_limit_dps must be two limits (alpha_dot, beta_dot) "
                             f"in [0, 100] deg/s (0: no limit); got {self.position_rate_limit_dps!r}")
        if not (0.0 <= float(self.roll_hold_gain) <= 20.0):
            raise ValueError(f"roll_hold_gain must lie in [0, 20] 1/s (0: phi free); "
                             f"got {self.roll_hold_gain!r}")
        if self.experiment != "E9" and (any(lim) or float(self.roll_hold_gain) != 0.0):
            raise ValueError("position_rate_limit_dps and roll_hold_gain are options of the E9 "
                             f"position level; experiment {self.experiment!r} has none")
        if self.doublet_reference not in ("trim", "zero"):
            raise ValueError("doublet_reference must be 'trim' or 'zero'; "
                             f"got {self.doublet_reference!r}")


def e5_config(**over) -> ObserverBasedNdiConfig:
    """E5 (section 4.6): aq = −15, bq = 15, Kq = 20, Kθ = 2, ΓW of 4.6, Table 4.1, Δḡq = 0.1,
    α̂(0) − α(0) = 0.5 deg, α̃0,max = 1 deg; θ ramp to +8.5 deg (over 8 s: the text gives
    no ramp time), hold 20 s, ramp back."""
    kw = dict(experiment="E5", uncertainty=dict(TABLE_4_1), delta_g_bar=0.1, w_bound=1.0,
              theta_profile=RampHoldReturn(8.5 * DEG, 1.0, 8.0, 20.0))
    kw.update(over)
    return ObserverBasedNdiConfig(**kw)


def e7_config(**over) -> ObserverBasedNdiConfig:
    """E7 case 1 (section 5.6): Am = −15·I3, Bm = 15·I3, Kr = 15·I3, KΦ = 5·I3, ΓW (5.144),
    Table 5.1, Δḡr = 0.2, dβ = 1.2 (dΘ = 1.4 is an analysis constant, unused by the law);
    15 deg roll ramp-hold-return, then 5 deg pitch ramp-hold-return."""
    kw = dict(experiment="E7", roll_profile=RampHoldReturn(15 * DEG, 1.0, 3.0, 10.0),
              pitch_profile=RampHoldReturn(5 * DEG, 19.0, 3.0, 10.0))
    kw.update(over)
    return ObserverBasedNdiConfig(**kw)


def e9_config(**over) -> ObserverBasedNdiConfig:
    """E9 (section 6.3): Ap,m = −I2, Bp,m = I2, Av,m = −10·I3, Bv,m = 10·I3, Kp = diag(1, 2),
    Kv = diag(5, 10, 5), ΓW,p = 1e-3·I5, ΓW,v (5.144), constraints (3.57) of section 3.6
    with ρα = 2, ρβ = 3; 6 deg α doublet about trim by default. (The text's 6 deg β doublet
    with the printed law overshoots the β box, to −4.98 deg in the stand-in loop with 4 s
    halves, and is lost with 8 s halves; it is flown inside the box with the options
    ``position_rate_limit_dps = (0, 2)`` and ``roll_hold_gain = 1``, see
    ``test_control_observer_based_bfsc``.) ΔC̄m,δ defaults to the
    "20_percent_of_trim" rule: with the printed 0.018 the pitch-moment error (up to 1.3 rad/s²)
    against Kv,q = 10 leaves a pitch-rate error of several deg/s that the α loop (Kp = 1, no
    integral action) cannot hold (measured: α 7.6 deg against a 5 deg αmax)."""
    kw = dict(experiment="E9", Am=(-10.0,) * 3, Bm=(10.0,) * 3, Kr=(5.0, 10.0, 5.0),
              alpha_doublet=Doublet(6 * DEG, 1.0, 5.0), cm_delta_bar_rule="20_percent_of_trim")
    kw.update(over)
    return ObserverBasedNdiConfig(**kw)


class ObserverBasedOutput(NamedTuple):
    """Command of one sample: surfaces (4,) rad [δf,r δf,l δt,r δt,l], throttle 0-1, diagnostics."""

    surfaces_rad: np.ndarray
    throttle: float
    diagnostics: dict


class ObserverBasedNdiComponent:
    """E5 / E7 / E9 controller component (see module docstring).

    Parameters
    ----------
    config : ObserverBasedNdiConfig
    trim_and_models : tuple, optional
        (GhvTrim, AssumedModel6Dof, AssumedModelLongitudinal, FitReport) from
        ``assumed_models_at_trim`` to reuse (it costs ~1 s); computed if omitted.
    """

    def __init__(self, config: ObserverBasedNdiConfig, trim_and_models=None):
        config.validate()
        self.config = c = config
        self.period_s = c.period_s
        tr, m6, ml, _ = (assumed_models_at_trim(c.mach, c.altitude_ft)
                         if trim_and_models is None else trim_and_models)
        self.trim = tr
        self.vt_cmd_fps = float(tr.x[VT])
        base = ml if c.experiment == "E5" else m6
        self.uncertainty = dict(c.uncertainty)
        if "Cm_delta_bar" in self.uncertainty and c.cm_delta_bar_rule == "20_percent_of_trim":
            self.uncertainty["Cm_delta_bar"] = cm_delta_bar_bound_20_percent(base, tr.u[:4])
        self.assumed = base if c.seed is None else perturbed(
            base, int(c.seed), magnitudes=self.uncertainty, delta_g_bar=c.delta_g_bar)
        self.pid = ghv_vt_pid(float(tr.u[4]), c.period_s)
        self.throttle = float(tr.u[4])
        T = c.period_s
        alpha_t, beta_t = float(tr.x[ALPHA]), float(tr.x[BETA])
        if c.experiment == "E5":
            self.law = ObserverBasedNDILongitudinal(
                self.assumed, self.uncertainty, c.a_q, c.b_q, c.k_q, c.k_theta, c.q_limit_rps,
                c.gamma_w_long, c.w_bound, c.gamma_tv, c.delta_g_bar, c.vt_min_fps,
                alpha_t + c.xa_hat0_offset[1], c.xa_err0_max[1], T)
            return
        v = self.assumed.known.vehicle
        bound = AeroAngleBound(self.assumed.coeffs, self.uncertainty, c.vt_min_fps, c.d_beta,
                               v.mass_slug, v.S_ft2,
                               [beta_t + c.xa_hat0_offset[0], alpha_t + c.xa_hat0_offset[1]],
                               c.xa_err0_max, T)
        rate = ObserverBasedRateLaw(self.assumed, self.uncertainty, np.diag(c.Am), np.diag(c.Bm),
                                    np.diag(c.Kr), c.gamma_w_rate, c.w_bound, c.gamma_tv,
                                    c.delta_g_bar, bound, T)
        if c.experiment == "E7":
            self.law = ObserverBasedNDI6Dof(
                EulerRateCommand(np.diag(c.k_phi), c.rate_limit_rps, T), rate)
            return
        bset = BoundingFunctionSet.from_table_deg(c.constraints_deg, rho_min=c.rho,
                                                  rho_max=c.rho)
        est = AdaptiveEstimates(5, 2, 3, c.gamma_wp * np.eye(5), c.wp_bound)
        ref = ReferenceModel(np.diag(c.Apm), np.diag(c.Bpm), T, ym0=[alpha_t, beta_t])
        pos = BFSC(C_P, np.diag(c.Kp), ref, est, T, bset)
        if any(float(v) > 0.0 for v in c.position_rate_limit_dps):   # else: (6.8) as printed
            pos.set_output_rate_limit(np.radians(c.position_rate_limit_dps))
        self.law = ObserverBasedBFSC(pos, rate, roll_hold_gain=c.roll_hold_gain)

    # -- commands -------------------------------------------------------------------------
    def command(self, t: float):
        """The experiment's command at t: E5 (θ*d, θ̇*d); E7 (Φ*d (3,), Φ̇*d (3,));
        E9 [αcmd, βcmd] rad. Offsets are added to the trim attitude / aero angles."""
        c, x0 = self.config, self.trim.x

        def value_rate(profile):
            return (0.0, 0.0) if profile is None else (profile(t), profile_rate(profile, t))

        if c.experiment == "E5":
            v, r = value_rate(c.theta_profile)
            return float(x0[THETA]) + v, r
        if c.experiment == "E7":
            ph, th = value_rate(c.roll_profile), value_rate(c.pitch_profile)
            ps = value_rate(c.yaw_profile)
            return (np.array([x0[PHI] + ph[0], x0[THETA] + th[0], x0[PSI] + ps[0]]),
                    np.array([ph[1], th[1], ps[1]]))
        a = c.alpha_doublet(t) if c.alpha_doublet else 0.0
        b = c.beta_doublet(t) if c.beta_doublet else 0.0
        if c.doublet_reference == "zero":
            return np.array([a if a != 0.0 else x0[ALPHA], b if b != 0.0 else x0[BETA]])
        return np.array([x0[ALPHA] + a, x0[BETA] + b])

    def step(self, t: float, x_meas, alpha_hat: float, beta_hat: float = 0.0,
             rates_hat=None, command=None) -> ObserverBasedOutput:
        """One controller sample at simulated time t (s).

        Parameters
        ----------
        x_meas : array_like
            Measured state: (5,) ``GhvLongitudinal`` order for E5, (12,) ``Ghv6Dof`` order
            otherwise (the α, β entries are not used).
        alpha_hat, beta_hat : float
            Estimated aerodynamic angles, rad (β̂ unused for E5).
        rates_hat : float or array_like (3,), optional
            Estimator rate state (q̂ for E5, x̂r otherwise) for the adaptive laws.
        command : optional
            Overrides :meth:`command` (same format).
        """
        x = np.asarray(x_meas, dtype=float)
        cmd = self.command(t) if command is None else command
        # VT PID first: the law's known thrust uses the throttle held over this sample
        self.throttle = throttle = self.pid.step(self.vt_cmd_fps, float(x[VT]))
        c = self.config
        if c.experiment == "E5":
            u = self.law.step(cmd[0], cmd[1], x[LON_VT], x[LON_THETA], x[LON_Q], x[LON_H], alpha_hat, throttle,
                              None if rates_hat is None else float(rates_hat))
        elif c.experiment == "E7":
            u = self.law.step(cmd[0], cmd[1], x, beta_hat, alpha_hat, throttle, rates_hat)
        else:
            u = self.law.step(cmd, x, beta_hat, alpha_hat, throttle, rates_hat)
        diag = {k: (np.asarray(v, dtype=float) if np.ndim(v) else float(v))
                for k, v in self.law.last.items()}
        return ObserverBasedOutput(np.asarray(u, dtype=float), self.throttle, diag)
