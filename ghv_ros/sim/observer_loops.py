"""The observer-based NDI experiments E5, E7, E9 in process, run from their parameters
(:class:`~ghv_ros.stages.observer_based_law.LoopParams`), as the Monte Carlo episodes and the tests
of the laws and estimators fly them.

ROS-free. The closed loop itself is ``ghv sim``'s (``runner.fly_observer_based``: the per-sample
order below); this module builds its components from a ``LoopParams`` and keeps per-sample rows
and metrics (:class:`LoopResult`):

* :func:`run_e5` (section 4.6): truth :class:`~ghv_ros.models.ghv.longitudinal.GhvLongitudinal`
  (RK4, 1 ms) behind the 0.01 s input delay and the dissertation's actuators (ζ 0.7, 25 Hz,
  ±30 deg, 100 deg/s) or the fused 6-DOF plant in symmetric flight; measured VT, θ, q (+ the
  altitude for q̄); the chapter 4 law (:func:`~ghv_ros.stages.observer_based_ndi.e5_config`);
* :func:`run_e7` (section 5.6): the fused 6-DOF truth plant (same delay and actuators, RK4
  1 ms, inlet unstart model on, :func:`loop_plant`); measured VT, Φ = [φ, θ, ψ], p, q, r; the
  chapter 5 law;
* :func:`run_e9` (section 6.3): the same plant and sensors; the chapter 6 law (BFSC on the
  estimated α̂, β̂).

A run's parameters (:class:`~ghv_ros.stages.observer_based_law.LoopParams`) and the law
component built from them (``law_component``, also built by the graph's estimator and velocity
nodes) live in ``ghv_ros.stages.observer_based_law``; they are re-exported here.

``LoopParams.estimator`` selects what gives the laws α̂ (and β̂, x̂r):

``"observer"``  the nonlinear observer of section 4.4 / 5.4 (``ghv_ros.estimation``);
``"enkf"``      the EnKF of (4.133)-(4.137), N = 100;
``"truth"``     the true α, β (the laws' perfect-information baseline);
``"standin"``   a test device, no estimator: α̂ = α + 0.5 deg e^(−t/1 s) + n, β̂ likewise with
                0.1 deg, n white (σ 0.05 / 0.02 deg) — isolates a control law from any
                estimator in the unit tests of ``test_control_observer_based_*``.

What the estimator is given (what an estimator node would have): at t_k = k·T the sensor
sample y(t_k) and the input applied to the plant over [t_{k−1}, t_k) — the surface command
of sample k − 1 − n_d (n_d = input delay / T = 1: the plant applies each command one sample
late, "held/delayed as the plant gets it"; the actuators' 25 Hz lag is not modelled by the
estimator) and the throttle of sample k − 1 (the throttle has no input delay). With
``estimator_nu`` (default) it also gets the law's adaptive term ν = Ŵᵀb(xc) ((4.59) / (5.60))
of that same delayed sample: the assumed-model prediction of the rate derivative the law
itself works with is f̂ + ĝu − ν ((4.86) / (5.87) written with the applied input, see
``longitudinal_observer``). Without ν a constant pitch-moment error of the assumed model
(Ĉm0, C̄m,δ) is indistinguishable from an α offset of (moment error)/Ĉm1 (the observability
caveat of ``longitudinal_observer``).

Defaults that deviate from the component configs or the text, each measured (reasons in
the :class:`LoopParams` attributes): ``law_rates="auto"`` (the estimator's x̂r / q̂ replace
the measured rates in the law when the observer or the EnKF is the estimator), ``gamma_tv =
1e-4``, ``cm_delta_bar_rule="20_percent_of_trim"``, ``enkf_qf_variant="consistent"`` ((5.145)
for every experiment; in E7 at high noise the rate entries 0.02 instead of 4 (deg/s)² per
sample).

Per controller sample (T = 10 ms), in this order: sensors → estimator → law → plant over
[t_k, t_{k+1}). One row per sample is recorded (the truth and the estimate at t_k). A run ends
early when the truth or the estimate leaves ``runner.OBSERVER_BASED_DOMAIN`` or a component fails
on its numbers (:class:`LoopResult` ``diverged_at_s``).

Noise: white, zero mean, one draw per sample, on VT and the body rates (E5: q only); the
attitude and the altitude are measured exactly (the text assumes perfect Euler angles; q̄'s
atmosphere is known, Assumptions 4.2.2 / 5.2.2). σ per ``LoopParams.noise``:
``"low"`` (7.07 ft/s, 0.1 deg/s), ``"high"`` (10 ft/s, 0.5 deg/s), ``"e9"`` (3.16 ft/s,
0.1 deg/s), or explicit ``sigma_vt_fps`` / ``sigma_rate_dps``. The EnKF's Rf uses the same σ.

Experiment profiles (offsets from trim; the text gives no ramp or doublet timing):

* E5 ``"ramp"``: θ ramp +8.5 deg over 8 s from t = 1 s, hold 20 s, ramp back over 8 s;
  ``"sinusoid"``: θ = 8.5 deg sin(ω t), ω = 11.5 deg/s (the text's "frequency"), from 1 s;
* E7 ``"case1"``: φ ramp 15 deg over 3 s from 1 s, hold 10 s, back; then θ ramp 5 deg over 3 s
  from 19 s, hold 10 s, back; ``"case2"``: φ ramp 60 deg over ``roll_ramp_s`` = 12 s from 1 s,
  hold 10 s, back (ψ*d held: the law keeps the heading, so β builds up to ~3 deg in the
  bank). Over 6 s (10 deg/s) the stop at 60 deg asks more roll deceleration than the
  surfaces give on this vehicle (0.147 deg of differential flap per deg/s² of roll
  acceleration): the surfaces saturate at ±30 deg and the rate-limited (100 deg/s) roll
  loop falls into a limit cycle, with the truth estimator too (measured in
  benchmarks/observer_closed_loop.py); 12 s (5 deg/s) is flown;
* E9 ``"alpha"`` / ``"beta"``: a doublet of ``amplitude_deg`` (3 or 6), +A on [1, 5) s, −A on
  [5, 9) s (``e9_doublet_width_s`` = 4 s halves by default), about trim
  (``doublet_about="trim"``) or about 0 deg (``"zero"``: the text's trim, α(0) = 0, so a 6 deg
  α doublet commands α = +6 then −6 deg and crosses αmin = −4 deg). The 6 deg β doublet flies
  inside the box with the E9 options ``beta_rate_limit_dps = 2`` and ``roll_hold_gain = 1``
  (``config/experiments/e09_observer_beta6.yaml``, 8 s halves).

Units: ft, s, rad internally; the metrics in deg (deg/s).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from ghv_ros.analysis.metrics import ise
from ghv_ros.stages.estimator import EstimatorComponent, EstimatorConfig
from ghv_ros.stages.observer_based_law import (  # noqa: F401 (re-exported)
    CASES, DEG, ESTIMATORS, GRAPH_PARAMETERS, NOISE_CASES, OBSERVER_BASED_PARAMETERS, LoopParams,
    _component, law_component, loop_params_from_graph, models_at_trim)
from ghv_ros.stages.observer_based_ndi import ObserverBasedNdiComponent
from ghv_ros.models.ghv.state import ALPHA, BETA, BODY_RATES, EULER, Q, THETA
from ghv_ros.models.sensors import SensorConfig, SensorModel
from ghv_ros.sim.divergence import DivergedError

__all__ = ["LoopParams", "LoopResult", "run_loop", "run_e5", "run_e7", "run_e9",
           "models_at_trim", "simulate", "estimator_config", "law_component", "NOISE_CASES",
           "ESTIMATORS", "DivergedError"]

PLANT_DT = 1e-3
INPUT_DELAY_S = 0.01
#: stand-in estimator: initial errors (β, α) and white-noise σ (β, α), rad
STANDIN_ERR0 = np.array([0.1, 0.5]) * DEG
STANDIN_SIGMA = np.array([0.02, 0.05]) * DEG


# -- plant --------------------------------------------------------------------------------
def loop_plant(p: LoopParams, trim):
    """The plant of a loop: E5 on ``plant="longitudinal"`` the plant node's longitudinal
    component (``stages/longitudinal_plant``, no unstart model); otherwise the compiled GHV 6-DOF
    plant ``FusedGhvPlant`` with the inlet unstart model, which the Monte Carlo kernels mirror
    (the plant node's ``stages/plant.PlantComponent`` flies the same equations; the two part in
    the last bits once the inlet model changes state). Both: RK4 at 1 ms, the 0.01 s input delay,
    the section 1.4.1 actuators, from the Mach 6, 80,000 ft trim ``trim``."""
    if p.plant == "longitudinal":
        from ghv_ros.runtime.parameters import values_of
        from ghv_ros.stages.plant_parameters import FLIGHT_CONDITION, PLANT_MODEL_PARAMETERS, plant_component

        v = values_of({"vehicle": "ghv_longitudinal", "unstart_enabled": False, "dt_s": PLANT_DT,
                       "delay_s": INPUT_DELAY_S}, PLANT_MODEL_PARAMETERS + FLIGHT_CONDITION, "plant")
        return plant_component(v)
    from ghv_ros.models.ghv.plant_loop import FusedGhvPlant

    return FusedGhvPlant(trim.x, trim.u[:4], trim.u[4], PLANT_DT, delay_s=INPUT_DELAY_S)


def _sensor_model(p: LoopParams, six: bool) -> SensorModel:
    """The loop's sensors: VT, attitude, rates, altitude; noise σ of ``p`` on VT and the
    rates (E5: q only)."""
    sv, sw = p.sigmas
    std = {"airspeed": sv, "q": sw}
    if six:
        std.update({"p": sw, "r": sw})
    return SensorModel(SensorConfig(measured=("airspeed", "attitude", "rates", "altitude"),
                                    std=std, seed=int(p.sensor_seed)))


# -- estimators ---------------------------------------------------------------------------
_NU_CHOICE = {True: "nu", "nu1": "nu1", False: "none"}


def estimator_config(p: LoopParams) -> EstimatorConfig:
    """The :class:`~ghv_ros.stages.estimator.EstimatorConfig` of a loop (the estimator
    node's parameters for the same run)."""
    sv, sw = p.sigmas
    gains = p.observer_gains if isinstance(p.observer_gains, str) else ""
    return EstimatorConfig(
        estimator=p.estimator, model="longitudinal" if p.experiment == "E5" else "six_dof",
        experiment=p.experiment, gains=gains,
        gamma=-1.0 if p.observer_gamma is None else float(p.observer_gamma),
        use_nu=_NU_CHOICE[p.estimator_nu], input_delay_samples=int(round(INPUT_DELAY_S / 0.01)),
        noise_case="high" if p.noise == "high" else "low", sigma_vt_fps=sv, sigma_rate_dps=sw / DEG,
        enkf_qf_variant=p.enkf_qf_variant, enkf_qf=tuple(p.enkf_qf or ()), enkf_rf=tuple(p.enkf_rf or ()),
        enkf_qf_scale=float(p.enkf_qf_scale), enkf_members=int(p.enkf_members),
        enkf_seed=int(p.enkf_seed), standin_seed=int(p.standin_seed))


def _estimator(p: LoopParams, comp: ObserverBasedNdiComponent, x0) -> EstimatorComponent:
    cfg = estimator_config(p)
    cfg = replace(cfg, input_delay_samples=int(round(INPUT_DELAY_S / comp.period_s)))
    override = None if p.observer_gains is None or isinstance(p.observer_gains, str) else p.observer_gains
    return EstimatorComponent(cfg, comp, x0, gains_override=override)


# -- the loop -----------------------------------------------------------------------------

def simulate(comp: ObserverBasedNdiComponent, p: LoopParams, record=None) -> "LoopResult":
    """Run ``comp`` in the closed loop of ``p`` (estimator, sensors, plant, horizon): the one
    observer-based loop of ``ghv sim`` (``runner.fly_observer_based``) with these components,
    for the samples k·T < ``p.tf_s``.

    ``record(t, x, out)``, if given, adds one row per sample (the truth x after the sample,
    the component output) to ``LoopResult.extra``.
    """
    from ghv_ros.sim.runner import adaptive_terms, fly_observer_based

    six = comp.config.experiment != "E5"
    if six != (p.experiment != "E5"):
        raise ValueError("component and params are for different experiments")
    plant = loop_plant(p, comp.trim)
    sensors = _sensor_model(p, six)
    est = _estimator(p, comp, plant.x)
    T = comp.period_s
    period_ns = int(round(T * 1e9))
    n = int(round(p.tf_s / T))
    n_w = 3 if six else 1
    rows = {k: np.full((n, w), np.nan) for k, w in
            (("x", 12), ("x_hat", 12), ("surfaces", 4), ("cmd", 3 if six else 1),
             ("ref", 3 if six else 1), ("err_ref", 3 if six else 1), ("rate_err", n_w),
             ("rate_err_meas", n_w),
             ("throttle", 1), ("nu", n_w), ("x_std", 12), ("nees", 1), ("nees_aero", 1), ("k_1", 1), ("f_prime", 2),
             ("xa_bound", 2))}
    extra = []
    est_idx = np.array(est.idx)
    aero_f = [4, 5] if six else [2]  # α̂ (β̂) inside the filter state
    done = [0]

    def on_sample(k, t, x, estimate, out, x_after):
        x_hat, _, cov = estimate
        d = out.diagnostics
        rows["x"][k], rows["x_hat"][k] = x, x_hat
        rows["surfaces"][k], rows["throttle"][k] = out.surfaces_rad, out.throttle
        rows["nu"][k] = adaptive_terms(d, p.estimator_nu == "nu1", n_w)[0]
        _record_experiment(rows, k, comp, t, x, d)
        if cov is not None:
            rows["x_std"][k, est_idx] = np.sqrt(np.diag(cov))
            e = x_hat[est_idx] - x[est_idx]
            rows["nees"][k] = float(e @ np.linalg.solve(cov, e))
            ea = e[aero_f]
            rows["nees_aero"][k] = float(ea @ np.linalg.solve(cov[np.ix_(aero_f, aero_f)], ea))
        if record is not None:
            extra.append(record(t, x_after, out))
        done[0] = k + 1

    try:
        fly_observer_based(plant, sensors, comp, est, p.law_rates, period_ns, int(round(T / PLANT_DT)),
                           n * period_ns, final_instant=False, on_sample=on_sample)
    except DivergedError as div:
        k = done[0]
        return LoopResult(p, np.arange(k) * T, {kk: v[:k] for kk, v in rows.items()},
                          np.array(extra), comp, diverged_at_s=div.t, divergence=str(div))
    return LoopResult(p, np.arange(n) * T, rows, np.array(extra), comp)


def _record_experiment(rows, k, comp, t, x, d) -> None:
    """Commands, reference-model outputs and tracking errors (truth) of one sample."""
    exp = comp.config.experiment
    if exp == "E5":
        cmd = comp.command(t)[0]
        rows["cmd"][k] = cmd
        rows["ref"][k] = d["theta_d"]
        rows["err_ref"][k] = d["theta_d"] - x[THETA]                # eθ = θd − θ (4.34)
        rows["rate_err"][k] = d["q_m"] - x[Q]                         # eq = qm − q (4.33)
        rows["rate_err_meas"][k] = d["e_q"]                           # with the measured q
        rows["k_1"][k] = d["k_q1"]
        rows["xa_bound"][k] = (math.nan, d["alpha_bound"])
    elif exp == "E7":
        rows["cmd"][k] = comp.command(t)[0]
        rows["ref"][k] = d["phi_d"]
        rows["err_ref"][k] = d["phi_d"] - x[EULER]                    # eΦ = Φd − Φ (5.26)
        rows["rate_err"][k] = d["x_rm"] - x[BODY_RATES]               # er = xr,m − xr (5.25)
        rows["rate_err_meas"][k] = d["e_r"]
        rows["k_1"][k] = d["k_r1"]
        rows["xa_bound"][k] = d["xa_bound"]
    else:
        cmd = comp.command(t)
        rows["cmd"][k, :2] = cmd
        rows["ref"][k, :2] = d["yp_m"]
        rows["err_ref"][k, :2] = d["yp_m"] - x[[ALPHA, BETA]]         # yp,m − yp, [α, β]
        rows["rate_err"][k] = d["x_rm"] - x[BODY_RATES]
        rows["rate_err_meas"][k] = d["e_r"]
        rows["k_1"][k] = d["k_r1"]
        rows["f_prime"][k] = d["f_prime"]
        rows["xa_bound"][k] = d["xa_bound"]


def _rms(v) -> float:
    v = np.asarray(v, float)
    return float(np.sqrt(np.mean(v * v))) if v.size else math.nan


def _peak(v) -> float:
    v = np.asarray(v, float)
    return float(np.max(np.abs(v))) if v.size else math.nan


@dataclass
class LoopResult:
    """One run: per-sample rows (``rows[name]`` arrays, sample k at ``t[k]``) and metrics.

    rows: ``x`` truth (12, Ghv6Dof order), ``x_hat`` estimate (12), ``surfaces`` (4) rad,
    ``throttle``, ``nu`` the law's adaptive term ν (rad/s²), ``cmd`` the experiment's command (E5 θ*d; E7 Φ*d; E9 [αcmd, βcmd]),
    ``ref`` what the law tracks (θd; Φd; yp,m = [αm, βm]), ``err_ref`` = ref − truth,
    ``rate_err`` = rate reference − truth rate (eq; er), ``rate_err_meas`` the same with the
    measured rates (the law's own eq, er), ``nees`` / ``nees_aero`` (EnKF:
    (x̂ − x)ᵀP⁻¹(x̂ − x) over the filter state / over α (and β)), ``x_std`` (EnKF: the
    ensemble 1-σ of the filter states, NaN elsewhere), ``k_1`` Kq1 or Kr1,
    ``f_prime`` (E9 bounding functions), ``xa_bound`` ([Xβ, Xα] or a(t)).
    """

    params: LoopParams
    t: np.ndarray
    rows: dict
    extra: np.ndarray
    component: ObserverBasedNdiComponent = field(repr=False, default=None)
    diverged_at_s: float | None = None
    divergence: str = ""

    @property
    def diverged(self) -> bool:
        return self.diverged_at_s is not None

    def alpha_error_deg(self) -> np.ndarray:
        """α̂ − α, deg, per sample."""
        return (self.rows["x_hat"][:, ALPHA] - self.rows["x"][:, ALPHA]) / DEG

    def beta_error_deg(self) -> np.ndarray:
        return (self.rows["x_hat"][:, BETA] - self.rows["x"][:, BETA]) / DEG

    def settled_mask(self, after_s: float = 3.0) -> np.ndarray:
        """Samples at which the experiment's command has been constant for ``after_s``
        (the holds of the ramps and doublets, and the level flight before and after)."""
        cmd = self.rows["cmd"]
        n = cmd.shape[0]
        T = self.component.period_s if self.component is not None else 0.01
        w = int(round(after_s / T))
        change = np.zeros(n, dtype=bool)
        change[1:] = np.any(np.abs(np.diff(np.nan_to_num(cmd), axis=0)) > 1e-12, axis=1)
        last = np.maximum.accumulate(np.where(change, np.arange(n), -w - 1))
        return (np.arange(n) - last) >= w

    def metrics(self) -> dict:
        """Errors (deg, deg/s): RMS, peak, RMS over the last quarter of the run ("late"), RMS
        over the settled samples (:meth:`settled_mask`), ISE (4.138) in deg²·s; EnKF mean
        NEES and its expected value (the state dimension)."""
        T = self.component.period_s if self.component is not None else 0.01
        p = self.params
        out = {"experiment": p.experiment, "estimator": p.estimator, "case": p.case,
               "noise": p.noise, "tf_s": p.tf_s, "n_samples": int(self.t.size),
               "diverged": self.diverged, "diverged_at_s": self.diverged_at_s}
        if self.t.size == 0:
            return out
        late = slice(3 * self.t.size // 4, None)
        errs = {"alpha": self.alpha_error_deg()}
        if p.experiment != "E5":
            errs["beta"] = self.beta_error_deg()
        ref = self.rows["err_ref"] / DEG
        rate = self.rows["rate_err"] / DEG
        if p.experiment == "E5":
            errs.update({"theta": ref[:, 0], "q": rate[:, 0]})
        elif p.experiment == "E7":
            errs.update({"phi": ref[:, 0], "theta": ref[:, 1], "psi": ref[:, 2],
                         "p": rate[:, 0], "q": rate[:, 1], "r": rate[:, 2]})
        else:
            errs.update({"alpha_track": ref[:, 0], "beta_track": ref[:, 1],
                         "p": rate[:, 0], "q": rate[:, 1], "r": rate[:, 2]})
        settled = self.settled_mask()
        for name, e in errs.items():
            out[f"{name}_rms"] = _rms(e)
            out[f"{name}_peak"] = _peak(e)
            out[f"{name}_late_rms"] = _rms(e[late])
            out[f"{name}_settled_rms"] = _rms(e[settled])
            out[f"ise_{name}"] = ise(self.t, e)
        out["settled_fraction"] = float(np.mean(settled))
        meas = self.rows["rate_err_meas"] / DEG
        for j, name in enumerate(("q",) if p.experiment == "E5" else ("p", "q", "r")):
            out[f"ise_{name}_meas"] = ise(self.t, meas[:, j])
        out["alpha_err0_deg"] = float(errs["alpha"][0])
        nees = self.rows["nees"][:, 0]
        if np.any(np.isfinite(nees)):
            out["nees_mean"] = float(np.nanmean(nees))
            out["nees_dim"] = 9 if p.experiment != "E5" else 4
            out["nees_aero_mean"] = float(np.nanmean(self.rows["nees_aero"][:, 0]))
            out["nees_aero_dim"] = 2 if p.experiment != "E5" else 1
        x = self.rows["x"]
        out["alpha_min_deg"] = float(x[:, ALPHA].min() / DEG)
        out["alpha_max_deg"] = float(x[:, ALPHA].max() / DEG)
        out["beta_peak_deg"] = _peak(x[:, BETA] / DEG)
        out["surface_peak_deg"] = _peak(self.rows["surfaces"] / DEG)
        return out


def run_loop(params) -> LoopResult:
    """Build the component of ``params`` (LoopParams or dict) and run its closed loop."""
    p = params if isinstance(params, LoopParams) else LoopParams.from_dict(params)
    return simulate(_component(p), p)


def run_e5(**params) -> LoopResult:
    """E5 closed loop; keyword arguments as :class:`LoopParams`."""
    return run_loop(LoopParams(experiment="E5", **params))


def run_e7(**params) -> LoopResult:
    """E7 closed loop; keyword arguments as :class:`LoopParams`."""
    return run_loop(LoopParams(experiment="E7", **params))


def run_e9(**params) -> LoopResult:
    """E9 closed loop; keyword arguments as :class:`LoopParams` (noise defaults to "e9")."""
    params.setdefault("noise", "e9")
    return run_loop(LoopParams(experiment="E9", **params))
