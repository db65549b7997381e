"""Velocity-level (body-rate) sampled-data NDI component of chapter 7, F-16 (E10) and GHV (E11).

The component tracks the body rates y = [p, q, r] (rad/s) once per controller sample T with
one of two laws:

``"sampled_data"``
    The sampled-data NDI adaptive law of chapter 7: (7.13) with the projection adaptive
    algorithm (7.31)-(7.34), second-order Adams-Bashforth by default
    (:class:`~ghv_ros.control.sampled_data_ndi.SampledDataNDI`).
``"continuous_zoh"``
    The continuous baseline tracking law (1.9)-(1.15) (:class:`~ghv_ros.control.tracking_ndi.
    TrackingNDI`) evaluated at the sample instants and held (section 7.5.2: "the values of the
    control deflections were calculated according to the continuous time control law at each
    sample time T and kept constant for the remainder of the sampling period"); its adaptive
    states are advanced once per sample.

Both laws see the same desired output: the rate command r (the "rate_ref" input, e.g.
:class:`RateTrajectory`) drives the reference model ẏm = Am ym + Bm r, discretised exactly
with r held over the sample. The continuous law tracks ym (1.4); the sampled-data law gets
y*_n = ym(nT) and y*_{n+1} = ym((n+1)T) (7.11), (7.31). The dissertation does not print the
desired trajectory's generator for chapter 7; a reference model is this project's choice
(it makes y* smooth so the one-step-ahead law (7.31) is not asked to jump a step in one
sample). Deviation, stated: the reference-model bandwidth and the continuous law's gains
for the F-16 are not in the text (see :func:`e10_config`).

Vehicles (the plant-specific pieces are in the adapters):

* F-16 (:class:`F16RateAdapter`): x is the 13-state ``F16Model`` vector; u = [δa, δe, δr]
  (7.5.1) with ``F16AssumedModel`` giving C f̂(x), C g(x) and the 16-entry basis of 7.5.1;
  throttle held at trim. ``surfaces_rad`` is in ``F16Model.input_names[1:]`` order:
  [elevator, aileron, rudder], rad.
* GHV (:class:`GhvRateAdapter`): x is the 12-state ``Ghv6Dof`` vector; u = the four surfaces
  [δf,r, δf,l, δt,r, δt,l] (rad) with the assumed velocity level fv(x), gv(x) (1.52)-(1.53)
  of ``AssumedModel6Dof`` and the basis (2.50); throttle from the VT-hold PID (section 1.4.1,
  ``ghv_vt_pid``) sampled at T, holding the initial airspeed.

Units: s, rad, rad/s, ft/s. No wall clock, no global state; the only random numbers (the GHV
model uncertainty) come from a Generator seeded by the config's ``seed``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ghv_ros.runtime.parameters import ParamSpec
from ghv_ros.control.adaptive_estimates import AdaptiveEstimates
from ghv_ros.control.bases import VELOCITY_BASIS_SIZE, velocity_level_basis
from ghv_ros.control.linear_multistep import method
from ghv_ros.control.reference_model import ReferenceModel
from ghv_ros.control.sampled_data_ndi import SampledDataNDI
from ghv_ros.control.tracking_ndi import TrackingNDI
from ghv_ros.models.f16 import state as f16x
from ghv_ros.models.ghv import state as sx
from ghv_ros.scenarios.profiles import Doublet, Step

#: The chapter-7 settings of the velocity node: E10 (F-16, section 7.5) or E11 (GHV 6-DOF, 7.6).
PRESET = ParamSpec("preset", "e10", "chapter-7 settings: e10 (F-16, section 7.5) or e11 (GHV 6-DOF, "
                   "section 7.6)", choices=("e10", "e11"))
LAWS = ("sampled_data", "continuous_zoh")
VEHICLES = ("f16", "ghv")
DEG = math.pi / 180.0


# ---------------------------------------------------------------------------------------------
# rate trajectory
# ---------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class RateTrajectory:
    """Body-rate command of E10/E11 (section 7.5.2): p doublet, q step-and-hold, r = 0.

    "a doublet command for the body-axis roll rate p and a step command and hold for the
    body-axis pitch rate q followed by a return to commanding q = 0 ... the pitch rate step
    command is given before the roll rate maneuver has been completed." The figures with
    the exact amplitudes and times did not survive the text extraction; the defaults
    (E10: ±20 deg/s roll doublet 1-3-5 s, 5 deg/s pitch step 4-7 s) are this project's
    reading of that description.

    Parameters
    ----------
    p_amplitude_rad_s : float
        Roll-rate doublet amplitude, rad/s.
    p_start_s, p_width_s : float
        Doublet start and half-width, s (+amp on [start, start+width), −amp after).
    q_amplitude_rad_s : float
        Pitch-rate step amplitude, rad/s.
    q_start_s, q_end_s : float
        Pitch-rate step on [q_start, q_end), s; must start before the doublet ends.
    """

    p_amplitude_rad_s: float = 20.0 * DEG
    p_start_s: float = 1.0
    p_width_s: float = 2.0
    q_amplitude_rad_s: float = 5.0 * DEG
    q_start_s: float = 4.0
    q_end_s: float = 7.0

    def __post_init__(self):
        for name in ("p_amplitude_rad_s", "q_amplitude_rad_s", "p_start_s", "q_start_s"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"{name} must be finite")
        if not self.p_width_s > 0.0:
            raise ValueError(f"p_width_s must be > 0 s, got {self.p_width_s!r}")
        if not self.q_end_s > self.q_start_s:
            raise ValueError(f"q_end_s must be > q_start_s = {self.q_start_s} s, got {self.q_end_s!r}")
        doublet_end = self.p_start_s + 2.0 * self.p_width_s
        if not self.q_start_s < doublet_end:
            raise ValueError(f"q_start_s must be < the end of the roll doublet ({doublet_end} s): "
                             "the pitch step starts before the roll manoeuvre ends (7.5.2)")

    def __call__(self, t: float) -> np.ndarray:
        """Command [p, q, r] at time t (s), rad/s, shape (3,)."""
        p = Doublet(self.p_amplitude_rad_s, self.p_start_s, self.p_width_s)(t)
        q = Step(self.q_amplitude_rad_s, self.q_start_s, self.q_end_s)(t)
        return np.array([p, q, 0.0])

    @property
    def end_s(self) -> float:
        """Time of the last command change, s."""
        return max(self.p_start_s + 2.0 * self.p_width_s, self.q_end_s)


#: E11 trajectory: the E10 shape and times with amplitudes scaled to the GHV at Mach 6. A
#: 5 deg/s pitch rate at VT = 5,866 ft/s is a 1 + VT q / g ≈ 17 g pull, far outside the
#: vehicle's α range (the aero data end at 12 deg), so "the same trajectory" is read as the
#: same shape: ±5 deg/s roll doublet, 0.5 deg/s pitch step (≈ 2.6 g).
E11_TRAJECTORY = RateTrajectory(p_amplitude_rad_s=5.0 * DEG, q_amplitude_rad_s=0.5 * DEG)


# ---------------------------------------------------------------------------------------------
# configuration
# ---------------------------------------------------------------------------------------------
def _diag3(name: str, value) -> np.ndarray:
    """3x3 matrix from a scalar (times I3), a 3-vector (diagonal) or a 3x3 array."""
    a = np.asarray(value, dtype=float)
    if a.ndim == 0:
        a = a * np.eye(3)
    elif a.shape == (3,):
        a = np.diag(a)
    if a.shape != (3, 3) or not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be a scalar, a 3-vector or a 3x3 matrix of finite values")
    return a


@dataclass
class SampledDataVelocityNdiConfig:
    """Settings of :class:`SampledDataVelocityNdi` (checked at construction).

    Parameters
    ----------
    vehicle : {"f16", "ghv"}
    law : {"sampled_data", "continuous_zoh"}
    period_s : float
        Controller sample time T, s, in (0, 1].
    G : float, 3-vector or 3x3
        Feedback gain G of (7.13) (E10: 10·I3, E11: I3).
    gamma_theta : 3-vector
        ΓΘ,i of (7.32), each > 0 (E10: (0.01, 1, 1) (7.53); E11: (1, 1, 1) (7.54)).
    lmm : str
        Explicit linear multistep method ("ab2" in both experiments; "euler", "ab3").
    eps_bar : float
        ε̄ of (7.33), in (0, 1).
    reference_bandwidth_rad_s : float or 3-vector
        λ of the reference model ẏm = −λ ym + λ r, 1/s, each > 0.
    K : float, 3-vector or 3x3
        Continuous law error gain K of (1.9), 1/s, symmetric positive definite.
    gamma_w : float or (nw,) vector
        ΓW of (1.14) (diagonal), > 0.
    w_bound : float
        Norm bound of each column of Ŵ (projection (1.16)).
    gamma_lambda : float or None
        ΓΛ of (1.15) (times I_m), or None to keep Λ̂ fixed.
    lambda0 : float
        Initial Λ̂ = lambda0·I_m (E1-E3: 1.1), so δΛ̂(0) = (lambda0 − 1)·I.
    dlambda_bound_fraction : float
        Column-norm bound of δΛ̂ as a fraction of 1/m (Lemma B.0.1), in (0, 1).
    throttle_trim : float
        Trim throttle, 0..1 (F-16: held; GHV: PID feed-forward).
    vt_hold : bool
        GHV only: throttle from the VT PID holding ``vt_command_ft_s``; False holds trim.
    vt_command_ft_s : float or None
        VT held by the PID, ft/s (None: the VT at the first sample).
    command_limits_rad : float, sequence of m floats, or None
        Symmetric limits of the controls (adapter order), rad. With the sampled-data law
        the command is clipped to them and the stored pseudo-control v_n is replaced by the
        one the clipped command realises (7.13), so the regressor (7.18) and the adaptive
        algorithm (7.32) see the input actually applied (an extension, not in the text: the
        chapter 7 law has no saturation handling; None gives the law as printed). The
        continuous law's command is clipped only.
    differential_limit_rad : float or None
        GHV only, with ``command_limits_rad``: also |δt,r − δt,l| ≤ this (rad), the pair
        moved symmetrically about its mean; the same limit as the two-loop velocity level
        (``VelocityNdiConfig.ruddervator_differential_limit_deg``: beyond 28.28 deg the
        equivalent rudder sin 45°·Δ leaves the ±20 deg grid of the winged-cone data, where the
        truth holds it, so more differential adds no yaw). None: no such limit.
    seed : int
        Seed of the numpy Generator (model uncertainty draws).
    """

    vehicle: str = "f16"
    law: str = "sampled_data"
    period_s: float = 0.1
    G: object = 10.0
    gamma_theta: tuple = (0.01, 1.0, 1.0)
    lmm: str = "ab2"
    eps_bar: float = 0.1
    reference_bandwidth_rad_s: object = 5.0
    K: object = 5.0
    gamma_w: object = 1.0
    w_bound: float = 100.0
    gamma_lambda: object = 0.01
    lambda0: float = 1.0
    dlambda_bound_fraction: float = 0.99
    throttle_trim: float = 0.0
    vt_hold: bool = True
    vt_command_ft_s: float | None = None
    command_limits_rad: object = None
    differential_limit_rad: float | None = None
    seed: int = 0

    def validate(self) -> None:
        """Raise ValueError naming the first out-of-range parameter."""
        if self.vehicle not in VEHICLES:
            raise ValueError(f"vehicle must be one of {VEHICLES}, got {self.vehicle!r}")
        if self.law not in LAWS:
            raise ValueError(f"law must be one of {LAWS}, got {self.law!r}")
        if not (0.0 < float(self.period_s) <= 1.0):
            raise ValueError(f"period_s must be in (0, 1] s, got {self.period_s!r}")
        _diag3("G", self.G)
        gt = np.asarray(self.gamma_theta, dtype=float)
        if gt.shape != (3,) or not np.all(gt > 0.0) or not np.all(np.isfinite(gt)):
            raise ValueError(f"gamma_theta must be 3 finite values > 0, got {self.gamma_theta!r}")
        method(self.lmm)  # raises on an unknown name
        if not (0.0 < self.eps_bar < 1.0):
            raise ValueError(f"eps_bar must be in (0, 1), got {self.eps_bar!r}")
        bw = np.broadcast_to(np.asarray(self.reference_bandwidth_rad_s, dtype=float), (3,))
        if not np.all(bw > 0.0) or not np.all(np.isfinite(bw)):
            raise ValueError("reference_bandwidth_rad_s must be finite and > 0 (1/s), got "
                             f"{self.reference_bandwidth_rad_s!r}")
        _diag3("K", self.K)
        if not (self.w_bound > 0.0 and math.isfinite(self.w_bound)):
            raise ValueError(f"w_bound must be finite and > 0, got {self.w_bound!r}")
        if self.gamma_lambda is not None and not float(self.gamma_lambda) > 0.0:
            raise ValueError(f"gamma_lambda must be > 0 or None, got {self.gamma_lambda!r}")
        if not (0.0 < self.dlambda_bound_fraction < 1.0):
            raise ValueError("dlambda_bound_fraction must be in (0, 1), got "
                             f"{self.dlambda_bound_fraction!r}")
        if not (0.0 <= self.throttle_trim <= 1.0):
            raise ValueError(f"throttle_trim must be in [0, 1], got {self.throttle_trim!r}")
        if self.vt_command_ft_s is not None and not self.vt_command_ft_s > 0.0:
            raise ValueError(f"vt_command_ft_s must be > 0 ft/s or None, got {self.vt_command_ft_s!r}")
        if self.command_limits_rad is not None:
            lim = np.atleast_1d(np.asarray(self.command_limits_rad, dtype=float))
            if lim.ndim != 1 or not np.all(lim > 0.0) or not np.all(np.isfinite(lim)):
                raise ValueError("command_limits_rad must be None or finite values > 0 (rad), "
                                 f"got {self.command_limits_rad!r}")
        if self.differential_limit_rad is not None:
            d = float(self.differential_limit_rad)
            if self.vehicle != "ghv" or self.command_limits_rad is None:
                raise ValueError("differential_limit_rad needs vehicle 'ghv' and command_limits_rad")
            if not (math.isfinite(d) and d > 0.0):
                raise ValueError(f"differential_limit_rad must be finite and > 0 (rad), got {d!r}")


def e10_config(period_s: float = 0.1, law: str = "sampled_data", **overrides) -> SampledDataVelocityNdiConfig:
    """E10 settings (section 7.5): F-16, AB2, G = 10·I3, ΓΘ = (0.01, 1, 1) (7.53).

    Trim VT = 750 ft/s, h = 20,000 ft, xcg = 0.25 c̄ and the inertia errors (+10, +20, +20,
    +5 slug ft²) belong to the plant and assumed model (:func:`make_f16_adapter`,
    ``sim.sampled_data_loop``). Not printed, chosen here: reference model ẏm = −2.5 ym + 2.5 r
    for both laws (one sample of 0.4 s is one time constant: a y* the slow sampling can
    follow; with 10 1/s the sampled-data law's one-step-ahead targets jump 98 % of a step in
    one 0.4 s sample); the continuous law keeps the section 1.4 baseline velocity gain
    K = 7.5·I3 (1/s) and ΓW = 1·I16 (the F-16 basis is O(1)), Ŵ column bound 100,
    ΓΛ = 0.01·I3, Λ̂(0) = I. With these the continuous law + ZOH is unstable at T = 0.4 s
    as in the text, but only for K ≥ 7.5·I3: K = 5·I3 is stable there with this model (the
    text found no stable gains; see ``test/test_sampled_data_closed_loop.py``).
    Command limits: the F-16 surface stops (aileron 21.5, elevator
    25, rudder 30 deg), see ``command_limits_rad`` (they are not reached at T = 0.1, 0.4 s).
    """
    base = dict(vehicle="f16", law=law, period_s=period_s, G=10.0, gamma_theta=(0.01, 1.0, 1.0),
                lmm="ab2", reference_bandwidth_rad_s=2.5, K=7.5, gamma_w=1.0, w_bound=100.0,
                gamma_lambda=0.01, lambda0=1.0,
                command_limits_rad=(21.5 * DEG, 25.0 * DEG, 30.0 * DEG))
    base.update(overrides)
    return SampledDataVelocityNdiConfig(**base)


#: |δt,r − δt,l| limit of the GHV allocations, deg: sin 45°·28.28 = 20 deg of equivalent rudder,
#: the edge of the winged-cone deflection grid (``VelocityNdiConfig`` uses the same value).
GHV_RUDDERVATOR_DIFFERENTIAL_LIMIT_DEG = 28.28

#: ΓW,v of (2.55), E2: blkdiag(1e−5·I7, 1e−3·I10), the baseline velocity-level gains.
E2_GAMMA_W_V = np.concatenate([np.full(7, 1e-5), np.full(10, 1e-3)])


def e11_config(period_s: float = 0.01, law: str = "sampled_data", **overrides) -> SampledDataVelocityNdiConfig:
    """E11 settings (section 7.6): GHV, AB2, G = I3, ΓΘ = (1, 1, 1) (7.54), basis (2.50).

    The continuous law is the E1/E2 baseline velocity level: reference model
    ẏ = −10y + 10[pd qd rd], Kv = 7.5·I3, ΓW,v = blkdiag(1e−5·I7, 1e−3·I10),
    ΓΛ,v = 1e−5·I4, Λ̂v(0) = 1.1·I4, Ŵ(0) = 0. The sampled-data law uses the same reference
    model. No input time delay (plant side). Command limits ±30 deg, the surface stops
    (``command_limits_rad``; without them some uncertainty draws wind the law up at 0.01 s),
    and |δt,r − δt,l| ≤ 28.28 deg (``differential_limit_rad``, as the two-loop velocity level;
    dropped when ``command_limits_rad=None`` is asked for, the law as printed).
    """
    base = dict(vehicle="ghv", law=law, period_s=period_s, G=1.0, gamma_theta=(1.0, 1.0, 1.0),
                lmm="ab2", reference_bandwidth_rad_s=10.0, K=7.5, gamma_w=E2_GAMMA_W_V,
                w_bound=1e3, gamma_lambda=1e-5, lambda0=1.1, command_limits_rad=30.0 * DEG,
                differential_limit_rad=GHV_RUDDERVATOR_DIFFERENTIAL_LIMIT_DEG * DEG)
    base.update(overrides)
    if base["command_limits_rad"] is None and "differential_limit_rad" not in overrides:
        base["differential_limit_rad"] = None
    return SampledDataVelocityNdiConfig(**base)


# ---------------------------------------------------------------------------------------------
# vehicle adapters: y, C f̂, C g, b and the surface mapping
# ---------------------------------------------------------------------------------------------
class F16RateAdapter:
    """F-16 rate loop of 7.5.1 from an ``F16AssumedModel``.

    Parameters
    ----------
    assumed : F16AssumedModel
        Assumed model (inertia errors and fitted Θ̂ of 7.5.1).
    """

    n_state = 13
    m = 3
    surface_names = ("elevator_rad", "aileron_rad", "rudder_rad")

    def __init__(self, assumed):
        self.assumed = assumed
        self.n_basis = 16

    def outputs(self, x) -> np.ndarray:
        """y = [p, q, r], rad/s."""
        return np.array([x[f16x.P], x[f16x.Q], x[f16x.R]], dtype=float)

    def law_inputs(self, x, throttle: float):
        """(C f̂(x) (3,), C g(x) (3, 3) per [δa, δe, δr], b(x) (16,))."""
        return self.assumed.Cf_hat(x), self.assumed.Cg(x), self.assumed.basis(x)

    @staticmethod
    def surfaces(u) -> np.ndarray:
        """[δa, δe, δr] → [elevator, aileron, rudder] (``F16Model`` input order), rad."""
        return np.array([u[1], u[0], u[2]], dtype=float)

    @staticmethod
    def controls(surfaces_rad) -> np.ndarray:
        """Inverse of :meth:`surfaces`."""
        return np.array([surfaces_rad[1], surfaces_rad[0], surfaces_rad[2]], dtype=float)

    @staticmethod
    def vt(x) -> float:
        return float(x[f16x.VT])


class GhvRateAdapter:
    """GHV velocity level (1.48)-(1.53) with the basis (2.50).

    Parameters
    ----------
    assumed : AssumedModel6Dof
        The controller's (perturbed) assumed model.
    """

    n_state = 12
    m = 4
    surface_names = ("delta_f_r", "delta_f_l", "delta_t_r", "delta_t_l")

    def __init__(self, assumed):
        self.assumed = assumed
        self.n_basis = VELOCITY_BASIS_SIZE

    def outputs(self, x) -> np.ndarray:
        return np.array([x[sx.P], x[sx.Q], x[sx.R]], dtype=float)

    def law_inputs(self, x, throttle: float):
        """(fv (3,), gv (3, 4), bv (17,)) at x with the (known) throttle."""
        x = np.asarray(x, dtype=float)
        fv, gv = self.assumed.velocity_level(x, throttle)
        qbar, _ = self.assumed.known.condition(x[sx.VT], x[sx.H])
        _, mt = self.assumed.known.thrust(throttle, qbar)
        b = velocity_level_basis(mt, qbar, x[sx.VT], x[sx.P], x[sx.Q], x[sx.R], x[sx.ALPHA], x[sx.BETA])
        return fv, gv, b

    @staticmethod
    def surfaces(u) -> np.ndarray:
        return np.asarray(u, dtype=float).reshape(4).copy()

    @staticmethod
    def controls(surfaces_rad) -> np.ndarray:
        return np.asarray(surfaces_rad, dtype=float).reshape(4).copy()

    @staticmethod
    def vt(x) -> float:
        return float(x[sx.VT])


def make_f16_adapter(model=None, inertia_errors=(10.0, 20.0, 20.0, 5.0)) -> F16RateAdapter:
    """F-16 adapter with the E10 assumed model (xcg = 0.25, inertia errors of 7.5.1)."""
    from ghv_ros.models.f16 import F16AssumedModel, F16Model
    model = F16Model(xcg=0.25) if model is None else model
    return F16RateAdapter(F16AssumedModel(model, inertia_errors=inertia_errors))


def make_ghv_adapter(assumed_nominal, seed: int, uncertain: bool = True) -> GhvRateAdapter:
    """GHV adapter; with ``uncertain`` the assumed model is perturbed within Table 5.1
    (≥ 20 % of each coefficient, Δḡ = 0.2) by a draw seeded with ``seed``."""
    if not uncertain:
        return GhvRateAdapter(assumed_nominal)
    from ghv_ros.models.ghv.assumed_model import perturbed
    seed_int = int(np.random.default_rng(seed).integers(0, 2**31 - 1))
    return GhvRateAdapter(perturbed(assumed_nominal, seed_int))


@dataclass
class GhvContext:
    """E11 pieces built once: truth model, trim, nominal assumed model (trim + fit 0.9 s measured
    here with a warm numba cache; the first use after a model edit compiles for longer)."""

    model: object
    trim: object
    assumed_nominal: object


def ghv_context(mach: float = 6.0, h_ft: float = 80_000.0) -> GhvContext:
    """GHV 6-DOF trimmed level at ``mach``, ``h_ft`` (ft) with the assumed model fitted there
    (``assumed_models_at_trim``; deterministic). The trim is the plant node's
    (``PlantComponent`` uses the same ``trim_level``)."""
    from ghv_ros.models.ghv.assumed_model import assumed_models_at_trim
    from ghv_ros.models.ghv.six_dof import Ghv6Dof
    model = Ghv6Dof()
    tr, m6, _, _ = assumed_models_at_trim(mach, h_ft, model)
    return GhvContext(model=model, trim=tr, assumed_nominal=m6)


def e11_controller(period_s: float, law: str = "sampled_data", seed: int = 0,
                   uncertain: bool = True, context: GhvContext | None = None,
                   **overrides) -> "SampledDataVelocityNdi":
    """The E11 controller as ``run_e11`` and the velocity_ndi node (``preset: e11``) build it:
    :func:`e11_config` at T = ``period_s`` (s) with the trim throttle of ``context``, the
    assumed model perturbed by :func:`make_ghv_adapter` (``seed``, ``uncertain``) and the
    trim deflections as the start-up history. ``context`` defaults to :func:`ghv_context` at
    Mach 6, 80,000 ft."""
    ctx = ghv_context() if context is None else context
    tr = ctx.trim
    cfg = e11_config(period_s, law, throttle_trim=float(tr.u[4]), seed=seed, **overrides)
    adapter = make_ghv_adapter(ctx.assumed_nominal, seed, uncertain)
    return SampledDataVelocityNdi(cfg, adapter, u_trim=tr.u[:4])


# ---------------------------------------------------------------------------------------------
# the component
# ---------------------------------------------------------------------------------------------
class SampledDataVelocityNdiOutput(NamedTuple):
    """One sample's output.

    surfaces_rad : ndarray
        F-16: [elevator, aileron, rudder]; GHV: [δf,r, δf,l, δt,r, δt,l]; rad.
    throttle : float
        Throttle command, 0..1.
    diagnostics : dict
        Names → floats / 1-D arrays (see :meth:`SampledDataVelocityNdi.step`).
    """

    surfaces_rad: np.ndarray
    throttle: float
    diagnostics: dict


class SampledDataVelocityNdi:
    """Body-rate controller sampled every ``period_s`` (chapter 7 law or the continuous law + ZOH).

    Parameters
    ----------
    config : SampledDataVelocityNdiConfig
    adapter : F16RateAdapter or GhvRateAdapter
        Vehicle pieces (must match ``config.vehicle``).
    u_trim : array_like, optional
        Controls before the first sample, in the adapter's control order (F-16 [δa, δe, δr],
        GHV the four surfaces), rad: the start-up history of the sampled-data law.
    """

    def __init__(self, config: SampledDataVelocityNdiConfig, adapter, u_trim=None):
        config.validate()
        expected = F16RateAdapter if config.vehicle == "f16" else GhvRateAdapter
        if not isinstance(adapter, expected):
            raise ValueError(f"adapter must be a {expected.__name__} for vehicle {config.vehicle!r}")
        self.config = config
        self.adapter = adapter
        self.period_s = float(config.period_s)
        T = self.period_s
        m, nb = adapter.m, adapter.n_basis
        self.u_limits = None
        if config.command_limits_rad is not None:
            lim = np.atleast_1d(np.asarray(config.command_limits_rad, dtype=float))
            if lim.size not in (1, m):
                raise ValueError(f"command_limits_rad must hold 1 or m = {m} values, got {lim.size}")
            self.u_limits = np.broadcast_to(lim, (m,)).copy()
        self.u_trim = np.zeros(m) if u_trim is None else np.asarray(u_trim, dtype=float).reshape(m)
        bw = np.broadcast_to(np.asarray(config.reference_bandwidth_rad_s, dtype=float), (3,))
        self.reference = ReferenceModel(-np.diag(bw), np.diag(bw), T)
        if config.law == "sampled_data":
            self.law = SampledDataNDI(np.eye(3), _diag3("G", config.G), config.gamma_theta, nb, T,
                                      lmm=method(config.lmm), eps_bar=config.eps_bar)
        else:
            gw = np.broadcast_to(np.asarray(config.gamma_w, dtype=float), (nb,))
            gl = None if config.gamma_lambda is None else float(config.gamma_lambda) * np.eye(m)
            est = AdaptiveEstimates(nb, 3, m, np.diag(gw), config.w_bound, gamma_lambda=gl,
                                    dlambda_bound=config.dlambda_bound_fraction / m,
                                    dlambda0=(config.lambda0 - 1.0) * np.eye(m))
            self.law = TrackingNDI(np.eye(3), _diag3("K", config.K), self.reference, est, T)
        self.pid = None
        if config.vehicle == "ghv" and config.vt_hold:
            from ghv_ros.models.ghv.vt_pid import ghv_vt_pid
            self.pid = ghv_vt_pid(config.throttle_trim, sample_time_s=T)
        self.throttle = float(config.throttle_trim)
        self.vt_command = config.vt_command_ft_s
        self.n = 0
        self.last_t = None

    def _clip(self, u) -> np.ndarray:
        """u clipped to ``u_limits`` and, if set, to the ruddervator differential limit."""
        u_c = np.clip(u, -self.u_limits, self.u_limits)
        d_lim = self.config.differential_limit_rad
        if d_lim is not None and abs(u_c[2] - u_c[3]) > d_lim:
            mean = 0.5 * (u_c[2] + u_c[3])
            half = 0.5 * float(d_lim) * np.sign(u_c[2] - u_c[3])
            u_c[2], u_c[3] = mean + half, mean - half
        return u_c

    def _limit_sampled_data(self, u, e, f_hat, g) -> bool:
        """Clip u_n to the limits and make the law's stored v_n match the clipped input.

        From (7.13), C g u + C f̂ = (G e + v)/(T β0), so the pseudo-control realised by the
        clipped command is v_c = T β0 (C g u_c + C f̂) − G e. It replaces v_n in the
        history and in φ_n (7.18), the data the next update (7.32) and the next solve (7.31)
        use. Returns True if the command was clipped.
        """
        if self.u_limits is None:
            return False
        u_c = self._clip(u)
        if np.array_equal(u_c, u):
            return False
        law = self.law
        v_c = self.period_s * law.lmm.beta[0] * (g @ u_c + f_hat) - law.G @ e
        law.apply_realised_pseudo_control(v_c)
        law.last["u"] = u_c
        return True

    def step(self, t: float, x, rate_ref) -> SampledDataVelocityNdiOutput:
        """One controller sample at simulated time t (s).

        Parameters
        ----------
        t : float
            Sample instant nT, s (must increase by ``period_s`` per call).
        x : array_like
            Measured vehicle state (F-16: 13 states; GHV: 12, ``Ghv6Dof`` order).
        rate_ref : array_like, shape (3,)
            Rate command r = [p, q, r] over [nT, (n+1)T), rad/s (reference-model input).

        Returns
        -------
        SampledDataVelocityNdiOutput
            Command held until the next sample. ``diagnostics``: ``y_rad_s`` (3,),
            ``y_star_rad_s`` (3,) the desired output at this sample, ``e_rad_s`` (3,) = y − y*,
            ``v`` (3,) pseudo-control (sampled-data) or ``nu`` (3,) adaptive signal
            (continuous), ``theta_norm`` (3,) ‖Θ̂ᵢ‖ or ``w_col_norm`` (3,) Ŵ column norms,
            ``a_n`` step-size of (7.33) (NaN at the first sample), ``u`` (m,) controls,
            ``vt_ft_s``, ``command_limited`` (1.0 when ``command_limits_rad`` clipped u;
            always present for the sampled-data law, with limits set for the continuous one).
        """
        x = np.asarray(x, dtype=float).reshape(self.adapter.n_state)
        if not np.all(np.isfinite(x)):
            raise ValueError("state x must be finite")
        r = np.asarray(rate_ref, dtype=float).reshape(3)
        if self.last_t is not None and not t > self.last_t:
            raise ValueError(f"t = {t} s must increase between samples (last {self.last_t} s)")
        self.last_t = float(t)
        ad = self.adapter
        vt = ad.vt(x)
        if self.pid is not None:
            if self.vt_command is None:
                self.vt_command = vt
            self.throttle = float(self.pid.step(self.vt_command, vt))
        f_hat, g, b = ad.law_inputs(x, self.throttle)
        y = ad.outputs(x)
        diag = {"vt_ft_s": vt, "y_rad_s": y}
        if self.config.law == "sampled_data":
            y_star = self.reference.ym.copy()
            self.reference.step(r)
            y_star_next = self.reference.ym.copy()
            u = self.law.step(y, f_hat, g, b, y_star, y_star_next,
                              u_prev=self.u_trim if self.n == 0 else None)
            clipped = self._limit_sampled_data(u, y - y_star, f_hat, g)
            u = self.law.last["u"]
            diag["command_limited"] = float(clipped)
            last = self.law.last
            diag.update(y_star_rad_s=y_star, e_rad_s=y - y_star, v=last["v"],
                        theta_norm=np.linalg.norm(self.law.theta_hat, axis=1),
                        theta_dev_norm=np.linalg.norm(self.law.theta_hat - self.law.theta_nominal,
                                                      axis=1),
                        a_n=float(last["a"]))
        else:
            u = self.law.step(r, y, f_hat, g, b)
            if self.u_limits is not None:
                u_c = self._clip(u)
                diag["command_limited"] = float(np.any(u_c != u))
                u = u_c
            last = self.law.last
            est = self.law.estimates
            diag.update(y_star_rad_s=last["ym"], e_rad_s=y - last["ym"], nu=last["nu"],
                        w_col_norm=np.linalg.norm(est.W_hat, axis=0),
                        dlambda_col_norm=np.linalg.norm(est.dLambda_hat, axis=0), a_n=math.nan)
        diag["u"] = np.asarray(u, dtype=float).copy()
        self.n += 1
        return SampledDataVelocityNdiOutput(ad.surfaces(u), self.throttle, diag)
