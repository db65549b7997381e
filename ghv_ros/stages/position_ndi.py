"""Position-level NDI component of the GHV two-loop controller (sections 1.4.1, 2.5, 3.6, 3.7).

The position level (1.46)-(1.47), (2.45)-(2.46), (3.53)-(3.54) is

    ẋp = fp(x) + gp(x) Λp [pd qd rd]ᵀ,   yp = [α β]ᵀ,   Λp = I3 (known, gp is kinematics)

with fp (1.50) and gp (1.51) from the assumed model (``AssumedModel6Dof.position_level``,
whose xp is ordered [φ, θ, ψ, β, α], the row order printed in (1.50)-(1.51)). The output matrix
C (2×5) picks α then β. The control u = [pd qd rd] (rad/s) is the body-rate command handed to
the velocity level.

Handling of φ: xp has five states but only yp = [α β] is controlled (1.47). The law inverts the
2×3 matrix C gp with the right pseudo-inverse (m = 3 > p = 2), i.e. the minimum-norm rate
command that produces the desired α̇, β̇; φ, θ, ψ are not fed back. This is the dissertation's
set-up ("the desired angular rates are calculated using (1.9) and the position-level subsystem
dynamics", section 1.4.1); the minimum-norm choice has zero stability-axis roll rate
p cos α + r sin α, so φ is left to drift slowly (the dissertation remarks on the induced roll
angle in sections 2.5.1 and 3.6.1).

Laws (``config.law``):

* ``"tracking"``: (1.9), (1.14)-(1.15) with K = Kp (E1);
* ``"smsc"``: (2.10), (2.15)-(2.19) with K1,p, K2,p, the constraint box (2.52), εth, εm (E2);
  ``smsc_beyond_target = "inward"`` (our option) aims the constraining mode at ym, not at the
  edge of Y, once y is beyond Y with ym inside (``control/smsc.inward_target``);
* ``"bfsc"``: (3.16), (3.19)-(3.21) with Kp, the bounding functions of (3.57) (ρα, ρβ) (E3),
  and, if ``recovery`` is enabled, the recovery set (3.58)-(3.59) used while the input flag
  ``inlet_unstarted`` is true (section 3.7.2, E4).

Output-rate limit (our addition, ``output_rate_limit_dps``, default (0, 2): β̇ only): the
desired [α̇ β̇] of every law (the bracket of (1.9), (2.10), (3.16) plus C f̂) is clipped to
±limit before the inversion (``TrackingNDI.set_output_rate_limit``). On this package's GHV the
lateral axes have about 26-42 deg/s² of yaw acceleration within the surface limits. With the
printed gains a β doublet asks for β̇ (≈ −r) of 6-15 deg/s at its edges and, through the
velocity reference model (2.53), 60-200 deg/s² of yaw acceleration; the velocity level
saturates and β reaches the constraint at several deg/s, which no law can stop within the
δ = 0.5 deg band: measured overshoots of 0.6-4.5 deg beyond ±4.5 deg, or departure.
2 deg/s keeps a full reversal of the rate command (4 deg/s of r) near the yaw acceleration
available (10·4 = 40 deg/s²); measured with it: SMSC max |β| 4.61 / 4.68 deg, BFSC 4.35 /
4.45 deg in the 6 / 10 deg doublets. Costs: the β responses are rate-limited (the E2/E3 β
doublets have 8-s halves), the tracking error to the unlimited reference model (2.56) grows
while the limit acts, and disturbances that push β faster than 2 deg/s are rejected at
that rate only. The α channel is not limited (the pitch axis has 110-120 deg/s²).

Reference model (2.56): ẏm,p = −ym,p + [αcmd βcmd]ᵀ, discretised exactly with the command held
over the sample. Its initial value is the first measured [α β] (the trim point), so a trim
start produces no transient; αcmd, βcmd are absolute angles (rad).

Thrust in fp: Assumption 5.2.2 takes the thrust as known; it depends on the throttle, set by
the VT PID of the velocity component. ``step`` accepts that throttle (the lead's ROS graph can
pass the last throttle command); if omitted the configured trim throttle is used (the thrust
term in α̇ is FTx sin α/(m VT) ≈ 5e-5 rad/s at trim, so the choice is minor).

Units: rad, rad/s, ft/s, lbf/ft². Sample time ``period_s`` (E1-E4: 0.01 s).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ghv_ros.runtime.config_io import tuned_config
from ghv_ros.runtime.parameters import config_schema, described
from ghv_ros.stages.deferred import DeferredDiagnostics, settle
from ghv_ros.control.adaptive_estimates import AdaptiveEstimates
from ghv_ros.control.bases import POSITION_BASIS_SIZE, position_level_basis
from ghv_ros.control.bfsc import BFSC
from ghv_ros.control.bounding_function import BoundingFunctionSet
from ghv_ros.control.reference_model import ReferenceModel
from ghv_ros.control.smsc import SMSC
from ghv_ros.control.tracking_ndi import TrackingNDI
from ghv_ros.models.ghv import state as sx
from ghv_ros.models.ghv.assumed_model import AssumedModel6Dof

LAWS = ("tracking", "smsc", "bfsc")

#: C (2×5) of yp = [α β] on xp = [φ, θ, ψ, β, α] (assumed-model order, see module docstring)
C_POSITION = np.array([[0.0, 0.0, 0.0, 0.0, 1.0],
                       [0.0, 0.0, 0.0, 1.0, 0.0]])

# Ghv6Dof state indices used here
_VT, _PHI, _THETA, _PSI, _BETA, _ALPHA, _H = sx.VT, sx.PHI, sx.THETA, sx.PSI, sx.BETA, sx.ALPHA, sx.H


def _check_len(name: str, value, n: int) -> tuple:
    t = tuple(float(v) for v in value)
    if len(t) != n or not all(np.isfinite(t)):
        raise ValueError(f"{name} must be {n} finite numbers; got {value!r}")
    return t


@dataclass(frozen=True)
class PositionNdiConfig:
    """Position-level parameters (defaults: E2 SMSC values of section 2.5 where they apply).

    Attributes
    ----------
    law : {"tracking", "smsc", "bfsc"}
    period_s : float
        Sample time T, s, in (0, 0.1].
    k_diag : (2,)
        Feedback gain diagonal, 1/s: Kp of (1.9) (E1: (1, 4), "as E2"), K1,p of (2.57)
        (E2: (1, 4)) or Kp of section 3.6 (E3/E4: (1, 2)). Each > 0.
    k2_diag : (2,)
        SMSC K2,p (2.57), 1/s (E2: (1, 4)). Used by "smsc" only.
    gamma_w : float
        ΓW,p = gamma_w·I5 (E2-E4: 1e-4), > 0.
    w_bound : float
        Projection bound on the norm of each column of Ŵp (rad/s per unit basis weight;
        our choice, not printed: 2.0, so that ν can reach ~0.5 rad/s with ‖bp‖ ≈ 0.26), > 0.
    constraints_deg : (6,)
        [αmax αmin δα βmax βmin δβ], deg (2.52)/(3.57): (13, −4, 0.5, 4, −4, 0.5).
    eps_th_deg : float
        εth,α = εth,β, deg (E2: 0.05), > 0.
    eps_m : float
        εm of (2.17) (E2: 0.2), in (0, 1).
    rho_alpha, rho_beta : float
        BFSC growth rates ρminα = ρmaxα, ρminβ = ρmaxβ, 1/rad² (E3: 2, 3), > 0.
    recovery : bool
        BFSC only: build the recovery bounding functions and use them while unstarted (E4).
    recovery_constraints_deg : (6,)
        [α*max α*min δ*α β*max β*min δ*β], deg (3.58): (3.4, −1, 0.5, 1, −1, 0.5).
    recovery_rho : (4,)
        [ρ*,minα ρ*,maxα ρ*,minβ ρ*,maxβ], 1/rad² (3.59): (2, 2, 2.35, 2.35).
    throttle_default : float
        Throttle used in the known-thrust terms of fp when ``step`` gets none, in [0, 1].
    projection_epsilon : float
        Projection layer thickness ε ∈ (0, 1].
    output_rate_limit_dps : (2,)
        Limit on the desired [α̇ β̇] of the law, deg/s, 0 = none (our addition, not in the
        dissertation; see the module docstring): (0, 2), i.e. β̇ only.
    smsc_beyond_target : {"threshold", "inward"}
        SMSC only: target of the constraining mode once y is beyond Y: the printed yth (2.8)
        or, with "inward", ym where ym lies further inside (``control/smsc.inward_target``).
    """

    law: str = described("tracking", "position-level law: tracking NDI (1.9), SMSC (2.57) or BFSC "
                         "(section 3.6)", choices=LAWS)
    period_s: float = described(0.01, "sample time T", "s")
    k_diag: tuple = described((1.0, 4.0), "feedback gain diagonal [α β]: Kp of (1.9), K1,p of (2.57), "
                              "Kp of section 3.6; each > 0", "1/s")
    k2_diag: tuple = described((1.0, 4.0), "SMSC gain diagonal K2,p of (2.57) [α β], each > 0 "
                               "(law smsc)", "1/s")
    gamma_w: float = described(1e-4, "adaptation gain ΓW,p = gamma_w·I5 (1.14), > 0")
    w_bound: float = described(2.0, "projection bound on the norm of each column of Ŵp (1.17), > 0",
                               "rad/s")
    constraints_deg: tuple = described((13.0, -4.0, 0.5, 4.0, -4.0, 0.5), "constraint set "
                                       "[αmax αmin δα βmax βmin δβ] (2.52)/(3.57)", "deg")
    eps_th_deg: float = described(0.05, "SMSC threshold band εth,α = εth,β (2.8), > 0", "deg")
    eps_m: float = described(0.2, "SMSC modulation band εm of (2.17), in (0, 1)")
    rho_alpha: float = described(2.0, "BFSC growth rate ρminα = ρmaxα (3.57), > 0", "1/rad²")
    rho_beta: float = described(3.0, "BFSC growth rate ρminβ = ρmaxβ (3.57), > 0", "1/rad²")
    recovery: bool = described(False, "BFSC: recovery bounding functions (3.58)-(3.59) while the "
                               "inlet is unstarted (E4)")
    recovery_constraints_deg: tuple = described((3.4, -1.0, 0.5, 1.0, -1.0, 0.5), "recovery set "
                                                "[α*max α*min δ*α β*max β*min δ*β] (3.58)", "deg")
    recovery_rho: tuple = described((2.0, 2.0, 2.35, 2.35), "recovery growth rates "
                                    "[ρ*minα ρ*maxα ρ*minβ ρ*maxβ] (3.59)", "1/rad²")
    throttle_default: float = described(0.361, "throttle of the known-thrust terms of fp when no "
                                        "throttle is given", "", 0.0, 1.0)
    projection_epsilon: float = described(0.1, "projection layer thickness ε (1.17), in (0, 1]")
    output_rate_limit_dps: tuple = described((0.0, 2.0), "limit on the law's desired [α̇ β̇], 0: none "
                                             "(our addition)", "deg/s")
    smsc_beyond_target: str = described("threshold", "SMSC: target of the constraining mode once y is "
                                        "beyond Y: the printed yth (2.8) or ym where it lies inside",
                                        choices=SMSC.BEYOND_TARGETS)

    def __post_init__(self):
        if self.law not in LAWS:
            raise ValueError(f"law = {self.law!r} must be one of {LAWS}")
        if not (0.0 < self.period_s <= 0.1):
            raise ValueError(f"period_s = {self.period_s!r} must be in (0, 0.1] s")
        for name in ("k_diag", "k2_diag"):
            v = _check_len(name, getattr(self, name), 2)
            if min(v) <= 0.0:
                raise ValueError(f"{name} = {v!r} must be > 0 (1/s)")
        for name in ("gamma_w", "w_bound", "eps_th_deg", "rho_alpha", "rho_beta"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0.0):
                raise ValueError(f"{name} = {v!r} must be finite and > 0")
        if not (0.0 < self.eps_m < 1.0):
            raise ValueError(f"eps_m = {self.eps_m!r} must be in (0, 1)")
        for name in ("constraints_deg", "recovery_constraints_deg"):
            c = _check_len(name, getattr(self, name), 6)
            if not (c[1] < 0.0 < c[0] and c[4] < 0.0 < c[3] and c[2] > 0.0 and c[5] > 0.0):
                raise ValueError(f"{name} = {c!r} must satisfy ymin < 0 < ymax and δ > 0 for "
                                 "α and β ([αmax αmin δα βmax βmin δβ], deg)")
        rr = _check_len("recovery_rho", self.recovery_rho, 4)
        if min(rr) <= 0.0:
            raise ValueError(f"recovery_rho = {rr!r} must be > 0 (1/rad²)")
        if self.recovery and self.law != "bfsc":
            raise ValueError("recovery = True needs law = 'bfsc' (section 3.7.2)")
        if not (0.0 <= self.throttle_default <= 1.0):
            raise ValueError(f"throttle_default = {self.throttle_default!r} must be in [0, 1]")
        if not (0.0 < self.projection_epsilon <= 1.0):
            raise ValueError(f"projection_epsilon = {self.projection_epsilon!r} must be in (0, 1]")
        lim = _check_len("output_rate_limit_dps", self.output_rate_limit_dps, 2)
        if min(lim) < 0.0:
            raise ValueError(f"output_rate_limit_dps = {lim!r} must be >= 0 deg/s (0 = no limit)")
        if self.smsc_beyond_target not in SMSC.BEYOND_TARGETS:
            raise ValueError(f"smsc_beyond_target = {self.smsc_beyond_target!r} must be one of "
                             f"{SMSC.BEYOND_TARGETS}")


class PositionNdiOutput(NamedTuple):
    """Body-rate command [pd qd rd] (rad/s) and diagnostics (names -> floats / 1-D arrays)."""

    body_rate_cmd: np.ndarray
    diagnostics: dict


def _box(table_deg) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(y_max, y_min, delta) in rad from [αmax αmin δα βmax βmin δβ] deg."""
    t = np.radians(np.asarray(table_deg, dtype=float)).reshape(2, 3)
    return t[:, 0], t[:, 1], t[:, 2]


class PositionNdiComponent:
    """α, β -> desired body rates, by the tracking, SMSC or BFSC law.

    Parameters
    ----------
    config : PositionNdiConfig
    assumed : AssumedModel6Dof
        The controller's (perturbed) model supplying fp, gp.
    """

    def __init__(self, config: PositionNdiConfig, assumed: AssumedModel6Dof):
        if not isinstance(config, PositionNdiConfig):
            raise ValueError("config must be a PositionNdiConfig")
        if not isinstance(assumed, AssumedModel6Dof):
            raise ValueError("assumed must be an AssumedModel6Dof")
        self.config = config
        self.assumed = assumed
        self.period_s = float(config.period_s)
        self.law = None  # built on the first sample (the reference starts at the measured y)
        self._t_last = None
        self._pending: DeferredDiagnostics | None = None

    # -- run-time tuning -----------------------------------------------------------------------
    #: Fields of ``PositionNdiConfig`` that may change between two samples (``set_gains``), per
    #: law: the error-dynamics gain (Kp, or K1,p of SMSC), SMSC's K2,p and the adaptation gain
    #: ΓW,p. Everything else (law, period, constraint boxes and bounding functions, ρ, εth, εm,
    #: projection bound and layer, the output-rate limit, recovery) defines the law's structure
    #: or its sets and needs a restart.
    TUNABLE_GAINS = {"tracking": ("k_diag", "gamma_w"),
                     "smsc": ("k_diag", "k2_diag", "gamma_w"),
                     "bfsc": ("k_diag", "gamma_w")}

    @property
    def tunable_gains(self) -> tuple[str, ...]:
        return self.TUNABLE_GAINS[self.config.law]

    def check_gains(self, **gains) -> PositionNdiConfig:
        """The configuration ``set_gains(**gains)`` would install (validated, nothing changed);
        ValueError naming the field and the allowed values otherwise."""
        return tuned_config(self.config, self.tunable_gains, gains)

    def set_gains(self, **gains) -> PositionNdiConfig:
        """Change in-flight-tunable gains between two samples; returns the new configuration.

        Effective from the next ``step``: ``k_diag`` and ``k2_diag`` act on that sample's
        body-rate command; ``gamma_w`` on that sample's adaptation update, so on the command
        from the sample after it (ν of the next sample). Ŵp and ym keep their states.
        Validated as at start-up (``check_gains``); on error nothing changes."""
        new = self.check_gains(**gains)
        settle(self._pending)  # the last sample's diagnostics, with the gains of that sample
        if self.law is not None:  # before the first sample the law is built from the config
            if "k_diag" in gains:
                self.law.set_gain(np.diag(new.k_diag))
            if "k2_diag" in gains:
                self.law.set_k2(np.diag(new.k2_diag))
            if "gamma_w" in gains:
                self.law.estimates.set_gains(gamma_w=new.gamma_w * np.eye(POSITION_BASIS_SIZE))
        self.config = new
        return new

    # -- construction ------------------------------------------------------------------------
    def _build(self, y0: np.ndarray):
        law = self._build_law(y0)
        law.set_output_rate_limit(np.radians(self.config.output_rate_limit_dps))
        return law

    def _build_law(self, y0: np.ndarray):
        c = self.config
        dt = self.period_s
        ref = ReferenceModel(-np.eye(2), np.eye(2), dt, ym0=y0)              # (2.56)
        est = AdaptiveEstimates(POSITION_BASIS_SIZE, 2, 3, c.gamma_w * np.eye(POSITION_BASIS_SIZE),
                                c.w_bound, gamma_lambda=None,              # Λp = I3 known
                                epsilon=c.projection_epsilon)
        K = np.diag(c.k_diag)
        if c.law == "tracking":
            return TrackingNDI(C_POSITION, K, ref, est, dt)
        if c.law == "smsc":
            y_max, y_min, delta = _box(c.constraints_deg)
            eps_th = np.radians(c.eps_th_deg) * np.ones(2)
            return SMSC(C_POSITION, K, np.diag(c.k2_diag), ref, est, dt, y_max, y_min, delta,
                        eps_th, c.eps_m, beyond_target=c.smsc_beyond_target)
        rho = np.array([c.rho_alpha, c.rho_beta])
        nominal = BoundingFunctionSet.from_table_deg(c.constraints_deg, rho, rho)   # (3.57)
        recovery = None
        if c.recovery:
            r = c.recovery_rho                                                     # (3.59)
            recovery = BoundingFunctionSet.from_table_deg(
                c.recovery_constraints_deg, rho_min=[r[0], r[2]], rho_max=[r[1], r[3]])  # (3.58)
        return BFSC(C_POSITION, K, ref, est, dt, nominal, recovery)

    # -- sample ----------------------------------------------------------------------------------
    def step(self, t: float, x_hat, reference, inlet_unstarted: bool = False,
             throttle: float | None = None) -> PositionNdiOutput:
        """One sample at simulated time t (s).

        Parameters
        ----------
        t : float
            Simulated time, s (must increase by ``period_s``; only checked to increase).
        x_hat : array_like, shape (12,)
            State estimate in ``Ghv6Dof.state_names`` order (ft/s, rad, rad/s, ft).
        reference : array_like, shape (2,)
            [αcmd, βcmd], rad (absolute angles).
        inlet_unstarted : bool
            True while the inlet is unstarted: BFSC with recovery uses (3.58)-(3.59).
        throttle : float, optional
            Throttle of the known thrust model (default ``config.throttle_default``).

        Returns
        -------
        PositionNdiOutput
            body_rate_cmd (3,) rad/s = [pd qd rd].
        """
        if self._t_last is not None and not t > self._t_last:
            raise ValueError(f"t = {t!r} must increase (last {self._t_last!r})")
        settle(self._pending)  # the last sample's diagnostics, before any state changes
        self._t_last = float(t)
        x = np.asarray(x_hat, dtype=float).reshape(12)
        r = np.asarray(reference, dtype=float).reshape(2)
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(r))):
            raise ValueError("x_hat and reference must be finite")
        thr = self.config.throttle_default if throttle is None else float(throttle)
        fp, gp = self.assumed.position_level(x, thr)                          # (1.50)-(1.51)
        xp = x[[_PHI, _THETA, _PSI, _BETA, _ALPHA]]
        if self.law is None:
            self.law = self._build(C_POSITION @ xp)
        qbar, _ = self.assumed.known.condition(x[_VT], x[_H])
        b = position_level_basis(qbar, x[_VT], x[_ALPHA], x[_BETA])           # (2.49)
        unstarted = bool(inlet_unstarted)
        if isinstance(self.law, BFSC):
            if unstarted and self.law.recovery is None:
                unstarted = False  # no recovery set configured: keep the nominal functions
            u = self.law.step(r, xp, fp, gp, b, unstarted=unstarted)
        else:
            u = self.law.step(r, xp, fp, gp, b)
        # computed when first read (after the node has published the command): deferred.py
        self._pending = DeferredDiagnostics(lambda: self._diagnostics(b, unstarted))
        return PositionNdiOutput(u.copy(), self._pending)

    def _diagnostics(self, b: np.ndarray, recovery_active: bool) -> dict:
        last = self.law.last
        est = self.law.estimates
        d = {
            "y": last["y"], "ym": last["ym"], "tracking_error": last["e"],
            "nu": last["nu"], "body_rate_cmd": last["u"],
            "weight_column_norms": np.linalg.norm(est.W_hat, axis=0),
            "projection_active": float(np.any(np.linalg.norm(est.W_hat, axis=0)
                                              >= np.array([bd.theta_max for bd in est.w_bounds])
                                              / np.sqrt(1.0 + self.config.projection_epsilon))),
            "euler_loop_gain": est.euler_loop_gain(b, self.period_s),
            "recovery_active": float(recovery_active),
        }
        if "m" in last:       # SMSC
            d.update(modulation=last["m"], threshold_error=last["eth"], k_sc=last["ksc"],
                     b_sc=last["bsc"])
        if "f_prime" in last:  # BFSC
            bset = self.law.active_set(recovery_active)
            d.update(f_prime=last["f_prime"], f_prime_star=last["f_prime_star"],
                     bounding_value=bset.values(last["y"]),
                     loop_gain=self.law.loop_gain(last["y"], last["ym"], last["ymdot"], recovery_active))
        return d


#: Fields the node sets itself (the stage period, the trim throttle), not parameters.
POSITION_NDI_SKIPPED = ("period_s", "throttle_default")
#: Fields tunable in flight under some law (``PositionNdiComponent.TUNABLE_GAINS``; the node
#: refuses the ones its law does not tune).
POSITION_NDI_TUNABLE = tuple(sorted(set().union(*PositionNdiComponent.TUNABLE_GAINS.values())))
POSITION_NDI_PARAMETERS = config_schema(PositionNdiConfig, skip=POSITION_NDI_SKIPPED,
                                        tunable=POSITION_NDI_TUNABLE)
