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

Saturation (deviation, our addition; the dissertation reports that its runs never reached the
limits): on this package's truth GHV the β doublets of E1-E3 ask for more yaw acceleration
than ±30 deg of surface can give (about 26-42 deg/s² at trim, against 10·Δr of the reference
model (2.53) for a step Δr of the rate command). Clipping the minimum-norm u element-wise
turns the yaw demand into a spurious pitch moment and, with the adaptation running on the
resulting error, diverged the E1 β doublet on the earlier (aft-c.g.) vehicle. The component
therefore splits the pseudo-control of (1.9) into the part that holds the rates,
v_hold = −fv + ν, and the acceleration demand v_acc = ẏm + Kv e, and applies
u = u_hold + λ u_acc with the largest λ ∈ [0, 1] that keeps every limit
(direction-preserving: the demanded ṗ : q̇ : ṙ ratio is kept). λ = 1 whenever the printed law
is within the limits, so the law is unchanged there. If u_hold alone exceeds a limit, the
result is clipped. While λ < 1 the adaptive laws (1.14)-(1.15) are frozen: the error is then
caused by the limit, not by model error, and adapting on it wound Ŵv up within 0.3 s.
Tried and rejected on the aft-c.g. vehicle (each made E1 worse or divergent): also scaling the
sample-to-sample change for the 100 deg/s rate limit, giving the pitch demand priority over the
lateral one, and a min-max (ℓ∞) use of the null space of gv Λ̂. On the current vehicle a
weighted least-squares allocation (pitch, yaw, roll priorities, without the β̇ limit of the
position level) moved the SMSC and BFSC β extremes of the 6 deg doublet by at most 0.05 deg
and left the 10 deg ones far outside the set (SMSC −9.2 / +8.0 deg): the yaw authority, not
the allocation, limits them. ``allocation_scale`` (λ) is in the diagnostics.

Ruddervator differential limit (our addition): besides |δ| ≤ 30 deg the allocation keeps
|δt,r − δt,l| ≤ ``ruddervator_differential_limit_deg`` (28.28 deg). The truth model feeds the
ruddervator pair to the winged-cone rudder data as δRUD,eq = sin 45°·(εr − εl) and holds it at
±20 deg, the edge of the data the fits were made on (``models/ghv/aero.py``, "Deflection
range"), so a larger differential adds no yaw; 28.28 deg is that edge. Before the truth held it,
the 7th-order Cm_RUD fit beyond it upset α by 5-20 deg in the β doublets; now the limit keeps
the allocation from spending surface that does nothing (without it BFSC's 6 deg doublet reaches
β = ±4.69 deg instead of ±4.35); holding β = 10 deg takes 21.6 deg of differential
(moment balance at trim), so steady sideslip is not restricted. A model-side clamp of δRUD,eq
would be the proper fix (reported to the model's owner); the limit then costs nothing.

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
from ghv_ros.stages.deferred import DeferredDiagnostics, settle
from ghv_ros.control.adaptive_estimates import AdaptiveEstimates
from ghv_ros.control.bases import VELOCITY_BASIS_SIZE, velocity_level_basis
from ghv_ros.control.reference_model import ReferenceModel
from ghv_ros.control.tracking_ndi import TrackingNDI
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

    period_s: float = 0.01
    kv_diag: tuple = (7.5, 7.5, 7.5)
    ref_pole: float = 10.0
    gamma_lambda: float = 1e-5
    gamma_w_blocks: tuple = (1e-5, 1e-3)
    lambda0: float = 1.1
    dlambda_bound: float = 0.24
    w_bound: float = 0.05
    vt_cmd_fps: float = 5900.0
    throttle_trim: float = 0.361
    surface_limit_deg: float = 30.0
    ruddervator_differential_limit_deg: float = 28.28
    projection_epsilon: float = 0.1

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


class DirectionPreservingTrackingNDI(TrackingNDI):
    """Tracking law (1.9), (1.14)-(1.15) with the direction-preserving limit of the module
    docstring: ``limit`` rad on every control and, if ``differential_limit`` (rad) is given,
    |u[2] − u[3]| ≤ differential_limit (the ruddervator pair of the GHV)."""

    def __init__(self, *args, limit: float, differential_limit: float | None = None, **kwargs):
        super().__init__(*args, **kwargs)
        self.limit = float(limit)
        self.differential_limit = None if differential_limit is None else float(differential_limit)
        self.scale = 1.0
        rows, bounds = [np.eye(self.m)], [np.full(self.m, self.limit)]
        if self.differential_limit is not None:
            if self.m != 4:
                raise ValueError("differential_limit needs m = 4 controls (δf,r δf,l δt,r δt,l)")
            rows.append(np.array([[0.0, 0.0, 1.0, -1.0]]))
            bounds.append(np.array([self.differential_limit]))
        self._rows = np.vstack(rows)        # |rows @ u| <= bounds, element-wise
        self._bounds = np.concatenate(bounds)

    def step(self, r, x, f_hat, g, b) -> np.ndarray:
        x, f_hat, g, b = self._check_inputs(x, f_hat, g, b)
        ym, ymdot = self.reference.step(r)
        y = self.C @ x
        e = ym - y
        nu = self.estimates.nu(b)
        u_hold = self._invert(g, nu - self.C @ f_hat)                    # zero-acceleration part
        u_acc = self._invert(g, ymdot + self.K @ e)                       # demanded acceleration
        lam = self._largest_scale(u_hold, u_acc)
        u = u_hold + lam * u_acc                                          # (1.9) when lam = 1
        u_unlimited = u_hold + u_acc
        u = self._clip(u)
        self.scale = lam
        if lam >= 1.0:
            # Adaptation is frozen while the demand is scaled back (λ < 1): the error then
            # comes from the limit, not from model error, and adapting on it winds Ŵ up.
            self.estimates.advance(np.outer(b, e),                        # (1.14)
                                   -np.outer(g.T @ (self.C.T @ e), u), self.dt)  # (1.15)
        self.last = {"y": y, "ym": ym, "ymdot": ymdot, "e": e, "nu": nu, "u": u,
                     "u_unlimited": u_unlimited, "scale": lam}
        return u

    def _clip(self, u: np.ndarray) -> np.ndarray:
        """Element-wise limit, then the differential limit by moving the pair symmetrically
        about its mean (only needed when u_hold alone is outside the limits)."""
        u = np.clip(u, -self.limit, self.limit)
        if self.differential_limit is not None:
            d = u[2] - u[3]
            if abs(d) > self.differential_limit:
                mean = 0.5 * (u[2] + u[3])
                half = 0.5 * self.differential_limit * np.sign(d)
                u[2], u[3] = mean + half, mean - half
        return u

    def _largest_scale(self, u_hold: np.ndarray, u_acc: np.ndarray) -> float:
        """max λ ∈ [0, 1] with |rows @ (u_hold + λ u_acc)| ≤ bounds (0 if u_hold is out)."""
        h = self._rows @ u_hold
        a = self._rows @ u_acc
        if np.any(np.abs(h) > self._bounds):
            return 0.0
        lam = 1.0
        for hi, ai, li in zip(h, a, self._bounds):
            if ai > 0.0:
                lam = min(lam, (li - hi) / ai)
            elif ai < 0.0:
                lam = min(lam, (-li - hi) / ai)
        return max(0.0, lam)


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
