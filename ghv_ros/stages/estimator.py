"""Estimator component of the observer-based experiments E5, E7, E9 (ROS-free).

Wraps what gives the chapter 4-6 laws their aerodynamic-angle estimates, as the in-process
loops (``ghv_ros.sim.observer_loops``) and the estimator node both run it:

``"observer"``  the nonlinear observer of section 4.4 (longitudinal, gains D.1) or 5.4
                (6-DOF, gains D.2), ``ghv_ros.estimation``;
``"enkf"``      the EnKF of (4.133)-(4.137), N = 100 members by default;
``"truth"``     the true α, β (the laws' perfect-information baseline);
``"standin"``   a test device: α̂ = α + 0.5 deg e^(−t/1 s) + n, β̂ likewise with 0.1 deg, n
                white (σ 0.05 / 0.02 deg) (``observer_loops`` module docstring).

Inputs per sample t_k = k·T (the ``observer_loops`` module docstring): the sensor sample
y(t_k); the surface command applied to the plant over [t_{k−1}, t_k), i.e. the law's command
of sample k − 1 − n_d (n_d = ``input_delay_samples``: the plant applies each command n_d
samples late); the throttle of sample k − 1 (no input delay); and the law's adaptive term
ν = Ŵᵀb(xc) of (4.59) / (5.60) (and ν2, its α̂-dependent part) of sample k − 1 − n_d, so that
the estimator's rate prediction is the law's own f̂ + ĝu − ν ((4.86) / (5.87)).
:class:`AppliedInputHistory` keeps those samples: push the law's output of sample k − 1,
then read what applies at t_k.

The estimator is built on the law component (:class:`~ghv_ros.stages.observer_based_ndi.
ObserverBasedNdiComponent`): its assumed model, uncertainty bounds, Δḡ, VT,min, dβ, period,
the initial estimate α̂(0) = α(0) + offset (β̂ likewise) and α̃0,max.

Units: ft/s, rad, rad/s, ft; state layout of the estimates: ``Ghv6Dof.state_names`` (12,).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ghv_ros.runtime.parameters import ParamSpec, config_schema, described
from ghv_ros.models.ghv.state import ALPHA, BETA, BODY_RATES, FLIGHT_STATES, Q, STATE_FIELDS, THETA, VT

DEG = math.pi / 180.0
ESTIMATORS = ("truth", "observer", "enkf", "standin")
MODELS = ("longitudinal", "six_dof")
NU_CHOICES = ("nu", "nu1", "none")
#: The estimator node's kind (``standin`` is an in-process test double, not a node choice).
ESTIMATOR_KIND = ParamSpec("estimator", "truth", "estimator: truth pass-through, nonlinear observer "
                           "(sections 4.4 / 5.4) or EnKF (4.133)-(4.137)", choices=("truth", "observer", "enkf"))
#: The estimator's model (observer and EnKF): longitudinal (E5) or 6-DOF (E7, E9).
ESTIMATOR_MODEL = ParamSpec("model", "longitudinal", "estimator model: longitudinal (E5) or six_dof "
                            "(E7, E9)", choices=MODELS)
#: stand-in estimator: initial errors (β, α) and white-noise σ (β, α), rad
STANDIN_ERR0 = np.array([0.1, 0.5]) * DEG
STANDIN_SIGMA = np.array([0.02, 0.05]) * DEG
#: Ghv6Dof indices of the filter state: longitudinal [VT, θ, α, q], 6-DOF [VT, Φ, β, α, p, q, r]
FILTER_INDEX = {"longitudinal": (VT, THETA, ALPHA, Q),
                "six_dof": tuple(range(FLIGHT_STATES.start, FLIGHT_STATES.stop))}
STATE_NAMES = STATE_FIELDS


@dataclass(frozen=True)
class EstimatorConfig:
    """Estimator settings (every field a parameter of the estimator node).

    estimator : one of :data:`ESTIMATORS`.
    model : "longitudinal" (E5) or "six_dof" (E7, E9); must match the law's experiment.
    experiment : "E5", "E7" or "E9": the EnKF's printed Qf / Rf of that experiment.
    gains : observer gains preset ("" : the printed Appendix D gains, "D1" / "D2").
    gamma : γ of (4.113)-(4.115) / (5.123)-(5.125) in the observer; < 0: the law's γ.
    use_nu : pass the law's ν ("nu"), only ν1 ("nu1") or nothing ("none") to the estimator.
    input_delay_samples : n_d, the plant's input delay in controller samples (0.01 s / T = 1).
    noise_case : "low" or "high": which printed Qf / Rf (E9 has one case).
    sigma_vt_fps, sigma_rate_dps : the sensors' 1-σ, used as the EnKF's Rf of VT and the rates.
    enkf_qf_variant : "consistent" or "printed" (``enkf.experiment_noise``).
    enkf_qf, enkf_rf : diagonal overrides, internal units per sample (empty: the printed ones).
    enkf_qf_scale : multiplies Qf.
    enkf_members : ensemble size N.
    enkf_seed, standin_seed : seeds of the EnKF's and the stand-in's random streams.
    """

    estimator: str = "truth"
    model: str = "longitudinal"
    experiment: str = "E5"
    gains: str = described("", "observer gains: '' the printed Appendix D gains of the model (D.1 "
                           "longitudinal, D.2 6-DOF), or a name: D1, D1_sign_adapted (longitudinal), D2, "
                           "D2_sign_adapted (6-DOF)", choices=("", "D1", "D1_sign_adapted", "D2", "D2_sign_adapted"))
    gamma: float = described(-1.0, "gamma of (4.113)-(4.115) / (5.123)-(5.125) in the observer (< 0: the "
                             "law's observer_based.gamma_tv)", "", -1.0, 1e3)
    use_nu: str = described("nu", "what of the law's adaptive term the estimator gets: nu (4.59) / (5.60), "
                            "nu1 only (its alpha_hat-independent part), or none", choices=NU_CHOICES)
    input_delay_samples: int = described(1, "the plant's input delay in controller samples (0.01 s / T)", "",
                                         0, 100)
    noise_case: str = described("low", "which printed EnKF Qf / Rf: the low or the high noise case (E9 has "
                                "one)", choices=("low", "high"))
    sigma_vt_fps: float = described(7.07, "VT sensor 1-sigma, the EnKF's Rf of VT", "ft/s", 0.0, 1e3)
    sigma_rate_dps: float = described(0.1, "rate sensor 1-sigma, the EnKF's Rf of p, q, r", "deg/s", 0.0, 100.0)
    enkf_qf_variant: str = described("consistent", "EnKF Qf: consistent ((5.145) units for every "
                                     "experiment) or printed (enkf.experiment_noise)",
                                     choices=("consistent", "printed"))
    enkf_qf: tuple = ()
    enkf_rf: tuple = ()
    enkf_qf_scale: float = described(1.0, "multiplies the EnKF's Qf", "", 0.0, 1e6)
    enkf_members: int = described(100, "EnKF ensemble size N (text: 100)", "", 1, 100_000)
    enkf_seed: int = described(3, "seed of the EnKF's random stream", "", 0, 2**62)
    standin_seed: int = 11

    def __post_init__(self) -> None:
        for name, allowed in (("estimator", ESTIMATORS), ("model", MODELS), ("use_nu", NU_CHOICES),
                              ("experiment", ("E5", "E7", "E9")), ("noise_case", ("low", "high")),
                              ("enkf_qf_variant", ("consistent", "printed"))):
            if getattr(self, name) not in allowed:
                raise ValueError(f"{name} = {getattr(self, name)!r} must be one of {list(allowed)}")
        if (self.model == "longitudinal") != (self.experiment == "E5"):
            raise ValueError(f"model = {self.model!r} does not fit experiment {self.experiment!r} "
                             "(E5: longitudinal; E7, E9: six_dof)")
        if not (0 <= self.input_delay_samples <= 100):
            raise ValueError(f"input_delay_samples = {self.input_delay_samples!r} must be in [0, 100]")
        for name in ("sigma_vt_fps", "sigma_rate_dps", "enkf_qf_scale"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0.0):
                raise ValueError(f"{name} = {v!r} must be finite and >= 0")
        if not (1 <= self.enkf_members <= 100_000):
            raise ValueError(f"enkf_members = {self.enkf_members!r} must be in [1, 100000]")
        n = len(FILTER_INDEX[self.model])
        for name in ("enkf_qf", "enkf_rf"):
            v = getattr(self, name)
            if len(v) not in (0, n):
                raise ValueError(f"{name} must be empty or have {n} entries (the {self.model} filter state)")


#: EstimatorConfig fields that are not node parameters: the kind, model and experiment come from
#: ``estimator``, ``model`` and the law's ``observer_based.preset``; the Qf / Rf overrides and the
#: stand-in are for in-process callers.
ESTIMATOR_CONFIG_SKIP = ("estimator", "model", "experiment", "enkf_qf", "enkf_rf", "standin_seed")
#: The estimator node's parameters with ``estimator: observer | enkf``.
ESTIMATOR_CONFIG_PARAMETERS = config_schema(EstimatorConfig, skip=ESTIMATOR_CONFIG_SKIP)


class EstimatorOutput(NamedTuple):
    """One estimate: x̂ (12,) Ghv6Dof order; the estimator's rate states (q̂ for the
    longitudinal model, [p̂, q̂, r̂] for the 6-DOF one; None for truth / standin); the EnKF's
    covariance of its filter state (None for the others)."""

    x_hat: np.ndarray
    rates_hat: object
    covariance: np.ndarray | None


class AppliedInputHistory:
    """What the estimator is given at t_k from the law's past outputs (module docstring)."""

    def __init__(self, n_delay: int, surfaces0, throttle0: float, n_w: int) -> None:
        self.n_delay = int(n_delay)
        z = np.zeros(n_w)
        self._hist = [(np.asarray(surfaces0, float).copy(), float(throttle0), z, z)] * (self.n_delay + 1)

    def push(self, surfaces, throttle: float, nu, nu2) -> None:
        """The law's output of the latest sample (k − 1 when t_k is estimated next)."""
        self._hist = self._hist[1:] + [(np.asarray(surfaces, float).copy(), float(throttle),
                                        np.atleast_1d(np.asarray(nu, float)).copy(),
                                        np.atleast_1d(np.asarray(nu2, float)).copy())]

    def applied(self):
        """(surfaces of sample k − 1 − n_d, throttle of k − 1, ν and ν2 of k − 1 − n_d)."""
        s, _, nu, nu2 = self._hist[-1 - self.n_delay]
        return s, self._hist[-1][1], nu, nu2


class EstimatorComponent:
    """truth / observer / EnKF / stand-in behind one ``step`` (module docstring).

    Parameters
    ----------
    config : EstimatorConfig
    law : ObserverBasedNdiComponent whose assumed model and bounds the estimator uses.
    x0 : initial truth state (12,), Ghv6Dof order (the trim the plant starts from).
    gains_override : optional observer gain array (Python callers; replaces ``config.gains``).
    """

    def __init__(self, config: EstimatorConfig, law, x0, gains_override=None) -> None:
        c = config
        self.config = c
        self.kind = c.estimator
        self.six = c.model == "six_dof"
        if (law.config.experiment != "E5") != self.six:
            raise ValueError(f"estimator model {c.model!r} does not fit the law of {law.config.experiment}")
        self.idx = list(FILTER_INDEX[c.model])
        cfgc = law.config
        x0 = np.asarray(x0, float)
        xa0 = np.array([x0[BETA], x0[ALPHA]]) + np.asarray(cfgc.xa_hat0_offset)  # [β̂(0), α̂(0)]
        self.xa0 = xa0
        gamma = cfgc.gamma_tv if c.gamma < 0.0 else float(c.gamma)
        sv, sw = c.sigma_vt_fps, c.sigma_rate_dps * DEG
        gains = gains_override if gains_override is not None else (c.gains or ("D2" if self.six else "D1"))
        self.state_names: tuple[str, ...] = ()
        # each estimator's module is imported when it is chosen (a truth run imports none)
        if self.kind == "observer":
            if self.six:
                from ghv_ros.estimation.six_dof_observer import SixDofObserver, SixDofObserverConfig

                self.est = SixDofObserver(SixDofObserverConfig(
                    gains=gains, gamma=gamma, xa0_rad=tuple(xa0),
                    xa_tilde0_max_rad=tuple(cfgc.xa_err0_max), vt_min_fps=cfgc.vt_min_fps,
                    d_beta=cfgc.d_beta, delta_g_bar=cfgc.delta_g_bar,
                    bounds=dict(law.uncertainty), period_s=cfgc.period_s,
                    h_ft=cfgc.altitude_ft), law.assumed)
            else:
                from ghv_ros.estimation.longitudinal_observer import (LongitudinalObserver,
                                                                      LongitudinalObserverConfig)

                self.est = LongitudinalObserver(LongitudinalObserverConfig(
                    gains=gains, gamma=gamma, alpha0_rad=float(xa0[1]),
                    alpha_tilde0_max_rad=float(cfgc.xa_err0_max[1]),
                    vt_min_fps=cfgc.vt_min_fps, delta_g_bar=cfgc.delta_g_bar,
                    bounds=dict(law.uncertainty), period_s=cfgc.period_s,
                    h_ft=cfgc.altitude_ft), law.assumed)
        elif self.kind == "enkf":
            from ghv_ros.estimation.enkf import EnkfConfig, EnsembleKalmanFilter, experiment_noise

            qf, rf = experiment_noise(c.experiment, c.noise_case, qf_variant=c.enkf_qf_variant)
            if not self.six:
                rf[0], rf[2] = sv * sv, sw * sw
            else:
                rf[0], rf[4:7] = sv * sv, sw * sw
            qf = np.asarray(c.enkf_qf, float) if len(c.enkf_qf) else qf
            rf = np.asarray(c.enkf_rf, float) if len(c.enkf_rf) else rf
            qf = qf * float(c.enkf_qf_scale)
            x_init = x0[self.idx].copy()
            if self.six:
                x_init[4:6] = xa0
                p0 = np.array([sv, 1e-4, 1e-4, 1e-4, *cfgc.xa_err0_max, sw, sw, sw])
            else:
                x_init[2] = xa0[1]
                p0 = np.array([sv, 1e-4, cfgc.xa_err0_max[1], sw])
            p0 = np.maximum(p0, 1e-6)
            self.est = EnsembleKalmanFilter(EnkfConfig(
                model=c.model, qf=qf, rf=rf, x0=x_init, p0_std=p0, n_members=int(c.enkf_members),
                period_s=cfgc.period_s, h_ft=cfgc.altitude_ft, seed=int(c.enkf_seed)),
                law.assumed.coeffs, law.assumed.known.vehicle)
            self.state_names = tuple(STATE_NAMES[i] for i in self.idx)
        elif self.kind == "standin":
            self.rng = np.random.default_rng(int(c.standin_seed))

    def history(self, trim_surfaces, trim_throttle: float) -> AppliedInputHistory:
        """The applied-input history of this estimator, started at the trim input."""
        return AppliedInputHistory(self.config.input_delay_samples, trim_surfaces, trim_throttle,
                                   3 if self.six else 1)

    def step(self, t: float, measurement: dict, surfaces_applied, throttle_applied: float,
             nu=None, nu2=None, truth_x=None) -> EstimatorOutput:
        """One estimate at t (s). ``measurement``: sensor channels (``SensorModel.measure``);
        ``nu``, ``nu2``: the law's ν, ν2 of the delayed sample (scalar for E5, (3,) else);
        ``truth_x``: the true state (12,) (truth / standin only)."""
        if self.kind in ("truth", "standin"):
            if truth_x is None:
                raise ValueError(f"estimator {self.kind!r} needs the true state")
            x = np.asarray(truth_x, float).copy()
            if self.kind == "standin":
                err = STANDIN_ERR0 * math.exp(-t / 1.0) + self.rng.standard_normal(2) * STANDIN_SIGMA
                x[BETA] += err[0] if self.six else 0.0
                x[ALPHA] += err[1]
            return EstimatorOutput(x, None, None)
        u_applied = (np.asarray(surfaces_applied, float), float(throttle_applied))
        use = self.config.use_nu
        if not self.six:
            nu = None if nu is None else float(np.atleast_1d(nu)[0])
            nu2 = None if nu2 is None else float(np.atleast_1d(nu2)[0])
        if self.kind == "observer":
            kw = {} if use == "none" else {"nu": nu, "nu2": nu2}
            out = self.est.step(t, measurement, u_applied, **kw)
            rates = out.x_hat[BODY_RATES] if self.six else float(out.x_hat[Q])
            return EstimatorOutput(out.x_hat, rates, None)
        out = self.est.step(t, measurement, u_applied, nu=None if use == "none" else nu)
        rates = out.x_hat[BODY_RATES] if self.six else float(out.x_hat[Q])
        return EstimatorOutput(out.x_hat, rates, self.est.covariance())
