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

Both laws see the same desired output: the rate command r (the "rate_ref" input: the reference
node's body-rate profile) drives the reference model ẏm = Am ym + Bm r, discretised exactly
with r held over the sample. The continuous law tracks ym (1.4); the sampled-data law gets
y*_n = ym(nT) and y*_{n+1} = ym((n+1)T) (7.11), (7.31). The dissertation does not print the
desired trajectory's generator for chapter 7; a reference model is this project's choice
(it makes y* smooth so the one-step-ahead law (7.31) is not asked to jump a step in one
sample). Deviation, stated: the reference-model bandwidth and the continuous law's gains
for the F-16 are not in the text (the E10 files say which values are chosen here and why).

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
model uncertainty) come from a Generator seeded by ``assumed.uncertainty_seed``
(:func:`make_ghv_adapter`). The settings are parameters (:data:`SAMPLED_DATA_PARAMETERS`); the
controller of a node's parameters is :func:`sampled_data_controller`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ghv_ros.runtime.parameters import config_schema, described
from ghv_ros.control.adaptive_estimates import AdaptiveEstimates
from ghv_ros.control.bases import VELOCITY_BASIS_SIZE, velocity_level_basis
from ghv_ros.control.linear_multistep import METHODS, method
from ghv_ros.control.reference_model import ReferenceModel
from ghv_ros.control.sampled_data_ndi import SampledDataNDI
from ghv_ros.control.tracking_ndi import TrackingNDI
from ghv_ros.models.f16 import state as f16x
from ghv_ros.models.ghv import state as sx

LAWS = ("sampled_data", "continuous_zoh")
VEHICLES = ("f16", "ghv")
DEG = math.pi / 180.0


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


@dataclass(frozen=True)
class SampledDataVelocityNdiConfig:
    """Settings of :class:`SampledDataVelocityNdi` (checked at construction); every field but
    ``law``, ``period_s`` and ``throttle_trim`` is a parameter ``sampled_data.<field>`` of the
    velocity node (:data:`SAMPLED_DATA_PARAMETERS`). The defaults are those of E10 (section 7.5);
    the experiment files ``config/experiments/e10_*``, ``e11_*`` state every value they fly.

    ``law`` is ``"sampled_data"`` or ``"continuous_zoh"``; ``period_s`` the controller sample
    time T, s, in (0, 1]; ``throttle_trim`` the trim throttle, 0..1 (F-16: held; GHV: the VT
    PID's feed-forward).

    Command limits (``command_limits_deg``): with the sampled-data law the command is clipped to
    them and the stored pseudo-control v_n is replaced by the one the clipped command realises
    (7.13), so the regressor (7.18) and the adaptive algorithm (7.32) see the input actually
    applied (an extension, not in the text: the chapter-7 law has no saturation handling; an
    empty list gives the law as printed). The continuous law's command is clipped only.
    ``differential_limit_deg`` (GHV, with command limits): also |δt,r − δt,l| ≤ this, the pair
    moved symmetrically about its mean; the two-loop velocity level's limit
    (``VelocityNdiConfig.ruddervator_differential_limit_deg``: beyond 28.28 deg the equivalent
    rudder sin 45°·Δ leaves the ±20 deg grid of the winged-cone data, where the truth holds it).
    """

    vehicle: str = described("f16", "vehicle of the rate loop: f16 (E10, section 7.5: the plant's f16.* "
                             "trim and the assumed model of 7.5.1) or ghv (E11, section 7.6: the GHV 6-DOF "
                             "at the flight.* trim, assumed model perturbed with assumed.uncertainty_seed)",
                             choices=VEHICLES)
    law: str = "sampled_data"
    period_s: float = 0.1
    G: float = described(10.0, "feedback gain G of (7.13), times I3 (E10: 10, E11: 1)", "", 0.0, 1e4)
    gamma_theta: tuple = described((0.01, 1.0, 1.0), "adaptation gains Gamma_Theta,i of (7.32) of the p, q, "
                                   "r rows, each > 0 (E10: (7.53), E11: (7.54))")
    lmm: str = described("ab2", "explicit linear multistep method of the discretisation (7.8)",
                         choices=tuple(METHODS))
    eps_bar: float = described(0.1, "eps_bar of the step size (7.33), in (0, 1)", "", 0.0, 1.0)
    reference_bandwidth_rad_s: float = described(
        2.5, "lambda of the reference model dym/dt = -lambda ym + lambda r of both laws (not printed: "
        "chosen here, see the experiment files)", "1/s", 1e-3, 1e3)
    K: float = described(7.5, "continuous law: error gain K of (1.9), times I3", "1/s", 0.0, 1e4)
    gamma_w: tuple = described((1.0,), "continuous law: diagonal of Gamma_W of (1.14), one value for every "
                               "basis function or one per function, each > 0")
    w_bound: float = described(100.0, "continuous law: norm bound of each column of W_hat (projection (1.16))",
                               "", 1e-9, 1e12)
    gamma_lambda: float = described(0.01, "continuous law: Gamma_Lambda of (1.15), times I_m (0: Lambda_hat "
                                    "fixed)", "", 0.0, 1e6)
    lambda0: float = described(1.0, "continuous law: Lambda_hat(0) = lambda0 I_m", "", 0.01, 100.0)
    dlambda_bound_fraction: float = described(
        0.99, "continuous law: column-norm bound of dLambda_hat as a fraction of 1/m (Lemma B.0.1), in (0, 1)",
        "", 0.0, 1.0)
    throttle_trim: float = 0.0
    vt_hold: bool = described(True, "ghv: throttle from the VT-hold PID (section 1.4.1) sampled at T; "
                              "false: trim throttle held")
    vt_command_ft_s: float = described(math.nan, "ghv: the VT the PID holds (NaN: the VT of the first sample)",
                                       "ft/s", 1.0, 20_000.0, allow_nan=True)
    command_limits_deg: tuple = described((21.5, 25.0, 30.0), "symmetric limits of the controls in the law's "
                                          "order (f16: aileron, elevator, rudder; ghv: the four surfaces), one "
                                          "value for all or one each; empty: none, the law as printed", "deg")
    differential_limit_deg: float = described(math.nan, "ghv, with command limits: |delta_t,r - delta_t,l| "
                                              "limit (NaN: none)", "deg", 1e-3, 60.0, allow_nan=True)

    def __post_init__(self):
        self.validate()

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
        if not (self.reference_bandwidth_rad_s > 0.0 and math.isfinite(self.reference_bandwidth_rad_s)):
            raise ValueError("reference_bandwidth_rad_s must be finite and > 0 (1/s), got "
                             f"{self.reference_bandwidth_rad_s!r}")
        _diag3("K", self.K)
        gw = np.asarray(self.gamma_w, dtype=float)
        if gw.ndim != 1 or gw.size < 1 or not np.all(gw > 0.0) or not np.all(np.isfinite(gw)):
            raise ValueError(f"gamma_w must be one or more finite values > 0, got {self.gamma_w!r}")
        if not (self.w_bound > 0.0 and math.isfinite(self.w_bound)):
            raise ValueError(f"w_bound must be finite and > 0, got {self.w_bound!r}")
        if not (self.gamma_lambda >= 0.0 and math.isfinite(self.gamma_lambda)):
            raise ValueError(f"gamma_lambda must be finite and >= 0 (0: fixed), got {self.gamma_lambda!r}")
        if not (0.0 < self.dlambda_bound_fraction < 1.0):
            raise ValueError("dlambda_bound_fraction must be in (0, 1), got "
                             f"{self.dlambda_bound_fraction!r}")
        if not (0.0 <= self.throttle_trim <= 1.0):
            raise ValueError(f"throttle_trim must be in [0, 1], got {self.throttle_trim!r}")
        if not (math.isnan(self.vt_command_ft_s) or self.vt_command_ft_s > 0.0):
            raise ValueError(f"vt_command_ft_s must be > 0 ft/s or NaN, got {self.vt_command_ft_s!r}")
        lim = np.asarray(self.command_limits_deg, dtype=float)
        if lim.ndim != 1 or not np.all(lim > 0.0) or not np.all(np.isfinite(lim)):
            raise ValueError("command_limits_deg must be finite values > 0 (deg), or empty, got "
                             f"{self.command_limits_deg!r}")
        if not math.isnan(self.differential_limit_deg):
            d = float(self.differential_limit_deg)
            if self.vehicle != "ghv" or lim.size == 0:
                raise ValueError("differential_limit_deg needs vehicle 'ghv' and command_limits_deg "
                                 "(NaN: no differential limit)")
            if not (math.isfinite(d) and d > 0.0):
                raise ValueError(f"differential_limit_deg must be finite and > 0 (deg), got {d!r}")


#: The velocity node's parameters of the chapter-7 laws (``law: sampled_data | continuous_zoh``).
SAMPLED_DATA_PARAMETERS = config_schema(SampledDataVelocityNdiConfig, "sampled_data.",
                                        skip=("law", "period_s", "throttle_trim"))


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


#: The plant ``vehicle`` that each ``sampled_data.vehicle`` flies.
PLANT_VEHICLE = {"f16": "f16", "ghv": "ghv6dof"}


def check_plant_vehicle(vehicle: str, plant_vehicle: str) -> None:
    """ValueError in one line when the velocity node's ``sampled_data.vehicle`` does not match the
    plant's ``vehicle`` (the law would read another vehicle's state as its own)."""
    want = PLANT_VEHICLE[vehicle]
    if plant_vehicle != want:
        raise ValueError(f"parameter 'sampled_data.vehicle' of node 'velocity_ndi' = {vehicle!r} needs the "
                         f"plant's 'vehicle' = {want!r}; got {plant_vehicle!r}")


def law_state(vehicle: str, fields) -> np.ndarray:
    """The law's state vector from an estimate's named fields (``fields[name]`` for the names of
    ``models.ghv.state.STATE_FIELDS``: ft/s, rad, rad/s, ft): ``"f16"`` the 13-state
    ``F16Model`` vector, ``"ghv"`` the 12-state ``Ghv6Dof`` vector. North, east (and the F-16's
    engine power) are not estimated and the laws do not use them: 0. ValueError if a field the
    law uses is not finite."""
    if vehicle == "f16":
        names = ("airspeed", "alpha", "beta", "phi", "theta", "psi", "p", "q", "r")
        x = np.zeros(13)
        x[f16x.VT:f16x.R + 1] = [fields[n] for n in names]
        x[f16x.H] = fields["altitude"]
    else:
        x = np.zeros(12)
        for i, n in enumerate(sx.STATE_FIELDS):
            if n not in ("north", "east"):
                x[i] = fields[n]
    if not np.all(np.isfinite(x)):
        raise ValueError(f"state estimate has non-finite fields: {np.round(x, 6).tolist()}")
    return x


def sampled_data_controller(values: dict, law: str, period_s: float, flight: dict,
                            uncertainty_seed: int = -1) -> "SampledDataVelocityNdi":
    """The velocity node's chapter-7 controller, as the node and ``ghv sim`` build it.

    Parameters
    ----------
    values : dict
        The ``sampled_data.*`` parameter values without the prefix (fields of
        :class:`SampledDataVelocityNdiConfig` but law, period_s, throttle_trim).
    law : {"sampled_data", "continuous_zoh"}
    period_s : float
        T, s: the velocity stage's period (``period_ns / 1e9``).
    flight : dict
        f16: ``f16.vt_fps`` (ft/s), ``f16.altitude_ft`` (ft), ``f16.xcg`` (fraction of c̄), the
        plant's trim (wings level); the assumed model of 7.5.1 (inertia errors +10, +20, +20,
        +5 slug ft²). ghv: ``flight.mach``, ``flight.altitude_ft`` (ft): the assumed model
        fitted at that trim (``assumed_models_at_trim``, the plant node's trim).
    uncertainty_seed : int
        ghv: the assumed model is perturbed within Table 5.1 by a draw of this seed
        (:func:`make_ghv_adapter`); -1: unperturbed.

    The start-up history of the sampled-data law is the trim deflection; the throttle trim
    is the trim's. ValueError naming the setting that is not accepted.
    """
    from ghv_ros.runtime.config_io import config_from_params

    vehicle = values["vehicle"]
    if vehicle == "f16":
        from ghv_ros.stages.f16_plant import f16_trim

        model, trim = f16_trim(flight["f16.vt_fps"], flight["f16.altitude_ft"], flight["f16.xcg"])
        adapter = make_f16_adapter(model)
        throttle, u_trim = float(trim.u[0]), adapter.controls(trim.u[1:4])
    else:
        from ghv_ros.models.ghv.assumed_model import assumed_models_at_trim
        from ghv_ros.models.ghv.six_dof import Ghv6Dof

        trim, nominal, _, _ = assumed_models_at_trim(flight["flight.mach"], flight["flight.altitude_ft"], Ghv6Dof())
        adapter = make_ghv_adapter(nominal, max(uncertainty_seed, 0), uncertainty_seed >= 0)
        throttle, u_trim = float(trim.u[4]), trim.u[:4]
    cfg = config_from_params(SampledDataVelocityNdiConfig, values, "",
                             {"law": law, "period_s": period_s, "throttle_trim": throttle})
    return SampledDataVelocityNdi(cfg, adapter, u_trim=u_trim)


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
        lim = np.radians(np.asarray(config.command_limits_deg, dtype=float))
        if lim.size:
            if lim.size not in (1, m):
                raise ValueError(f"command_limits_deg must hold 1 or m = {m} values, got {lim.size}")
            self.u_limits = np.broadcast_to(lim, (m,)).copy()
        self.differential_limit = (None if math.isnan(config.differential_limit_deg)
                                   else math.radians(config.differential_limit_deg))
        self.u_trim = np.zeros(m) if u_trim is None else np.asarray(u_trim, dtype=float).reshape(m)
        bw = np.full(3, float(config.reference_bandwidth_rad_s))
        self.reference = ReferenceModel(-np.diag(bw), np.diag(bw), T)
        if config.law == "sampled_data":
            self.law = SampledDataNDI(np.eye(3), _diag3("G", config.G), config.gamma_theta, nb, T,
                                      lmm=method(config.lmm), eps_bar=config.eps_bar)
        else:
            gw = np.asarray(config.gamma_w, dtype=float)
            if gw.size not in (1, nb):
                raise ValueError(f"gamma_w must hold 1 or {nb} values (the basis functions), got {gw.size}")
            gw = np.broadcast_to(gw, (nb,))
            gl = None if config.gamma_lambda == 0.0 else float(config.gamma_lambda) * np.eye(m)
            est = AdaptiveEstimates(nb, 3, m, np.diag(gw), config.w_bound, gamma_lambda=gl,
                                    dlambda_bound=config.dlambda_bound_fraction / m,
                                    dlambda0=(config.lambda0 - 1.0) * np.eye(m))
            self.law = TrackingNDI(np.eye(3), _diag3("K", config.K), self.reference, est, T)
        self.pid = None
        if config.vehicle == "ghv" and config.vt_hold:
            from ghv_ros.models.ghv.vt_pid import ghv_vt_pid
            self.pid = ghv_vt_pid(config.throttle_trim, sample_time_s=T)
        self.throttle = float(config.throttle_trim)
        self.vt_command = None if math.isnan(config.vt_command_ft_s) else float(config.vt_command_ft_s)
        self.n = 0
        self.last_t = None

    def _clip(self, u) -> np.ndarray:
        """u clipped to ``u_limits`` and, if set, to the ruddervator differential limit."""
        u_c = np.clip(u, -self.u_limits, self.u_limits)
        d_lim = self.differential_limit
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
