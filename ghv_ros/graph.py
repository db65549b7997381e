"""The stages of the node graph, their default rates and the topics each produces (ROS-free).

Every node declares the rates of *all* stages (parameters ``graph.<stage>_rate_hz``, normally set
once for every node by the ``/**:`` section of the experiment's parameter file), so that a
consumer knows each producer's period and can apply the latency semantics of
``ghv_ros.components.schedule``. ``graph.clock_mode`` is ``lockstep`` or ``realtime``.
"""

from __future__ import annotations

from ghv_ros.topics import TOPICS

#: stage -> default rate, Hz. The plant's rate here is its *output* rate (it integrates at 1/dt_s).
DEFAULT_RATES_HZ: dict[str, float] = {
    "plant": 100.0,
    "sensors": 100.0,
    "estimator": 100.0,
    "position_ndi": 100.0,
    "velocity_ndi": 100.0,
    "unstart_monitor": 100.0,
    "reference": 100.0,
}

CLOCK_MODES = ("lockstep", "realtime")

#: Nodes that subscribe to truth/state: the plant starts once all of those launched are there.
TRUTH_SUBSCRIBERS = ("sensors", "estimator", "unstart_monitor", "recorder")

#: Every node of the graph (``ghv launch`` starts a selection of them) and the other sections a
#: parameter file may hold.
NODES = ("plant", "sensors", "estimator", "position_ndi", "velocity_ndi", "unstart_monitor",
         "reference", "recorder")
FILE_SECTIONS = ("/**", "launcher") + NODES

#: The parameters a ``/**`` section may set: those that more than one node declares (the graph's
#: rates and clock mode, the flight condition, the assumed-model perturbation, the F-16 trim) and
#: the ROS ones every node has. Anything else there is a typo that no node would read.
GLOBAL_PARAMETERS = frozenset(
    {"use_sim_time", "graph.clock_mode"}
    | {f"graph.{stage}_rate_hz" for stage in DEFAULT_RATES_HZ}
    | {"flight.mach", "flight.altitude_ft", "assumed.uncertainty_seed", "assumed.min_relative",
       "f16.vt_fps", "f16.altitude_ft", "f16.xcg"}
    # every stage's input guard and fault injection (nodes/stage.py, nodes/base.py)
    | {"fault.drop_topics", "fault.drop_fraction", "fault.drop_seed", "max_stamp_ahead_s",
       "stale_timeout_s", "lost_sample_policy"}
    # every stage's rate and latency watch (realtime; nodes/stage.py, components/rate_watch.py)
    | {"watch.window_s", "watch.min_rate_fraction", "watch.max_latency_s", "watch.max_late_fraction"}
    # the observer-based law settings, read by the estimator and velocity nodes
    # (components/observer_based_law.OBSERVER_BASED_PARAMETERS)
    | {f"observer_based.{k}" for k in ("preset", "case", "amplitude_deg", "doublet_about", "roll_ramp_s",
                                       "model_seed", "gamma_tv", "cm_delta_bar_rule", "doublet_width_s",
                                       "beta_rate_limit_dps", "roll_hold_gain")}
    # both NDI levels' command limits (nodes/ndi_common.py)
    | {"reference_limits.alpha_deg", "reference_limits.beta_deg", "reference_limits.rate_dps"})

#: topic -> stage that produces it
PRODUCER: dict[str, str] = {t.name: t.publisher for t in TOPICS}


def measurement_read_by_a_stage(params: dict[str, dict]) -> bool:
    """Whether a stage of the graph with these resolved parameters (node -> {name: value}) reads
    sensors/measurement (the estimator unless it passes the truth through, the velocity level
    with the observer-based law: their ``add_input`` calls), or the plant waits for it
    (``lockstep_wait_for``)."""
    return (params.get("estimator", {}).get("estimator", "truth") != "truth"
            or params.get("velocity_ndi", {}).get("law", "tracking") == "observer_based"
            or "sensors/measurement" in params.get("plant", {}).get("lockstep_wait_for", ()))


def background_nodes(params: dict[str, dict], launched: list[str]) -> list[str]:
    """Launched nodes that no stage waits for in lockstep: the recorder, and the sensors when no
    stage reads their measurements (E1-E4, E10, E11: full state feedback). ``ghv launch`` runs
    them at a lower priority (``--background-nice``) so that the loop's chain gets the cores
    first; the plant's ``recorder_lag_max_s`` keeps them from falling behind."""
    out = [n for n in ("sensors", "recorder") if n in launched]
    if "sensors" in out and measurement_read_by_a_stage(params):
        out.remove("sensors")
    return out
