"""Velocity-level NDI component of the GHV two-loop controller, plus the VT PID on throttle
(sections 1.4.1, 2.5, 3.6).

The velocity level (1.48)-(1.49), (2.47)-(2.48) is

    ẋv = [ṗ q̇ ṙ]ᵀ = fv(x) + gv(x) Λv δ,   yv = xv (C = I3),   δ = [δf,r δf,l δt,r δt,l] (rad)

with fv = f̂r (1.52) and gv = ĝr = Î⁻¹q̄SĤ (1.45), (1.53) from the assumed model. It always uses
the tracking law (1.9), (1.14)-(1.15) ("no constraints on the velocity-level outputs", section
2.5): u = [gv Λ̂v]† (ẏm − fv + Kv e + ν) with the right pseudo-inverse (m = 4 > p = 3), Ŵv of
the basis bv (2.50)-(2.51) and the adaptation of Λ̂v = I4 + δΛ̂v (1.15), Λ̂v(0) = 1.1·I4.
Inner reference model (2.53): ẏm,v = −10 ym,v + 10 [pd qd rd]ᵀ, started at the measured rates.

The command δ is the total deflection (the assumed moment model writes H δ with the trim
increment in C̄m,δ, see ``assumed_model``).

Surface limits (our addition; the dissertation reports that its runs never reached them): the
law is ``control/direction_preserving_ndi.DirectionPreservingTrackingNDI``, which scales the
acceleration demand so that every surface limit and the ruddervator differential limit hold and
the demanded ṗ : q̇ : ṙ ratio is kept (the printed law wherever it is within the limits);
``allocation_scale`` (λ) is in the diagnostics. Why, with the measurements:
``docs/design/direction_preserving_allocation.md``.

Euler-step check of the adaptive update (warning of ``adaptive_estimates``): one Euler step
of Ŵv changes ν by T·bvᵀΓW,v bv·e, so the discrete adaptive loop needs T·bᵀΓb well below 2.
With ΓW,v = blkdiag(1e-5·I7, 1e-3·I10) and this vehicle (thrust through the c.g., so the MT
entries of (2.50) are 0; q̄ ≈ 1474 lbf/ft²) it is 0.24 at trim (0.22 from the q̄ entry),
0.35 at α = −4.5 deg and 1.50 at α = 13.5 deg, the edge of the E2-E4 box: below 2 without
rescaling (2.50), so the units are kept as printed (ft·lbf, lbf/ft², rad, rad/s). Measured
maxima: 0.43 in E1, 1.01 in the E2/E3 10 deg α doublets. The λmax(ΓW)·‖b‖² bound of
``AdaptiveEstimates.euler_loop_gain`` is 20-90 times too pessimistic here (it multiplies
the large q̄² by the 1e-3 of the other block); both are reported (``euler_loop_gain``,
``euler_loop_gain_bound``). A thrust line off the c.g. would put MT ~ 1e5 ft·lbf into the
1e-5 block (T·Γ·MT² ~ 1e3): then MT would have to be scaled (e.g. by 1/(q̄ S c̄)) first.

VT: held by a separate PID on throttle (section 1.4), ``ghv_vt_pid`` (gains of this package),
commanded to the trim airspeed.

Units: rad, rad/s, rad/s², ft/s, lbf/ft², ft·lbf. Sample time ``period_s`` (E1-E4: 0.01 s).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from scipy.linalg import block_diag

from ghv_ros.runtime.config_io import tuned_config
from ghv_ros.runtime.parameters import ParamSpec, config_schema, described
from ghv_ros.stages.deferred import DeferredDiagnostics, settle
from ghv_ros.control.adaptive_estimates import AdaptiveEstimates
from ghv_ros.control.bases import VELOCITY_BASIS_SIZE, velocity_level_basis
from ghv_ros.control.direction_preserving_ndi import DirectionPreservingTrackingNDI
from ghv_ros.control.reference_model import ReferenceModel
from ghv_ros.models.ghv import state as sx
from ghv_ros.models.ghv.assumed_model import AssumedModel6Dof
from ghv_ros.models.ghv.vt_pid import ghv_vt_pid

_VT, _BETA, _ALPHA, _P, _Q, _R, _H = sx.VT, sx.BETA, sx.ALPHA, sx.P, sx.Q, sx.R, sx.H


@dataclass(frozen=True)
class VelocityNdiConfig:
    """Velocity-level and VT-hold parameters (defaults: section 2.5, E1-E4).

    Attributes
    ----------
    period_s : float
        Sample time T, s, in (0, 0.1].
    kv_diag : (3,)
        Kv (2.54), 1/s: (7.5, 7.5, 7.5).
    ref_pole : float
        a of ẏm,v = −a ym,v + a [pd qd rd] (2.53), 1/s: 10.
    gamma_lambda : float
        ΓΛ,v = gamma_lambda·I4 (2.5: 1e-5), > 0.
    gamma_w_blocks : (2,)
        ΓW,v = blkdiag(g1·I7, g2·I10) (2.55): (1e-5, 1e-3).
    lambda0 : float
        Λ̂v(0) = lambda0·I4 (1.54): 1.1, so δΛ̂v(0) = 0.1·I4.
    dlambda_bound : float
        Projection bound on each column norm of δΛ̂v, in (|lambda0 − 1|, 1/4) (Lemma B.0.1);
        our choice 0.24.
    w_bound : float
        Projection bound on each column norm of Ŵv (rad/s² per unit basis entry); our choice
        0.05: with the q̄ entry ≈ 1480 lbf/ft² it lets ν reach ~70 rad/s², far above any model
        error, so the bound only guards against drift.
    vt_cmd_fps : float
        Commanded total velocity of the VT PID, ft/s (> 0): the trim VT.
    throttle_trim : float
        Trim throttle fed forward by the PID, in [0, 1].
    surface_limit_deg : float
        Position limit of the direction-preserving allocation, deg (actuator limit 30), > 0.
    ruddervator_differential_limit_deg : float
        Limit on |δt,r − δt,l| in the allocation, deg, in (0, 2·surface_limit_deg]
        (2·surface_limit_deg: no extra limit); our choice 28.28, see the module docstring.
    projection_epsilon : float
        Projection layer thickness ε ∈ (0, 1].
    """

    period_s: float = described(0.01, "sample time T", "s")
    kv_diag: tuple = described((7.5, 7.5, 7.5), "feedback gain diagonal Kv [p q r] (2.54), each > 0", "1/s")
    ref_pole: float = described(10.0, "pole a of the inner reference model ẏm,v = −a ym,v + a [pd qd rd] "
                                "(2.53), > 0", "1/s")
    gamma_lambda: float = described(1e-5, "adaptation gain ΓΛ,v = gamma_lambda·I4 (1.15), > 0")
    gamma_w_blocks: tuple = described((1e-5, 1e-3), "adaptation gain ΓW,v = blkdiag(g1·I7, g2·I10) "
                                      "(2.55), each > 0")
    lambda0: float = described(1.1, "initial estimate Λ̂v(0) = lambda0·I4 (1.54)")
    dlambda_bound: float = described(0.24, "projection bound on each column norm of δΛ̂v, in "
                                     "(|lambda0 − 1|, 1/4) (Lemma B.0.1)")
    w_bound: float = described(0.05, "projection bound on each column norm of Ŵv (1.17), > 0", "rad/s²")
    vt_cmd_fps: float = described(5900.0, "commanded total velocity of the VT PID (the trim VT), > 0",
                                  "ft/s")
    throttle_trim: float = described(0.361, "trim throttle fed forward by the VT PID", "", 0.0, 1.0)
    surface_limit_deg: float = described(30.0, "position limit of the direction-preserving allocation, "
                                         "> 0", "deg")
    ruddervator_differential_limit_deg: float = described(
        28.28, "limit on |δt,r − δt,l| in the allocation, in (0, 2·surface_limit_deg]", "deg")
    projection_epsilon: float = described(0.1, "projection layer thickness ε (1.17), in (0, 1]")

    def __post_init__(self):
        if not (0.0 < self.period_s <= 0.1):
            raise ValueError(f"period_s = {self.period_s!r} must be in (0, 0.1] s")
        kv = tuple(float(v) for v in self.kv_diag)
        if len(kv) != 3 or not all(np.isfinite(kv)) or min(kv) <= 0.0:
            raise ValueError(f"kv_diag = {self.kv_diag!r} must be 3 finite numbers > 0 (1/s)")
        gw = tuple(float(v) for v in self.gamma_w_blocks)
        if len(gw) != 2 or not all(np.isfinite(gw)) or min(gw) <= 0.0:
            raise ValueError(f"gamma_w_blocks = {self.gamma_w_blocks!r} must be 2 finite numbers > 0")
        for name in ("ref_pole", "gamma_lambda", "w_bound", "vt_cmd_fps", "surface_limit_deg"):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0.0):
                raise ValueError(f"{name} = {v!r} must be finite and > 0")
        if not (abs(self.lambda0 - 1.0) < self.dlambda_bound < 0.25):
            raise ValueError(f"dlambda_bound = {self.dlambda_bound!r} must lie in "
                             f"(|lambda0 - 1| = {abs(self.lambda0 - 1.0):.3g}, 0.25) "
                             "(Λ̂v(0) inside the bound, Λ̂v invertible by Lemma B.0.1)")
        if not (0.0 <= self.throttle_trim <= 1.0):
            raise ValueError(f"throttle_trim = {self.throttle_trim!r} must be in [0, 1]")
        d = self.ruddervator_differential_limit_deg
        if not (np.isfinite(d) and 0.0 < d <= 2.0 * self.surface_limit_deg):
            raise ValueError(f"ruddervator_differential_limit_deg = {d!r} must be in "
                             f"(0, 2·surface_limit_deg = {2.0 * self.surface_limit_deg}] deg")
        if not (0.0 < self.projection_epsilon <= 1.0):
            raise ValueError(f"projection_epsilon = {self.projection_epsilon!r} must be in (0, 1]")


class VelocityNdiOutput(NamedTuple):
    """Surface command (4,) rad, throttle command (0-1) and diagnostics."""

    surfaces_rad: np.ndarray
    throttle: float
    diagnostics: dict


class VelocityNdiComponent:
    """p, q, r -> four surfaces by the tracking NDI law; VT -> throttle by the PID.

    Parameters
    ----------
    config : VelocityNdiConfig
    assumed : AssumedModel6Dof
        The controller's (perturbed) model supplying fv, gv.
    """

    def __init__(self, config: VelocityNdiConfig, assumed: AssumedModel6Dof):
        if not isinstance(config, VelocityNdiConfig):
            raise ValueError("config must be a VelocityNdiConfig")
        if not isinstance(assumed, AssumedModel6Dof):
            raise ValueError("assumed must be an AssumedModel6Dof")
        self.config = config
        self.assumed = assumed
        self.period_s = float(config.period_s)
        c = config
        g1, g2 = c.gamma_w_blocks
        self.gamma_w = block_diag(g1 * np.eye(7), g2 * np.eye(VELOCITY_BASIS_SIZE - 7))  # (2.55)
        self.vt_pid = ghv_vt_pid(c.throttle_trim, self.period_s)
        self.throttle = float(c.throttle_trim)
        self.law = None  # built at the first sample (reference starts at the measured rates)
        self._limit = np.radians(c.surface_limit_deg)
        self._t_last = None
        self._pending: DeferredDiagnostics | None = None

    def _build(self, y0: np.ndarray) -> TrackingNDI:
        c = self.config
        a = c.ref_pole
        ref = ReferenceModel(-a * np.eye(3), a * np.eye(3), self.period_s, ym0=y0)  # (2.53)
        est = AdaptiveEstimates(VELOCITY_BASIS_SIZE, 3, 4, self.gamma_w, c.w_bound,
                                gamma_lambda=c.gamma_lambda * np.eye(4),
                                dlambda_bound=c.dlambda_bound,
                                dlambda0=(c.lambda0 - 1.0) * np.eye(4),         # (1.54)
                                epsilon=c.projection_epsilon)
        diff = np.radians(c.ruddervator_differential_limit_deg)
        return DirectionPreservingTrackingNDI(
            np.eye(3), np.diag(c.kv_diag), ref, est, self.period_s, limit=self._limit,
            differential_limit=None if diff >= 2.0 * self._limit else diff)

    # -- run-time tuning -----------------------------------------------------------------------
    #: Fields of ``VelocityNdiConfig`` that may change between two samples (``set_gains``):
    #: Kv (2.54), the reference-model pole a (2.53) and the adaptation gains ΓΛ,v, ΓW,v (2.55).
    #: Everything else defines the law's structure, its sets or its start (period, projection
    #: bounds and layer, Λ̂v(0), surface limits, VT command) and needs a restart.
    TUNABLE_GAINS = ("kv_diag", "ref_pole", "gamma_lambda", "gamma_w_blocks")

    @property
    def tunable_gains(self) -> tuple[str, ...]:
        return self.TUNABLE_GAINS

    def check_gains(self, **gains) -> VelocityNdiConfig:
        """The configuration ``set_gains(**gains)`` would install (validated, nothing changed);
        ValueError naming the field and the allowed values otherwise."""
        return tuned_config(self.config, self.TUNABLE_GAINS, gains)

    def set_gains(self, **gains) -> VelocityNdiConfig:
        """Change in-flight-tunable gains between two samples; returns the new configuration.

        Effective from the next ``step``: ``kv_diag`` and ``ref_pole`` act on that sample's
        command (u uses K e and ẏm = −a ym + a r of that sample; ym itself is continued, its
        discretisation recomputed); ``gamma_lambda`` and ``gamma_w_blocks`` act on that sample's
        adaptation update, so on the command from the sample after it (ν, Λ̂v of the next
        sample). Ŵv, δΛ̂v, ym and the VT PID keep their states. Validated as at start-up
        (``check_gains``); on error nothing changes."""
        new = self.check_gains(**gains)
        settle(self._pending)  # the last sample's diagnostics, with the gains of that sample
        g1, g2 = new.gamma_w_blocks
        gamma_w = block_diag(g1 * np.eye(7), g2 * np.eye(VELOCITY_BASIS_SIZE - 7))  # (2.55)
        if self.law is not None:  # before the first sample the law is built from the config
            if "kv_diag" in gains:
                self.law.set_gain(np.diag(new.kv_diag))
            if "ref_pole" in gains:
                a = new.ref_pole
                self.law.reference.set_matrices(-a * np.eye(3), a * np.eye(3))           # (2.53)
            if "gamma_w_blocks" in gains or "gamma_lambda" in gains:
                self.law.estimates.set_gains(gamma_w=gamma_w, gamma_lambda=new.gamma_lambda * np.eye(4))
        self.gamma_w = gamma_w
        self.config = new
        return new

    def basis(self, x: np.ndarray, throttle: float) -> np.ndarray:
        """bv(x) (2.50) at the 6-DOF state x, shape (17,)."""
        qbar, _ = self.assumed.known.condition(x[_VT], x[_H])
        _, mt = self.assumed.known.thrust(throttle, qbar)
        return velocity_level_basis(mt, qbar, x[_VT], x[_P], x[_Q], x[_R], x[_ALPHA], x[_BETA])

    def step(self, t: float, x_hat, body_rate_cmd) -> VelocityNdiOutput:
        """One sample at simulated time t (s).

        Parameters
        ----------
        t : float
            Simulated time, s (must increase).
        x_hat : array_like, shape (12,)
            State estimate, ``Ghv6Dof.state_names`` order.
        body_rate_cmd : array_like, shape (3,)
            [pd qd rd] rad/s from the position level.

        Returns
        -------
        VelocityNdiOutput
            surfaces_rad (4,) [δf,r δf,l δt,r δt,l] and throttle (0-1).
        """
        if self._t_last is not None and not t > self._t_last:
            raise ValueError(f"t = {t!r} must increase (last {self._t_last!r})")
        settle(self._pending)  # the last sample's diagnostics, before any state changes
        self._t_last = float(t)
        x = np.asarray(x_hat, dtype=float).reshape(12)
        r = np.asarray(body_rate_cmd, dtype=float).reshape(3)
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(r))):
            raise ValueError("x_hat and body_rate_cmd must be finite")
        # The thrust of the known model uses the throttle currently applied (held since the
        # last sample); the PID output of this sample applies from now on.
        thr_applied = self.throttle
        fv, gv = self.assumed.velocity_level(x, thr_applied)                # (1.52)-(1.53)
        b = self.basis(x, thr_applied)
        xv = x[[_P, _Q, _R]]
        if self.law is None:
            self.law = self._build(xv)
        u = self.law.step(r, xv, fv, gv, b)                                   # (1.9), (1.14)-(1.15)
        surfaces = u.copy()
        self._vt_error = float(self.config.vt_cmd_fps - x[_VT])
        self.throttle = float(self.vt_pid.step(self.config.vt_cmd_fps, x[_VT]))
        # computed when first read (after the node has published the command): deferred.py
        self._pending = DeferredDiagnostics(lambda: self._diagnostics(b))
        return VelocityNdiOutput(surfaces, self.throttle, self._pending)

    def _diagnostics(self, b) -> dict:
        last = self.law.last
        u = last["u_unlimited"]
        est = self.law.estimates
        bounds = np.array([bd.theta_max for bd in est.w_bounds])
        norms = np.linalg.norm(est.W_hat, axis=0)
        return {
            "y": last["y"], "ym": last["ym"], "tracking_error": last["e"], "nu": last["nu"],
            "surfaces_unclipped": u.copy(),
            "saturated": float(np.any(np.abs(u) > self._limit)),
            "allocation_scale": float(last["scale"]),
            "weight_column_norms": norms,
            "projection_active": float(np.any(norms >= bounds / np.sqrt(
                1.0 + self.config.projection_epsilon))),
            "lambda_hat_diag": np.diag(est.Lambda_hat).copy(),
            "euler_loop_gain": float(self.period_s * b @ self.gamma_w @ b),
            "euler_loop_gain_bound": est.euler_loop_gain(b, self.period_s),
            "vt_error": self._vt_error,
            "throttle": self.throttle,
        }


#: Fields the node sets itself (the stage period, the trim VT and throttle), not parameters.
VELOCITY_NDI_SKIPPED = ("period_s", "vt_cmd_fps", "throttle_trim")
#: The two-loop (tracking) law's parameters.
VELOCITY_NDI_PARAMETERS = config_schema(VelocityNdiConfig, skip=VELOCITY_NDI_SKIPPED,
                                        tunable=VelocityNdiComponent.TUNABLE_GAINS)

