"""The parameters that every node of the graph declares, and those of every stage node.

:data:`GRAPH_NODE_PARAMETERS`: every ghv_ros node (``nodes/base.GhvNode``: lifecycle start, the
run id, the graph's clock mode and stage rates, a publisher withheld by fault injection).
:data:`FAULT_DROP_PARAMETERS`: every subscriber that can drop a seeded fraction of its samples
(the stage nodes and the recorder). :data:`STAGE_PARAMETERS`: every stage node besides those
(``nodes/stage.StageNode``: the input gate, staleness, a stage stopped by fault injection, the
realtime rate and latency watch). :data:`REFERENCE_LIMITS_PARAMETERS`: the consumers of
``reference/command`` (position_ndi; velocity_ndi with the chapter-7 laws). Declared from these schemas (``declare_schema``) and listed
in docs/parameters.md (``tools/parameter_table.py``). ROS-free.
"""

from __future__ import annotations

from ghv_ros.graph import CLOCK_MODES, DEFAULT_RATES_HZ
from ghv_ros.runtime.parameters import ParamSpec

GRAPH_NODE_PARAMETERS = (
    ParamSpec("autostart", True, "configure and activate at start; false: wait for a lifecycle manager "
              "(ghv launch sets false and brings the graph up itself)"),
    ParamSpec("run_id", "", "the run's id, set by ghv launch; carried by the bring-up and end-of-run "
              "reports, so that two runs never mix"),
    ParamSpec("fault.no_publisher_topics", ("",), "fault injection: topics whose publisher this node "
              "never creates (its bring-up then cannot complete)"),
    ParamSpec("graph.clock_mode", "lockstep", "graph clock mode", choices=CLOCK_MODES),
) + tuple(ParamSpec(f"graph.{stage}_rate_hz", rate, f"rate of the {stage} stage", "Hz", 0.1, 10000.0)
          for stage, rate in DEFAULT_RATES_HZ.items())

FAULT_DROP_PARAMETERS = (
    ParamSpec("fault.drop_topics", ("",), "fault injection: topics of which this subscriber drops a "
              "fraction"),
    ParamSpec("fault.drop_fraction", 0.0, "fault injection: fraction of the samples of "
              "fault.drop_topics dropped", "", 0.0, 1.0),
    ParamSpec("fault.drop_seed", 0, "fault injection: seed of the drop decisions", "", 0, 2**62),
)

STAGE_PARAMETERS = (
    ParamSpec("max_stamp_ahead_s", 1.0, "an input stamped more than this after the node's clock is "
              "rejected, simulated (0: no limit)", "s", 0.0, 3600.0),
    ParamSpec("stale_timeout_s", 1.0, "an input whose newest valid sample is older than this at an "
              "instant is stale, simulated (0: never stale)", "s", 0.0, 3600.0),
    ParamSpec("fault.stop_at_s", -1.0, "fault injection: from this simulated time on the stage "
              "computes and publishes nothing, as a stage that hangs (negative: never)", "s", -1.0, 1e6),
    ParamSpec("watch.window_s", 2.0, "realtime: sliding window of the input rate and latency watch, "
              "simulated", "s", 0.05, 3600.0),
    ParamSpec("watch.min_rate_fraction", 0.9, "realtime: an input below this fraction of its "
              "producer's set rate over the window is reported slow", "", 0.01, 1.0),
    ParamSpec("watch.max_latency_s", 0.05, "realtime: a sample arriving more than this after its "
              "stamp (node clock) is late, simulated", "s", 0.001, 3600.0),
    ParamSpec("watch.max_late_fraction", 0.1, "realtime: an input with more than this fraction of "
              "late samples over the window is reported late", "", 0.0, 0.99),
)

#: The command limits of a reference consumer (``runtime/input_gate.CommandLimits``): defaults
#: beyond the unstart ellipses at Mach 6 and the controllers' model fit, and wide enough for
#: every experiment's commands, so that they change no run.
#: The NDI stages' treatment of an instant whose input sample was lost (``nodes/stage.py``).
LOST_SAMPLE_POLICY = ParamSpec("lost_sample_policy", "hold_output", "an instant whose input sample was dropped "
                               "or rejected: computed with the last valid sample (hold_input) or not computed, "
                               "the last output published again (hold_output)", choices=("hold_input", "hold_output"))

REFERENCE_LIMITS_PARAMETERS = (
    ParamSpec("reference_limits.alpha_deg", (-10.0, 20.0), "[low, high] of the α commands; a command "
              "beyond is clipped (and counted), beyond the physical bounds rejected", "deg"),
    ParamSpec("reference_limits.beta_deg", (-8.0, 8.0), "[low, high] of the β commands", "deg"),
    ParamSpec("reference_limits.rate_dps", 200.0, "|p|, |q|, |r| command limit", "deg/s", 0.1, 1145.0),
)


def global_parameters() -> frozenset[str]:
    """The parameters a ``/**`` section may set: those that more than one node declares, taken
    from their schemas (the graph's clock mode and stage rates, the flight condition, the
    assumed-model perturbation, the F-16 trim, every stage's input guard, fault injection and
    rate watch, the observer-based law settings, the reference consumers' limits) and the ROS
    ``use_sim_time``. Anything else there is a typo that no node would read. (The schema modules
    are imported here, when a file is checked, not when this module is.)"""
    from ghv_ros.stages.assumed_model import ASSUMED_MODEL_PARAMETERS
    from ghv_ros.stages.observer_based_law import OBSERVER_BASED_PARAMETERS
    from ghv_ros.stages.plant_parameters import F16_TRIM_PARAMETERS, FLIGHT_CONDITION

    per_node = ("autostart", "run_id", "fault.no_publisher_topics", "fault.stop_at_s")  # one node's own
    schemas = (GRAPH_NODE_PARAMETERS + FAULT_DROP_PARAMETERS + STAGE_PARAMETERS + (LOST_SAMPLE_POLICY,)
               + REFERENCE_LIMITS_PARAMETERS + FLIGHT_CONDITION + F16_TRIM_PARAMETERS + ASSUMED_MODEL_PARAMETERS
               + OBSERVER_BASED_PARAMETERS)
    return frozenset({"use_sim_time"} | {s.name for s in schemas if s.name not in per_node})
