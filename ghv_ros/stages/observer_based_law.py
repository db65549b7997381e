"""The observer-based experiments' run parameters and the law component built from them
(E5 chapter 4, E7 chapter 5, E9 chapter 6), ROS-free.

One concept: what a run of the observer-based experiments is a pure function of
(:class:`LoopParams`, seeds included) and how the experiment's law component
(:class:`~ghv_ros.stages.observer_based_ndi.ObserverBasedNdiComponent`: assumed model,
law, VT PID, command profile) is built from it (:func:`law_component`). Both the in-process
loops (``ghv_ros.sim.observer_loops``, ``ghv_ros.sim.runner``) and the graph's estimator and
velocity nodes (``nodes/ndi_common.declare_observer_based_law``) build the law here, so the
graph and the in-process loops fly the same law bit for bit. :data:`OBSERVER_BASED_PARAMETERS`
are the ``observer_based.*`` settings of the graph's parameter files and
:func:`loop_params_from_graph` maps them to :class:`LoopParams`.

The loop itself (plants, sensors, estimators, per-sample order, noise cases and the
experiment profiles each ``case`` selects) is described in the module docstring of
``ghv_ros.sim.observer_loops``, which re-exports the names defined here.

Units: ft, s, rad internally; the parameters named ``*_deg`` / ``*_dps`` in deg, deg/s.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, fields
from functools import lru_cache

from typing import TYPE_CHECKING

from ghv_ros.runtime.parameters import ParamSpec, values_of
from ghv_ros.scenarios.profiles import Doublet, RampedDoublet, RampHoldReturn, Sinusoid

if TYPE_CHECKING:
    from ghv_ros.stages.observer_based_ndi import ObserverBasedNdiComponent

# The law and its models are imported where they are built: the launcher reads
# OBSERVER_BASED_PARAMETERS to check the parameter files before any node starts, and need not
# load numba and SciPy for that.

__all__ = ["LoopParams", "law_component", "loop_params_from_graph", "models_at_trim", "law_rates_mode",
           "OBSERVER_BASED_PARAMETERS", "GRAPH_PARAMETERS", "NOISE_CASES", "ESTIMATORS", "CASES",
           "RATE_ESTIMATORS"]

DEG = math.pi / 180.0
#: σ(VT) ft/s, σ(p, q, r) deg/s of the dissertation's noise cases
NOISE_CASES = {"low": (7.07, 0.1), "high": (10.0, 0.5), "e9": (3.16, 0.1)}
ESTIMATORS = ("observer", "enkf", "truth", "standin")
CASES = {"E5": ("ramp", "sinusoid", "doublet"), "E7": ("case1", "case2", "doublet"),
         "E9": ("alpha", "beta")}
#: estimators with rate states (q̂ / x̂r): with ``law_rates="auto"`` the law flies on them
RATE_ESTIMATORS = ("observer", "enkf")
LAW_RATES = ("measured", "estimated", "auto")
#: Which rates the observer-based law reads in xc (see ``law_rates_mode``).
LAW_RATES_PARAMETER = ParamSpec("law_rates", "auto", "rates in the law's xc: measured (the text, (4.29)/"
                                "(5.19)), estimated (the estimator's q̂ / x̂r) or auto (estimated with the "
                                "observer and the EnKF, measured otherwise)", choices=LAW_RATES)


def law_rates_mode(law_rates: str, estimator: str) -> str:
    """``law_rates`` ("measured", "estimated" or "auto") resolved for ``estimator``: "auto" is
    "estimated" with an estimator of :data:`RATE_ESTIMATORS`, "measured" otherwise (the
    in-process loops, the velocity node and ``ghv sim`` all resolve it here;
    :class:`LoopParams` ``law_rates`` has the reasons)."""
    if law_rates not in LAW_RATES:
        raise ValueError(f"law_rates = {law_rates!r} must be one of {LAW_RATES}")
    if law_rates != "auto":
        return law_rates
    return "estimated" if estimator in RATE_ESTIMATORS else "measured"


@lru_cache(maxsize=4)
def models_at_trim(mach: float = 6.0, altitude_ft: float = 80_000.0):
    """(GhvTrim, AssumedModel6Dof, AssumedModelLongitudinal, FitReport) at the flight
    condition, cached per process (the trim and the fit take ~1 s; they are deterministic)."""
    from ghv_ros.models.ghv.assumed_model import assumed_models_at_trim

    return assumed_models_at_trim(mach, altitude_ft)


@dataclass(frozen=True)
class LoopParams:
    """Everything one closed-loop run depends on (a run is a pure function of these).

    Attributes
    ----------
    experiment : "E5", "E7" or "E9".
    estimator : one of :data:`ESTIMATORS`.
    case : profile (``ghv_ros.sim.observer_loops`` module docstring): E5 "ramp" | "sinusoid"
        | "doublet"; E7 "case1" | "case2" | "doublet"; E9 "alpha" | "beta". "doublet" (the
        Monte Carlo episodes of sections 4.7 / 5.7) uses ``doublet_axis``, ``amplitude_deg``,
        ``doublet_start_s``, ``doublet_width_s``.
    amplitude_deg : doublet amplitude, deg (E9 default 3; the Monte Carlo draws it).
    doublet_about : E9 only: "trim" or "zero" (``sim.observer_loops`` module docstring).
    e9_doublet_width_s : E9 only: half-length of the doublet, s (+A on [1, 1 + w) s, −A on
        [1 + w, 1 + 2w) s; the text gives no timing), > 0; default 4.
    beta_rate_limit_dps : E9 only: β̇ limit of the position level, deg/s, in [0, 100] (0,
        default: none, the printed (6.8); the E9 6 deg β file: 2, as E2/E3), the
        component's ``position_rate_limit_dps = (0, beta_rate_limit_dps)``.
    roll_hold_gain : E9 only: kφ of the position level's roll-angle hold, 1/s, in [0, 20]
        (0, default: φ free, the printed (6.8); the E9 6 deg β file: 1), see
        ``control.observer_based_bfsc``.
    doublet_axis : E7 "doublet" case: "phi", "theta" or "psi".
    doublet_start_s, doublet_width_s : the doublet's start and half-length, s (sections 4.7 /
        5.7: "each doublet command lasted for a total of 20 s" in a 40 s episode; start 5 s).
    doublet_ramp_s : ramp time of the Monte Carlo doublets
        (:class:`~ghv_ros.scenarios.profiles.RampedDoublet`), s; 0: steps.
    doublet_reversal_s : duration of their +A → −A ramp, s; None: ``doublet_ramp_s`` (the
        former shape; the E8 episodes use 2·``doublet_ramp_s``, ``montecarlo_episodes``).
    roll_ramp_s : E7 case 2 ramp time, s (``sim.observer_loops`` module docstring: 12 s; 6 s
        is not flyable here).
    tf_s : run length, s (> 0); None: 40 s (E5, E7), 12 s (E9).
    plant : E5 only: "longitudinal" (default, GhvLongitudinal) or "six_dof" (the fused 6-DOF
        plant in symmetric flight: the same longitudinal equations, ~20× faster; the Monte
        Carlo episodes use it, ``test_observer_closed_loop`` checks the two agree).
    noise : key of :data:`NOISE_CASES`, used unless ``sigma_vt_fps`` / ``sigma_rate_dps``
        are given.
    sigma_vt_fps, sigma_rate_dps : explicit 1-σ of the VT and rate sensors, ft/s, deg/s.
    model_seed : seed of the Table 4.1 / 5.1 perturbation of the assumed model (None: the
        fitted model, or ``assumed_scale`` alone).
    assumed_scale : {coefficient name: 1 + Δ} multiplying fitted coefficients before the
        perturbation, e.g. {"CL1": 1.125, "Cmq": 0.75} (sections 4.7 / 5.7).
    sensor_seed, enkf_seed, standin_seed : seeds of the sensor noise, of the EnKF's own
        random stream, of the stand-in's noise.
    cm_delta_bar_rule : ΔC̄m,δ rule of the perturbation and of the laws' bounds
        ("20_percent_of_trim", default: 20 % of |Ĥδ̄|/c̄, see
        ``cm_delta_bar_bound_20_percent``; "table": the printed 0.018, a pitch-moment bias
        worth 19.8 deg of collective surface and, through Ĉm1 = −0.063, 16 deg of α;
        None: the experiment config's default).
    observer_gains : None (the printed Appendix D gains, "D1" / "D2") or a preset name or
        an array (see the observer configs).
    gamma_tv : γ of the laws' time-varying gains Kq1 (4.115) / Kr1 (5.125) (not printed);
        default 1e-4 (the component default is 1e-3: with it Kr1 = 5γη̄ᵀη̄ ran away in E7
        case 2 — the bound Xa(t) of (5.101)-(5.105) grows to 40-70 deg in the 60 deg bank,
        Kr1 reached 130 and the loop diverged at 17 s, measured; and Kq1 reached 1e5 on a 3 s
        θ ramp of E5). None: the component's.
    observer_gamma : γ of (4.113)-(4.115) / (5.123)-(5.125) in the observer; None: the
        law's ``gamma_tv`` (one γ for both, as in the text).
    estimator_nu : True: pass the law's ν (and ν2) to the estimator (``sim.observer_loops``
        module docstring); "nu1": only ν1 = Ŵ1ᵀb1 ((4.62) / (5.63), the α̂-independent
        part); False: none.
    law_rates : "measured" (the text: xc = [VT, Φ, x̂a, xr] (4.29), (5.19) with the measured
        rates), "estimated" (deviation: the estimator's q̂ / x̂r replace the measured rates in
        the law; with "truth" / "standin" it changes nothing) or "auto" (default: "estimated"
        with the observer and the EnKF, "measured" otherwise, :func:`law_rates_mode`). Why
        (measured, see benchmarks/observer_closed_loop.py): with the measured rates the term
        2(q̂ − q) of (4.64) (2(x̂r − xr) of (5.65)) feeds the observer's rate error — its lag
        behind q in a manoeuvre and the full sensor noise — into the adaptive law (ΓW = 1 on the
        α̂ weights); ν then runs away: E5 with the observer diverges at high noise (15 s) and,
        at low noise, on a θ ramp of 4 s instead of 8 s (6.6 s); E7 case 1 at high noise
        diverges at 8.6 s. With the observer's rates in the law the term is zero, the law sees
        filtered rates, and all of these fly. At high noise the measured-rate law also fails
        with the truth estimator in E7 (surface-command noise 5.9 deg per 10 ms sample against
        the 1 deg the 100 deg/s actuators can follow; diverged at 16 s), and so it does with the
        EnKF: E7 case 1 / case 2 diverged at 25.4 / 34.6 s. The chain there (measured, case 1):
        the rate noise times Kr = 15 makes the surface commands jitter 7-10 deg per sample from
        t = 0; in the roll ramp the surface-limit scaling of the rate law engages (λ < 1 from
        2.6 s, on 77 % of the samples at 6 s), the roll error grows (1 deg at 4.4 s), the bound
        Xa(t) of (5.101)-(5.105), driven by |xr|, climbs (Xα 33 deg at 6 s, 128 at 12 s) and
        with it Kr1 (5.125) (1 at 6.8 s, 400 at 12 s), which amplifies the noise further. The
        adaptive term is not involved (|ν| < 3e-4 rad/s²; with ΓW ≈ 0 it diverges at 23.8 s);
        with Kr1 off it does not diverge but flies φ 3.8 deg RMS off. The EnKF's own rates help
        only if they are filtered: with the printed Qf of the rates (4 (deg/s)² per sample ≫ Rf
        = 0.25) they are the sensors passed through (x̂r − xr 0.47-0.53 deg/s RMS) and the
        "estimated" law diverges too (19.8 / 18.6 s); the E7 high-noise "consistent" Qf has
        smaller rate entries for this (:func:`~ghv_ros.estimation.enkf.experiment_noise`), and
        with them the EnKF's rates fly both cases while the measured-rate law still diverges
        (28.3 / 18.3 s). At low noise "estimated" and "measured" give the same EnKF results to
        within 0.001-0.005 deg (x̂r ≈ the measurement there).
    enkf_qf_variant : "consistent" (default) or "printed", see
        :func:`~ghv_ros.estimation.enkf.experiment_noise` (angle entries read as deg² per
        sample; "consistent": (5.145) for every experiment, and in E7 at high noise rate entries
        of 0.02 (deg/s)² instead of 4, a deviation, measured reasons there); Rf of VT and
        rates is the sensor σ², Rf of the exact channels as printed.
    enkf_qf, enkf_rf : diagonal Qf / Rf overrides (internal units, per sample).
    enkf_qf_scale : multiplies the Qf that is used (1.0: as printed).
    enkf_members : ensemble size N (text: 100).
    component : overrides of the experiment's ``ObserverBasedNdiConfig`` (e.g. Kr, box).
    """

    experiment: str = "E5"
    estimator: str = "observer"
    case: str | None = None
    amplitude_deg: float | None = None
    doublet_about: str = "trim"
    e9_doublet_width_s: float = 4.0
    beta_rate_limit_dps: float = 0.0
    roll_hold_gain: float = 0.0
    doublet_axis: str = "theta"
    doublet_start_s: float = 5.0
    doublet_width_s: float = 10.0
    doublet_ramp_s: float = 2.0
    doublet_reversal_s: float | None = None
    roll_ramp_s: float = 12.0
    tf_s: float | None = None
    plant: str | None = None
    noise: str = "low"
    sigma_vt_fps: float | None = None
    sigma_rate_dps: float | None = None
    model_seed: int | None = 1
    assumed_scale: dict = field(default_factory=dict)
    sensor_seed: int = 7
    enkf_seed: int = 3
    standin_seed: int = 11
    cm_delta_bar_rule: str | None = "20_percent_of_trim"
    gamma_tv: float | None = 1e-4
    observer_gains: object = None
    observer_gamma: float | None = None
    estimator_nu: bool = True
    law_rates: str = "auto"
    enkf_qf_variant: str = "consistent"
    enkf_qf: tuple | None = None
    enkf_rf: tuple | None = None
    enkf_qf_scale: float = 1.0
    enkf_members: int = 100
    component: dict = field(default_factory=dict)

    def __post_init__(self):
        if self.experiment not in CASES:
            raise ValueError(f"experiment = {self.experiment!r} must be one of {sorted(CASES)}")
        if self.estimator not in ESTIMATORS:
            raise ValueError(f"estimator = {self.estimator!r} must be one of {ESTIMATORS}")
        if self.case is not None and self.case not in CASES[self.experiment]:
            raise ValueError(f"case = {self.case!r} must be one of {CASES[self.experiment]} "
                             f"for {self.experiment}")
        if self.noise not in NOISE_CASES:
            raise ValueError(f"noise = {self.noise!r} must be one of {sorted(NOISE_CASES)}")
        if self.tf_s is None:
            object.__setattr__(self, "tf_s", 12.0 if self.experiment == "E9" else 40.0)
        if not (self.tf_s > 0.0 and math.isfinite(self.tf_s)):
            raise ValueError(f"tf_s = {self.tf_s!r} must be > 0 s")
        if self.plant is None:
            object.__setattr__(self, "plant", "longitudinal" if self.experiment == "E5"
                               else "six_dof")
        if self.plant not in ("longitudinal", "six_dof") or (
                self.experiment != "E5" and self.plant != "six_dof"):
            raise ValueError(f"plant = {self.plant!r}: 'longitudinal' or 'six_dof' (E5), "
                             "'six_dof' (E7, E9)")
        if not (self.roll_ramp_s > 0.0):
            raise ValueError(f"roll_ramp_s = {self.roll_ramp_s!r} must be > 0 s")
        if self.doublet_about not in ("trim", "zero"):
            raise ValueError(f"doublet_about = {self.doublet_about!r} must be 'trim' or 'zero'")
        if not (self.e9_doublet_width_s > 0.0 and math.isfinite(self.e9_doublet_width_s)):
            raise ValueError(f"e9_doublet_width_s = {self.e9_doublet_width_s!r} must be > 0 s")
        if not (0.0 <= self.beta_rate_limit_dps <= 100.0):
            raise ValueError(f"beta_rate_limit_dps = {self.beta_rate_limit_dps!r} must lie in "
                             "[0, 100] deg/s (0: no limit)")
        if not (0.0 <= self.roll_hold_gain <= 20.0):
            raise ValueError(f"roll_hold_gain = {self.roll_hold_gain!r} must lie in [0, 20] 1/s "
                             "(0: phi free)")
        if self.experiment != "E9" and (self.beta_rate_limit_dps != 0.0
                                        or self.roll_hold_gain != 0.0):
            raise ValueError("beta_rate_limit_dps and roll_hold_gain are E9 options; "
                             f"experiment {self.experiment!r} has none")
        if self.doublet_axis not in ("phi", "theta", "psi"):
            raise ValueError(f"doublet_axis = {self.doublet_axis!r} must be phi, theta or psi")
        for name in ("sigma_vt_fps", "sigma_rate_dps"):
            v = getattr(self, name)
            if v is not None and not (v >= 0.0 and math.isfinite(v)):
                raise ValueError(f"{name} = {v!r} must be finite and >= 0")
        object.__setattr__(self, "law_rates", law_rates_mode(self.law_rates, self.estimator))
        if self.estimator_nu not in (True, False, "nu1"):
            raise ValueError(f"estimator_nu = {self.estimator_nu!r} must be True, False or 'nu1'")
        if not (self.enkf_qf_scale >= 0.0):
            raise ValueError(f"enkf_qf_scale = {self.enkf_qf_scale!r} must be >= 0")

    @classmethod
    def from_dict(cls, params: dict) -> "LoopParams":
        """Build from a plain dict (unknown keys are refused)."""
        names = {f.name for f in fields(cls)}
        unknown = set(params) - names
        if unknown:
            raise ValueError(f"unknown loop parameters {sorted(unknown)}; allowed: {sorted(names)}")
        return cls(**params)

    def as_dict(self) -> dict:
        return asdict(self)

    @property
    def sigmas(self) -> tuple[float, float]:
        """(σ VT ft/s, σ rates rad/s) of the sensors."""
        sv, sw = NOISE_CASES[self.noise]
        sv = sv if self.sigma_vt_fps is None else float(self.sigma_vt_fps)
        sw = sw if self.sigma_rate_dps is None else float(self.sigma_rate_dps)
        return sv, sw * DEG


def law_component(p: LoopParams) -> ObserverBasedNdiComponent:
    """The experiment's law component of ``p`` (also built by the graph's nodes)."""
    return _component(p)


def _component(p: LoopParams) -> ObserverBasedNdiComponent:
    from ghv_ros.stages.observer_based_ndi import ObserverBasedNdiComponent, e5_config, e7_config, e9_config

    tr, m6, ml, fit = models_at_trim()
    if p.assumed_scale:
        vals = m6.coeffs.scalar_items()
        new = m6.coeffs.with_scalars({k: vals[k] * float(s) for k, s in p.assumed_scale.items()})
        m6 = type(m6)(new, m6.known.vehicle)
        ml = type(ml)(new, ml.known.vehicle)
    over = dict(p.component)
    over.setdefault("seed", p.model_seed)
    if p.gamma_tv is not None:
        over.setdefault("gamma_tv", float(p.gamma_tv))
    if p.cm_delta_bar_rule is not None:
        over.setdefault("cm_delta_bar_rule", p.cm_delta_bar_rule)
    case = p.case or CASES[p.experiment][0]
    if p.experiment == "E5":
        if case == "sinusoid":
            over.setdefault("theta_profile", Sinusoid(8.5 * DEG, 1.0, 360.0 / 11.5))
        elif case == "doublet":
            over.setdefault("theta_profile", _mc_doublet(p))
        cfg = e5_config(**over)
    elif p.experiment == "E7":
        if case == "case2":
            over.setdefault("roll_profile", RampHoldReturn(60 * DEG, 1.0, p.roll_ramp_s, 10.0))
            over.setdefault("pitch_profile", None)
        elif case == "doublet":
            d = _mc_doublet(p)
            over.setdefault("roll_profile", d if p.doublet_axis == "phi" else None)
            over.setdefault("pitch_profile", d if p.doublet_axis == "theta" else None)
            over.setdefault("yaw_profile", d if p.doublet_axis == "psi" else None)
        cfg = e7_config(**over)
    else:
        d = Doublet(_amp(p, 3.0), 1.0, p.e9_doublet_width_s)
        over.setdefault("doublet_reference", p.doublet_about)
        over.setdefault("position_rate_limit_dps", (0.0, float(p.beta_rate_limit_dps)))
        over.setdefault("roll_hold_gain", float(p.roll_hold_gain))
        if case == "alpha":
            over.setdefault("alpha_doublet", d)
        else:
            over.setdefault("alpha_doublet", None)
            over.setdefault("beta_doublet", d)
        cfg = e9_config(**over)
    return ObserverBasedNdiComponent(cfg, (tr, m6, ml, fit))


def _mc_doublet(p: LoopParams):
    amp = _amp(p, 3.0)
    if p.doublet_ramp_s == 0.0:
        return Doublet(amp, p.doublet_start_s, p.doublet_width_s)
    return RampedDoublet(amp, p.doublet_start_s, p.doublet_width_s, p.doublet_ramp_s,
                         p.doublet_reversal_s)


def _amp(p: LoopParams, default_deg: float) -> float:
    return (default_deg if p.amplitude_deg is None else float(p.amplitude_deg)) * DEG


#: The observer-based experiments' law settings in the graph's parameter files
#: (``observer_based.*``, normally in the ``/**`` section), read by the velocity node (which runs
#: the law), the estimator node (which uses the law's assumed model and bounds) and ``ghv sim``;
#: :class:`LoopParams` checks the values further.
OBSERVER_BASED_PARAMETERS = (
    ParamSpec("observer_based.preset", "e5", "observer-based experiment: e5 (chapter 4), e7 (chapter 5), "
              "e9 (chapter 6)", choices=("e5", "e7", "e9")),
    ParamSpec("observer_based.case", "", "profile: e5 ramp | sinusoid; e7 case1 | case2; e9 alpha | beta "
              "('': the experiment's first)", choices=("", "ramp", "sinusoid", "case1", "case2", "alpha", "beta")),
    ParamSpec("observer_based.amplitude_deg", 3.0, "E9 doublet amplitude", "deg", 0.0, 1e3),
    ParamSpec("observer_based.doublet_about", "trim", "E9: doublet about the trim α, β ('trim') or about "
              "0 deg ('zero')", choices=("trim", "zero")),
    ParamSpec("observer_based.doublet_width_s", 4.0, "E9 doublet half-length (> 0)", "s", 0.0, 1e3),
    ParamSpec("observer_based.beta_rate_limit_dps", 0.0, "E9 position-level β̇ limit, 0-100 (0: none, "
              "the printed law)", "deg/s", 0.0, 1e3),
    ParamSpec("observer_based.roll_hold_gain", 0.0, "E9 position-level roll-angle hold gain kφ, 0-20 "
              "(0: φ free, the printed law)", "1/s", 0.0, 1e3),
    ParamSpec("observer_based.roll_ramp_s", 12.0, "E7 case 2 roll ramp time", "s", 0.0, 1e3),
    ParamSpec("observer_based.model_seed", 1, "seed of the Table 4.1 / 5.1 perturbation of the assumed "
              "model (-1: none)", "", -1, 2**62),
    ParamSpec("observer_based.gamma_tv", 1e-4, "γ of the time-varying gains Kq1 (4.115) / Kr1 (5.125)",
              "", 0.0, 1e3),
    ParamSpec("observer_based.cm_delta_bar_rule", "20_percent_of_trim", "ΔC̄m,δ rule",
              choices=("20_percent_of_trim", "table")),
)
#: ``observer_based.*`` parameter (graph files) -> LoopParams field
GRAPH_PARAMETERS = {"observer_based.preset": "experiment", "observer_based.case": "case",
                    "observer_based.amplitude_deg": "amplitude_deg",
                    "observer_based.doublet_about": "doublet_about",
                    "observer_based.doublet_width_s": "e9_doublet_width_s",
                    "observer_based.beta_rate_limit_dps": "beta_rate_limit_dps",
                    "observer_based.roll_hold_gain": "roll_hold_gain",
                    "observer_based.roll_ramp_s": "roll_ramp_s", "observer_based.model_seed": "model_seed",
                    "observer_based.gamma_tv": "gamma_tv",
                    "observer_based.cm_delta_bar_rule": "cm_delta_bar_rule"}


def loop_params_from_graph(values: dict, estimator: str = "observer", node: str = "velocity_ndi") -> LoopParams:
    """The LoopParams of the law settings of a graph parameter file (``observer_based.*``,
    missing keys at the nodes' defaults, each checked by its schema; ParameterError naming
    ``node`` and the parameter): what the estimator and velocity nodes and ``ghv sim`` build the
    law component from."""
    v = values_of(values, OBSERVER_BASED_PARAMETERS, node)
    kw = {GRAPH_PARAMETERS[k]: val for k, val in v.items()}
    kw["experiment"] = str(kw["experiment"]).upper()
    kw["case"] = kw["case"] or None
    kw["model_seed"] = None if int(kw["model_seed"]) < 0 else int(kw["model_seed"])
    for f in ("amplitude_deg", "roll_ramp_s", "gamma_tv", "e9_doublet_width_s",
              "beta_rate_limit_dps", "roll_hold_gain"):
        kw[f] = float(kw[f])
    return LoopParams(estimator=estimator, **kw)
