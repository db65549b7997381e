"""What the position- and velocity-level NDI nodes share: the flight condition, the controllers'
assumed model (one seeded instance per process, identical in both nodes), the observer-based
law (velocity and estimator nodes) and message helpers.

Thin ROS layer: the assumed model comes from ``ghv_ros.stages.assumed_model`` and the
observer-based law from ``ghv_ros.stages.observer_based_law``, the same ROS-free code the
in-process loops (``ghv_ros.sim``) use; nothing here imports ``ghv_ros.sim``."""

from __future__ import annotations

import math

import numpy as np
from ghv_msgs.msg import AdaptiveDiagnostics, StateEstimate

from ghv_ros.models.ghv import state as sx
from ghv_ros.nodes.executable import ConfigurationError

STATE_FIELDS = sx.STATE_FIELDS[sx.FLIGHT_STATES]


def declare_flight_condition(node) -> tuple[float, float]:
    """flight.mach, flight.altitude_ft: the trim condition (normally in the /** section)."""
    from ghv_ros.stages.plant_parameters import FLIGHT_CONDITION

    v = node.declare_schema(FLIGHT_CONDITION)
    return v["flight.mach"], v["flight.altitude_ft"]


def declare_assumed_model(node):
    """(trim, assumed model): the least-squares fit at trim perturbed per Table 5.1 with
    ``assumed.uncertainty_seed`` (-1: unperturbed) and ``assumed.min_relative``
    (``stages/assumed_model.controller_assumed_model``, as the in-process loop)."""
    from ghv_ros.stages.assumed_model import ASSUMED_MODEL_PARAMETERS, assumed_model_of

    mach, h = declare_flight_condition(node)
    v = node.declare_schema(ASSUMED_MODEL_PARAMETERS)
    try:
        return assumed_model_of(v, mach, h)
    except ValueError as exc:
        raise ConfigurationError(f"node '{node.get_name()}': {exc}") from None


def declare_command_limits(node):
    """The reference consumer's command limits (``runtime/input_gate.CommandLimits``):
    ``reference_limits.alpha_deg`` [low, high] and ``reference_limits.beta_deg`` [low, high] for
    α, β commands (defaults [-10, 20] and [-8, 8] deg: beyond the unstart ellipses at Mach 6 and
    the controllers' model fit, and wide enough for every experiment's commands, so the default
    changes no run), ``reference_limits.rate_dps`` for p, q, r commands (default 200 deg/s).
    A command beyond them is clipped to them (and counted); beyond the physical bounds it is
    rejected."""
    from ghv_ros.runtime.graph_parameters import REFERENCE_LIMITS_PARAMETERS
    from ghv_ros.runtime.input_gate import DEG, CommandLimits

    v = node.declare_schema(REFERENCE_LIMITS_PARAMETERS)

    def pair(key):
        if len(v[key]) != 2 or not all(math.isfinite(x) for x in v[key]):
            raise ConfigurationError(f"parameter '{key}' of node '{node.get_name()}'{node._where(key)} = "
                                     f"{list(v[key])!r} must be two finite numbers [low, high], deg")
        return (float(v[key][0]) * DEG, float(v[key][1]) * DEG)

    alpha, beta = pair("reference_limits.alpha_deg"), pair("reference_limits.beta_deg")
    rate = v["reference_limits.rate_dps"]
    try:
        return CommandLimits(alpha, beta, rate * DEG)
    except ValueError as exc:
        raise ConfigurationError(f"node '{node.get_name()}' reference_limits: {exc}") from None


def state_vector(est: StateEstimate) -> np.ndarray:
    """StateEstimate -> Ghv6Dof state (12,); north and east are not estimated (0)."""
    x = np.zeros(12)
    for i, f in enumerate(STATE_FIELDS):
        x[i] = getattr(est, f)
    x[sx.H] = est.altitude
    if not np.all(np.isfinite(x)):
        raise ValueError(f"state estimate has non-finite fields: {dict(zip(STATE_FIELDS, x))}")
    return x


def diagnostics_msg(law: str, level: str, d: dict, t_ns: int, stamp_fn, health: dict | None = None) -> AdaptiveDiagnostics:
    """The law's diagnostics dict (and the node's input health, ``StageNode.input_health``) as
    an AdaptiveDiagnostics message stamped t."""
    msg = AdaptiveDiagnostics()
    for k, v in (health or {}).items():
        setattr(msg, k, v)
    stamp_fn(msg, t_ns)
    msg.law = law
    msg.level = level

    def vec(key):
        v = d.get(key)
        return [] if v is None else [float(a) for a in np.atleast_1d(v).ravel()]

    msg.tracking_error = vec("tracking_error")
    msg.pseudo_control = vec("nu")
    msg.weight_column_norms = vec("weight_column_norms")
    msg.lambda_hat = vec("lambda_hat_diag")
    msg.lambda_shape = [len(msg.lambda_hat)] if msg.lambda_hat else []
    msg.projection_active = bool(d.get("projection_active", 0.0))
    msg.recovery_mode = bool(d.get("recovery_active", 0.0))
    terms = [k for k in sorted(d) if k.startswith(("bounding", "f_prime", "modulation", "b_sc", "eth"))]
    msg.constraint_terms = [float(a) for k in terms for a in np.atleast_1d(d[k])]
    if law == "observer_based":  # the adaptive term ν = Ŵᵀb and its parts, for the estimator
        msg.adaptive_term, msg.adaptive_term1, msg.adaptive_term2 = vec("nu"), vec("nu1"), vec("nu2")
    if any(not math.isfinite(v) for v in msg.tracking_error):
        raise ValueError(f"{level}-level law produced a non-finite tracking error")
    return msg


def declare_observer_based_law(node, estimator: str = "observer"):
    """Declare ``observer_based.*`` and build the experiment's law component exactly as the
    in-process loop does (``stages/observer_based_law.law_component``) -> (LoopParams,
    component).
    The loops fly at the Mach 6, 80,000 ft trim only; another flight condition is refused."""
    from ghv_ros.stages.observer_based_law import (OBSERVER_BASED_PARAMETERS, law_component,
                                                       loop_params_from_graph)

    v = node.declare_schema(OBSERVER_BASED_PARAMETERS)
    mach, h = declare_flight_condition(node)
    if (mach, h) != (6.0, 80_000.0):
        raise ConfigurationError(f"node '{node.get_name()}': the observer-based laws are built at the Mach 6, "
                                 f"80,000 ft trim only (flight.mach = {mach:g}, flight.altitude_ft = {h:g})")
    try:
        p = loop_params_from_graph(v, estimator, node.get_name())
        comp = law_component(p)
    except ValueError as exc:
        raise ConfigurationError(f"node '{node.get_name()}' observer_based.*: {exc}") from None
    if abs(comp.period_s * 1e9 - node.period_ns) > 1:
        raise ConfigurationError(f"node '{node.get_name()}': the observer-based laws run at T = "
                                 f"{comp.period_s:g} s; its stage rate gives {node.period_ns * 1e-9:g} s")
    return p, comp


def measurement_dict(m) -> dict:
    """Measurement message -> the sensor model's channel dict (NaN for unmeasured channels)."""
    from ghv_ros.models.sensors import CHANNELS

    return {c: float(getattr(m, c)) for c in CHANNELS}
