"""`ghv sim`: the node graph's components in one process, with the graph's semantics.

The oracle of the ROS graph and the fast runner for batch work. It reads the same ROS-format
parameter files as ``ghv launch`` (``/**`` and per-node sections, later files win), builds the
same components with the same validation (``runtime/config_io.py``) and evaluates the same
schedule (``runtime/schedule.py``): at every instant t, in dependency order,

    plant output x(t) -> sensors(t) -> estimator(t) -> unstart monitor(t) -> reference(t)
    -> position-level NDI(t) -> velocity-level NDI(t) -> plant holds the command over [t, t + P)

each stage stepping only at the instants of its own period and reading its producers' latest
samples at or before t. A lockstep graph run with the same files gives the same numbers.

Scope: the GHV 6-DOF graph with the truth estimator and the two-loop NDI laws (tracking, SMSC,
BFSC), i.e. experiments E1-E4; the observer-based experiments E5, E7, E9 (``velocity_ndi: law:
observer_based``, :func:`fly_observer_based`, also the loop of ``sim/observer_loops.py``): plant
(GHV longitudinal or 6-DOF) -> sensors -> estimator (truth, observer, EnKF; fed the velocity
stage's command and ν of t − P) -> the observer-based law, the same components as the graph's
nodes.
The chapter-7 files (E10, E11: ``velocity_ndi: law: sampled_data | continuous_zoh``): plant (F-16
or GHV 6-DOF) -> estimator (truth) -> reference (body rates) -> the chapter-7 controller every T
(:func:`_run_sampled_data`), which the lockstep graph equals bit for bit (``test_graph_e10``,
``test_graph_e11``).

A run whose plant leaves its model's domain ends there, as the plant node ends it:
:class:`~ghv_ros.sim.divergence.DivergedError`, which carries the streams up to that instant.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ghv_ros.runtime.config_io import check_declared_type, config_from_params, node_parameters
from ghv_ros.stages.position_ndi import PositionNdiComponent, PositionNdiConfig
from ghv_ros.runtime.schedule import is_due, latest_sample, period_ns
from ghv_ros.stages.velocity_law import VELOCITY_LAW
from ghv_ros.stages.velocity_ndi import VelocityNdiComponent, VelocityNdiConfig
from ghv_ros.graph import DEFAULT_RATES_HZ
from ghv_ros.models.atmosphere import dynamic_pressure, us76
from ghv_ros.models.ghv import state as sx
from ghv_ros.models.ghv.state import STATE_FIELDS
from ghv_ros.stages.estimator import ESTIMATOR_CONFIG_PARAMETERS, ESTIMATOR_KIND, ESTIMATOR_MODEL
from ghv_ros.stages.observer_based_law import LAW_RATES_PARAMETER
from ghv_ros.stages.plant_parameters import FLIGHT_CONDITION, PLANT_MODEL_PARAMETERS, plant_component
from ghv_ros.stages.reference import REFERENCE_PARAMETERS, channel_commands, channels_parameters
from ghv_ros.stages.sensors import SENSORS_PARAMETERS, sensor_model
from ghv_ros.stages.unstart_monitor import UNSTART_MONITOR_PARAMETERS, inlet_model
from ghv_ros.models.sensors import SensorModel
from ghv_ros.runtime.parameters import value_of, values_of
from ghv_ros.sim.divergence import DivergedError

# Parameters of the graph's transport and reliability (README, "Faults"): ``ghv sim`` has no
# transport, so it ignores them.
GRAPH_KEYS = ("use_sim_time", "stale_timeout_s", "max_stamp_ahead_s", "lost_sample_policy")
TRUTH_FIELDS = STATE_FIELDS


def _strip(params: dict, prefixes=("graph.", "flight.", "assumed.", "fault.", "reference_limits.")) -> dict:
    return {k: v for k, v in params.items() if k not in GRAPH_KEYS and not k.startswith(prefixes)}


def _param(params: dict, key: str, default, node: str):
    """The value of ``key`` (else ``default``), of its default's type as the node declares it
    (``config_io.check_declared_type``: ``3`` for a double is refused, as rclpy refuses it) and,
    for a double, finite; ValueError naming node and parameter."""
    value = params.get(key, default)
    check_declared_type(key, default, value, f" of node '{node}'")
    if isinstance(value, float) and not math.isfinite(value):
        raise ValueError(f"parameter '{key}' of node '{node}' = {value!r} must be finite")
    return value


def _plant_values(p_all: dict) -> dict:
    """The plant node's model parameters and the flight condition (``stages/plant_parameters.py``),
    with the node's defaults and checks; ValueError naming the parameter."""
    v = values_of(p_all["plant"], PLANT_MODEL_PARAMETERS + FLIGHT_CONDITION, "plant")
    if v["duration_s"] <= 0.0:
        raise ValueError("parameter 'duration_s' of node 'plant' must be > 0 s in ghv sim (0, the node's "
                         "default, flies until stopped)")
    return v


@dataclass
class SimResult:
    """Arrays per stream, one row per sample of its stage (stamps in s)."""

    streams: dict[str, dict[str, np.ndarray]] = field(default_factory=dict)

    def add(self, stream: str, t: float, **values) -> None:
        s = self.streams.setdefault(stream, {"t": []})
        s["t"].append(t)
        for k, v in values.items():
            s.setdefault(k, []).append(v)

    def finish(self) -> "SimResult":
        for s in self.streams.values():
            for k in list(s):
                s[k] = np.asarray(s[k])
        return self


def _stage_period_ns(files: list[str], stage: str, rate_hz: float) -> int:
    """``period_ns`` of a stage's rate; ValueError naming the parameter and the files that set it."""
    try:
        return period_ns(rate_hz=rate_hz)
    except ValueError as exc:
        key = f"graph.{stage}_rate_hz"
        where = [str(f) for f in files if key in Path(f).read_text()][-1:]
        raise ValueError(f"parameter '{key}'" + (f" (set in {', '.join(where)})" if where else "")
                         + f": {exc}") from None


NODES = ("plant", "sensors", "estimator", "reference", "position_ndi", "velocity_ndi", "unstart_monitor")


def graph_parameters(files: list[str]) -> dict[str, dict]:
    """{node: its parameters} of the parameter ``files`` (``/**`` and its own sections, later
    files win), for every stage of the graph."""
    return {n: node_parameters(files, n) for n in NODES}


def stage_periods(files: list[str], p_all: dict) -> dict[str, int]:
    """{stage: period, ns} of the ``graph.<stage>_rate_hz`` parameters."""
    g = p_all["plant"]
    return {s: _stage_period_ns(files, s, _param(g, f"graph.{s}_rate_hz", r, "plant"))
            for s, r in DEFAULT_RATES_HZ.items()}


def two_loop_components(p_all: dict, periods: dict, flight: dict | None = None) -> tuple:
    """(trim, position-level, velocity-level component) of the two-loop GHV laws, as the NDI
    nodes build them: their parameters, one assumed model for both levels, at the flight
    condition ``flight`` (``flight.mach``, ``flight.altitude_ft``; default: the files')."""
    from ghv_ros.stages.assumed_model import ASSUMED_MODEL_PARAMETERS, assumed_model_of

    pv = _plant_values(p_all) if flight is None else flight
    pn, vn = p_all["position_ndi"], p_all["velocity_ndi"]
    trim, assumed = assumed_model_of(values_of(pn, ASSUMED_MODEL_PARAMETERS, "position_ndi"),
                                     pv["flight.mach"], pv["flight.altitude_ft"])
    pos = PositionNdiComponent(config_from_params(
        PositionNdiConfig, _strip(pn), " (position_ndi)",
        {"period_s": periods["position_ndi"] * 1e-9, "throttle_default": float(trim.u[4])}), assumed)
    vel = VelocityNdiComponent(config_from_params(
        VelocityNdiConfig, _strip(vn), " (velocity_ndi)",
        {"period_s": periods["velocity_ndi"] * 1e-9, "vt_cmd_fps": float(trim.x[sx.VT]),
         "throttle_trim": float(trim.u[4])}), assumed)
    return trim, pos, vel


def run(files: list[str], progress=None, tuning=None) -> SimResult:
    """Run the experiment of the parameter ``files``; ``progress(t, t_end)`` is called each second.

    ``tuning``: run-time gain changes, a list of ``(t_s, node, {field: value})`` with node
    ``"position_ndi"`` or ``"velocity_ndi"``: the component's ``set_gains(**gains)`` is called
    at the start of that stage's first instant at or after t_s, before its step, as the node
    does with a change accepted through its parameter service (``nodes/tuning.py``). The
    two-loop GHV laws only."""
    p_all = graph_parameters(files)
    periods = stage_periods(files, p_all)
    pv = _plant_values(p_all)

    vel_law = value_of(p_all["velocity_ndi"], VELOCITY_LAW, "velocity_ndi")
    if vel_law in ("observer_based", "sampled_data", "continuous_zoh") and tuning:
        raise ValueError("ghv sim: run-time tuning is for the two-loop GHV laws only")
    if vel_law == "observer_based":
        return _run_observer_based(p_all, pv, periods, progress)
    if vel_law in ("sampled_data", "continuous_zoh"):
        return _run_sampled_data(p_all, pv, periods, vel_law, progress)
    changes = sorted(((int(round(float(t_s) * 1e9)), node, dict(gains)) for t_s, node, gains in (tuning or ())),
                     key=lambda c: c[0])
    unknown = sorted({node for _, node, _ in changes} - {"position_ndi", "velocity_ndi"})
    if unknown:
        raise ValueError(f"ghv sim: tuning names {unknown}; allowed: position_ndi, velocity_ndi")
    if pv["vehicle"] != "ghv6dof":
        raise ValueError(f"ghv sim runs vehicle ghv6dof only; got {pv['vehicle']!r}")
    duration_ns = int(round(pv["duration_s"] * 1e9))
    plant = plant_component(pv)
    steps = int(round(periods["plant"] * 1e-9 / plant.config.dt_s))

    sensors = _sensors(p_all["sensors"])
    if value_of(p_all["estimator"], ESTIMATOR_KIND, "estimator") != "truth":
        raise ValueError("ghv sim supports the truth estimator only (the observers run in their own loops)")

    inlet = inlet_model(values_of(p_all["unstart_monitor"], UNSTART_MONITOR_PARAMETERS, "unstart_monitor"))

    rp = _strip(p_all["reference"])
    rv = values_of(rp, REFERENCE_PARAMETERS, "reference")
    if rv["command_type"] != "angles_aero":
        raise ValueError("ghv sim's two-loop graph needs command_type angles_aero")
    offsets = {"alpha": plant.trim.x[sx.ALPHA]} if rv["add_trim_alpha"] else None
    commands = channel_commands(values_of(rp, channels_parameters(("alpha", "beta")), "reference"),
                                ("alpha", "beta"), offsets)

    trim, pos, vel = two_loop_components(p_all, periods, pv)

    out = SimResult()
    last: dict[str, object] = {}
    t_ns = 0
    next_report = 1_000_000_000
    while True:
        t = t_ns * 1e-9
        if is_due(t_ns, periods["plant"]):
            x = plant.x.copy()
            truth = dict(zip(TRUTH_FIELDS, x))
            truth["mach"] = plant.mach
            last["truth"] = (t_ns, truth)
            out.add("truth/state", t, x=x, mach=truth["mach"],
                    qbar=dynamic_pressure(us76(float(x[sx.H])).rho, float(x[sx.VT])), throttle=plant.throttle)
            position, rate, commanded, pos_lim, rate_lim = plant.actuator_state()  # as the plant node publishes
            out.add("truth/actuators", t, position=position, rate=rate, commanded=commanded,
                    position_limited=pos_lim, rate_limited=rate_lim, throttle=plant.throttle)
        truth = last["truth"][1]
        if is_due(t_ns, periods["sensors"]):
            out.add("sensors/measurement", t, **sensors.measure(truth))
        if is_due(t_ns, periods["estimator"]):
            x_hat = np.array([truth[f] for f in TRUTH_FIELDS])
            x_hat[sx.NORTH] = x_hat[sx.EAST] = 0.0  # north, east are not part of the estimate
            last["estimate"] = x_hat
            out.add("estimate/state", t, x=x_hat)
        if is_due(t_ns, periods["unstart_monitor"]):
            last["unstarted"] = inlet.update(truth["mach"], truth["alpha"], truth["beta"])
            out.add("inlet/status", t, unstarted=last["unstarted"])
        if is_due(t_ns, periods["reference"]):
            last["reference"] = (commands["alpha"](t), commands["beta"](t))
            out.add("reference/command", t, alpha=last["reference"][0], beta=last["reference"][1])
        if is_due(t_ns, periods["position_ndi"]):
            changes = _tune(changes, "position_ndi", pos, t_ns)
            po = pos.step(t, last["estimate"], list(last["reference"]), bool(last["unstarted"]))
            last["rates"] = po.body_rate_cmd
            out.add("control/body_rate_command", t, rates=po.body_rate_cmd.copy())
        if is_due(t_ns, periods["velocity_ndi"]):
            changes = _tune(changes, "velocity_ndi", vel, t_ns)
            vo = vel.step(t, last["estimate"], last["rates"])
            last["command"] = (vo.surfaces_rad.copy(), vo.throttle)
            out.add("control/surface_command", t, deflection=vo.surfaces_rad.copy(), throttle=vo.throttle)
        if t_ns >= duration_ns:
            break
        # The plant applies the velocity stage's latest command at or before t and integrates.
        if is_due(t_ns, periods["plant"]):
            if "command" in last and latest_sample(t_ns, periods["velocity_ndi"]) <= t_ns:
                plant.set_command(*last["command"])
            plant.advance(steps)  # as the plant node
            if not np.all(np.isfinite(plant.x)):
                raise DivergedError(t, "non-finite plant state", out.finish())
        t_ns += min(periods.values()) if len(set(periods.values())) == 1 else _gcd_step(periods)
        if progress is not None and t_ns >= next_report:
            progress(t_ns * 1e-9, duration_ns * 1e-9)
            next_report += 1_000_000_000
    return out.finish()


def _tune(changes: list, node: str, component, t_ns: int) -> list:
    """Apply the changes of ``node`` due at instant t_ns (ns) to ``component``; the rest."""
    rest = []
    for change in changes:
        if change[1] == node and change[0] <= t_ns:
            component.set_gains(**change[2])
        else:
            rest.append(change)
    return rest


def _sensors(sp: dict) -> SensorModel:
    """The sensors node's model from its parameters (``stages/sensors.py``)."""
    return sensor_model(values_of(sp, SENSORS_PARAMETERS, "sensors"))


def _run_observer_based(p_all: dict, pv: dict, periods: dict, progress=None) -> SimResult:
    """E5 / E7 / E9 files: every stage at the one common period T (the law's, 10 ms), as the
    lockstep graph runs them. At t_k: plant output x(t_k) -> sensors -> estimator (its applied
    input and ν from the velocity stage's outputs up to t_{k−1}, ``AppliedInputHistory``) ->
    the observer-based law (``nodes/velocity_ndi.py``) -> the plant holds the command over
    [t_k, t_{k+1})."""
    from ghv_ros.stages.estimator import EstimatorComponent, EstimatorConfig
    from ghv_ros.stages.observer_based_law import law_component, law_rates_mode, loop_params_from_graph

    used = {periods[s] for s in ("plant", "sensors", "estimator", "velocity_ndi")}
    if len(used) != 1:
        raise ValueError("ghv sim runs the observer-based experiments with one rate for plant, sensors, "
                         f"estimator and velocity_ndi; got periods {sorted(used)} ns")
    P = used.pop()
    if (pv["flight.mach"], pv["flight.altitude_ft"]) != (6.0, 80_000.0):
        raise ValueError("the observer-based laws are built at the Mach 6, 80,000 ft trim only")
    vehicle = pv["vehicle"]
    if vehicle not in ("ghv_longitudinal", "ghv6dof"):
        raise ValueError(f"observer-based experiments fly the GHV; got vehicle {vehicle!r}")
    plant = plant_component(pv)
    steps = int(round(P * 1e-9 / pv["dt_s"]))
    sensors = _sensors(p_all["sensors"])

    ep = _strip(p_all["estimator"], prefixes=("graph.", "flight.", "assumed.", "fault.", "reference_limits.",
                                              "observer_based."))
    kind = value_of(ep, ESTIMATOR_KIND, "estimator")
    ep.pop("estimator", None)
    vp = p_all["velocity_ndi"]
    params = loop_params_from_graph(vp, kind if kind in ("observer", "enkf", "truth") else "observer")
    law = law_component(params)
    if abs(law.period_s * 1e9 - P) > 1:
        raise ValueError(f"the observer-based laws run at T = {law.period_s:g} s; the graph's period is {P * 1e-9:g} s")
    est = None
    if kind != "truth":
        model = value_of(ep, ESTIMATOR_MODEL, "estimator")
        ep.pop("model", None)
        unknown = sorted(set(ep) - {s.name for s in ESTIMATOR_CONFIG_PARAMETERS})
        if unknown:
            raise ValueError(f"node 'estimator' has no parameter(s) {unknown}; with estimator '{kind}' its "
                             f"parameters are: {', '.join(s.name for s in ESTIMATOR_CONFIG_PARAMETERS)}")
        ecfg = config_from_params(EstimatorConfig, values_of(ep, ESTIMATOR_CONFIG_PARAMETERS, "estimator"),
                                  " (estimator)", {"estimator": kind, "model": model, "experiment": params.experiment})
        est = EstimatorComponent(ecfg, law, law.trim.x)
    law_rates = law_rates_mode(value_of(vp, LAW_RATES_PARAMETER, "velocity_ndi"), kind)
    return fly_observer_based(plant, sensors, law, est, law_rates, P, steps, int(round(pv["duration_s"] * 1e9)),
                              progress=progress)


#: The physical domain of the observer-based loops: outside it the run has diverged.
OBSERVER_BASED_DOMAIN = {"vt_fps": (1000.0, 20000.0), "h_ft": (-10_000.0, 250_000.0), "aero_angle_deg": 45.0}


def _check_domain(t: float, x: np.ndarray, what: str = "truth") -> None:
    """DivergedError when ``x`` (12,) leaves :data:`OBSERVER_BASED_DOMAIN` (the estimate: its α, β)."""
    lim = OBSERVER_BASED_DOMAIN["aero_angle_deg"] * math.pi / 180.0
    if what == "estimate":
        if not (np.all(np.isfinite(x)) and abs(x[sx.ALPHA]) < lim and abs(x[sx.BETA]) < lim):
            raise DivergedError(t, "estimate left |alpha|, |beta| < 45 deg")
        return
    if not np.all(np.isfinite(x)):
        raise DivergedError(t, "non-finite truth state")
    (v0, v1), (h0, h1) = OBSERVER_BASED_DOMAIN["vt_fps"], OBSERVER_BASED_DOMAIN["h_ft"]
    if not (v0 < x[sx.VT] < v1 and h0 < x[sx.H] < h1):
        raise DivergedError(t, f"VT = {x[sx.VT]:.0f} ft/s, h = {x[sx.H]:.0f} ft out of range")
    if abs(x[sx.ALPHA]) > lim or abs(x[sx.BETA]) > lim:
        raise DivergedError(t, f"alpha {math.degrees(x[sx.ALPHA]):.1f} deg, beta {math.degrees(x[sx.BETA]):.1f} deg")


def adaptive_terms(diagnostics: dict, nu1: bool, n_w: int) -> tuple[np.ndarray, np.ndarray]:
    """(ν, ν2) of an observer-based law's output, each (n_w,): ν = Ŵᵀb(xc) of (4.59) / (5.60), or
    with ``nu1`` only its α̂-independent part ν1 ((4.62) / (5.63)); zeros where the law has none."""
    nu = np.atleast_1d(np.asarray(diagnostics.get("nu1" if nu1 else "nu", np.zeros(n_w)), float))
    return nu, np.atleast_1d(np.asarray(diagnostics.get("nu2", np.zeros(n_w)), float))


def fly_observer_based(plant, sensors, law, est, law_rates: str, period_ns: int, steps: int, duration_ns: int,
                       progress=None, final_instant: bool = True, on_sample=None) -> SimResult:
    """The closed loop of the observer-based experiments (E5, E7, E9), every stage at the law's
    period T = ``period_ns``, as the lockstep graph runs them. At t_k = k·T: plant output x(t_k)
    -> sensors -> estimator (its applied input and ν from the law's outputs up to t_{k−1},
    ``AppliedInputHistory``) -> the observer-based law (``nodes/velocity_ndi.py``) -> the plant
    holds the command over [t_k, t_{k+1}) (``steps`` plant steps).

    Parameters
    ----------
    plant, sensors, law, est
        The plant component (``plant_component``), the sensor model, the law component
        (``ObserverBasedNdiComponent``) and the estimator component (None: the truth passed
        through, as the truth estimator node).
    law_rates : "measured" or "estimated"
        The rates in the law's xc (``law_rates_mode``).
    duration_ns : int
        The run ends at t = duration; with ``final_instant`` the stages also compute that last
        instant (as the graph does), otherwise the run is the samples k·T < duration.
    on_sample : callable, optional
        ``on_sample(k, t_k, x, estimate, out, x_after)`` after each sample's plant advance:
        x (12,) the truth at t_k, ``estimate`` the ``EstimatorOutput``, ``out`` the law's
        output, x_after the truth at t_k+1.

    Returns
    -------
    SimResult
        Streams ``truth/state``, ``sensors/measurement``, ``estimate/state`` (``x``, ``std``:
        the EnKF's ensemble 1-σ of its filter states), ``control/surface_command``.

    Raises
    ------
    DivergedError
        When the truth or the estimate leaves :data:`OBSERVER_BASED_DOMAIN` or a component fails
        on its numbers; ``result`` holds the streams of the samples up to then.
    """
    from ghv_ros.models.ghv.longitudinal import GhvLongitudinal
    from ghv_ros.stages.estimator import EstimatorOutput

    six = law.config.experiment != "E5"
    n_w = 3 if six else 1
    T = law.period_s
    hist = None if est is None else est.history(law.trim.u[:4], float(law.trim.u[4]))
    n_std = 0 if est is None else len(est.idx)
    out = SimResult()
    t_ns, k = 0, 0
    next_report = 1_000_000_000
    last_out = None
    x = plant.x.copy()
    while final_instant or t_ns < duration_ns:
        t = t_ns * 1e-9
        tk = k * T  # the loop's (and the nodes') k·T
        try:
            _check_domain(tk, x)
            truth = dict(zip(TRUTH_FIELDS, x))
            truth["mach"] = plant.mach
            out.add("truth/state", t, x=x, mach=truth["mach"], throttle=plant.throttle)
            y = sensors.measure(truth)
            out.add("sensors/measurement", t, **y)
            if est is None:
                estimate = EstimatorOutput(x.copy(), None, None)
            else:
                if last_out is not None:
                    nu, nu2 = adaptive_terms(last_out.diagnostics, est.config.use_nu == "nu1", n_w)
                    hist.push(last_out.surfaces_rad, last_out.throttle, nu, nu2)
                surf, thr, nu_a, nu2_a = hist.applied()
                estimate = est.step(tk, y, surf, thr, nu_a, nu2_a, x)
            x_hat, rates_hat, cov = estimate
            _check_domain(tk, x_hat, "estimate")
            out.add("estimate/state", t, x=np.asarray(x_hat, float).copy(),
                    std=np.full(n_std, np.nan) if cov is None else np.sqrt(np.diag(cov)))
            x_meas = np.array([y["airspeed"], y["phi"], y["theta"], y["psi"], math.nan, math.nan,
                               y["p"], y["q"], y["r"], 0.0, 0.0, y["altitude"]])
            if law_rates == "estimated" and rates_hat is not None:
                x_meas[sx.BODY_RATES] = rates_hat if six else (0.0, float(rates_hat), 0.0)
            if six:
                lo = law.step(tk, x_meas, float(x_hat[sx.ALPHA]), float(x_hat[sx.BETA]), rates_hat)
            else:
                lo = law.step(tk, GhvLongitudinal.from_six_dof_state(x_meas), float(x_hat[sx.ALPHA]), 0.0,
                              rates_hat)
            last_out = lo
            out.add("control/surface_command", t, deflection=lo.surfaces_rad.copy(), throttle=lo.throttle)
            if t_ns >= duration_ns:
                break
            plant.set_command(lo.surfaces_rad, lo.throttle)
            plant.advance(steps)  # as the plant node
            x_after = plant.x.copy()
        except DivergedError as exc:
            raise DivergedError(exc.t, exc.reason, out.finish()) from None
        except (ValueError, ArithmeticError, np.linalg.LinAlgError) as exc:
            raise DivergedError(tk, f"{type(exc).__name__}: {exc}", out.finish()) from None
        if on_sample is not None:
            on_sample(k, tk, x, estimate, lo, x_after)
        x = x_after
        t_ns += period_ns
        k += 1
        if progress is not None and t_ns >= next_report:
            progress(t_ns * 1e-9, duration_ns * 1e-9)
            next_report += 1_000_000_000
    return out.finish()


def _gcd_step(periods: dict[str, int]) -> int:
    step = 0
    for p in periods.values():
        step = math.gcd(step, p)
    return step


def _run_sampled_data(p_all: dict, pv: dict, periods: dict, law: str, progress=None) -> SimResult:
    """E10 / E11 files (``velocity_ndi: law: sampled_data | continuous_zoh``): the graph's chapter-7
    stages in one process, each at its own period, as the lockstep graph runs them. At t, in
    dependency order: plant output x(t) (F-16 or GHV 6-DOF, ``plant_component``) -> estimator
    (truth) -> reference (the body-rate profile of channels p, q, r) -> at the velocity stage's
    instants nT the chapter-7 controller (``sampled_data_controller``, T = its period) on the
    estimate and the command of t, clipped to ``reference_limits.rate_dps`` as the node's input
    gate clips it -> the plant holds the latest command over [t, t + P). The sensors stage
    feeds nothing here and is not run.

    Streams: ``truth/state`` (x in ``STATE_FIELDS`` order), ``estimate/state``,
    ``reference/command`` (p, q, r as the reference node publishes them), ``control/surface_command``
    and ``control/velocity_diagnostics`` (``y_star``, ``e``, ``r``: the law's desired output
    y*_n, y(nT) - y*_n and its (clipped) command r_n, rad/s; ``command_limited``)."""
    from types import SimpleNamespace

    from ghv_ros.runtime.graph_parameters import REFERENCE_LIMITS_PARAMETERS
    from ghv_ros.runtime.input_gate import BODY_RATES, CommandLimits, clip_reference
    from ghv_ros.stages.assumed_model import ASSUMED_MODEL_PARAMETERS
    from ghv_ros.stages.plant_parameters import F16_TRIM_PARAMETERS
    from ghv_ros.stages.sampled_data_velocity_ndi import (SAMPLED_DATA_PARAMETERS, check_plant_vehicle,
                                                          law_state, sampled_data_controller)

    vp = p_all["velocity_ndi"]
    unknown = sorted(k for k in _strip(vp) if k != "law" and not k.startswith(("sampled_data.", "f16.")))
    if unknown:
        raise ValueError(f"node 'velocity_ndi' with law '{law}' has no parameter(s) {unknown}; its law "
                         "parameters are sampled_data.* (docs/parameters.md)")
    values = {k.split(".", 1)[1]: v for k, v in values_of(vp, SAMPLED_DATA_PARAMETERS, "velocity_ndi").items()}
    vehicle = values["vehicle"]
    check_plant_vehicle(vehicle, pv["vehicle"])
    if value_of(p_all["estimator"], ESTIMATOR_KIND, "estimator") != "truth":
        raise ValueError("the chapter-7 laws (E10, E11) fly on the truth estimate: parameter 'estimator' of "
                         "node 'estimator' must be 'truth'")
    rp = _strip(p_all["reference"])
    if value_of(rp, REFERENCE_PARAMETERS[0], "reference") != "body_rates":
        raise ValueError(f"law '{law}' of node 'velocity_ndi' needs 'command_type' of node 'reference' = body_rates")
    commands = channel_commands(values_of(rp, channels_parameters(("p", "q", "r")), "reference"), ("p", "q", "r"))
    rate_limit = value_of(vp, REFERENCE_LIMITS_PARAMETERS[2], "velocity_ndi")
    limits = CommandLimits(rate_rad_s=rate_limit * math.pi / 180.0)
    if vehicle == "f16":
        flight, seed = values_of(vp, F16_TRIM_PARAMETERS, "velocity_ndi"), -1
    else:
        flight = {"flight.mach": pv["flight.mach"], "flight.altitude_ft": pv["flight.altitude_ft"]}
        seed = value_of(vp, ASSUMED_MODEL_PARAMETERS[0], "velocity_ndi")
    ctrl = sampled_data_controller(values, law, periods["velocity_ndi"] / 1e9, flight, seed)

    plant = plant_component(pv)
    steps = int(round(periods["plant"] * 1e-9 / pv["dt_s"]))
    duration_ns = int(round(pv["duration_s"] * 1e9))
    out = SimResult()
    last: dict[str, object] = {}
    t_ns = 0
    step_ns = _gcd_step(periods)
    next_report = 1_000_000_000
    while True:
        t = t_ns * 1e-9
        if is_due(t_ns, periods["plant"]):
            if vehicle == "f16":
                f = plant.truth_fields()
                x = np.array([f[n] for n in TRUTH_FIELDS])
            else:
                x = plant.x.copy()
            last["truth"] = x
            out.add("truth/state", t, x=x, throttle=plant.throttle)
        if is_due(t_ns, periods["estimator"]):
            x_hat = last["truth"].copy()
            x_hat[sx.NORTH] = x_hat[sx.EAST] = 0.0  # north, east are not part of the estimate
            last["estimate"] = x_hat
            out.add("estimate/state", t, x=x_hat)
        if is_due(t_ns, periods["reference"]):
            p, q, r = (commands[c](t) for c in ("p", "q", "r"))
            last["reference"] = (p, q, r)
            out.add("reference/command", t, p=p, q=q, r=r)
        if is_due(t_ns, periods["velocity_ndi"]):
            ref = SimpleNamespace(command_type=BODY_RATES, **dict(zip(("p", "q", "r"), last["reference"])))
            clip_reference(ref, limits)
            rates = [ref.p, ref.q, ref.r]
            vo = ctrl.step(t, law_state(vehicle, dict(zip(TRUTH_FIELDS, last["estimate"]))), rates)
            last["command"] = (vo.surfaces_rad.copy(), vo.throttle)
            d = vo.diagnostics
            out.add("control/surface_command", t, deflection=vo.surfaces_rad.copy(), throttle=vo.throttle)
            out.add("control/velocity_diagnostics", t, y_star=np.asarray(d["y_star_rad_s"], float).copy(),
                    e=np.asarray(d["e_rad_s"], float).copy(), r=np.array(rates),
                    command_limited=float(d.get("command_limited", 0.0)))
        if t_ns >= duration_ns:
            break
        if is_due(t_ns, periods["plant"]):
            if "command" in last:
                plant.set_command(*last["command"])
            try:
                plant.advance(steps)  # as the plant node
            except (FloatingPointError, ValueError) as exc:  # the plant node ends the run here
                raise DivergedError(t, str(exc), out.finish()) from None
            if not np.all(np.isfinite(plant.x)):
                raise DivergedError(t, "non-finite plant state", out.finish())
        t_ns += step_ns
        if progress is not None and t_ns >= next_report:
            progress(t_ns * 1e-9, duration_ns * 1e-9)
            next_report += 1_000_000_000
    return out.finish()
