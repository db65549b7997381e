"""Topic names of the node graph, their message types and QoS class, in one place.

Kept free of rclpy so that the recorder, the analysis tools and the in-process runner share the
same names. ``qos`` is "sensor" (best effort, keep last 10: a late sample is worth less than the
next one), "command" (reliable, keep last 10: a lost command would silently change the loop) or
"report" (reliable, transient-local, in both clock modes: sent once, it must reach the recorder).
"""

from typing import NamedTuple


#: End-of-run publish counts of every node (``ghv_msgs/msg/PublishCounts``), for the recorder's
#: loss accounting.
PUBLISH_COUNTS = "/ghv/publish_counts"
#: The recorder's acknowledgement of each node's counts (``std_msgs/msg/String``: the node's name),
#: which the node waits for (bounded) before it exits. Not a graph topic: not recorded.
PUBLISH_COUNTS_ACK = "/ghv/publish_counts_ack"
#: The recorder's announcement (``std_msgs/msg/String``, transient-local) that each of its
#: subscriptions has matched the publisher of every launched node; the plant does not advance
#: t = 0 before it (``start_when_recorder_ready``), so no early sample escapes the file.
#: Not a graph topic: not recorded.
RECORDER_READY = "/ghv/recorder_ready"
#: A stage's announcement (``std_msgs/msg/String``: its name, transient-local) that each of its
#: required inputs has matched its publisher. In realtime the plant does not start instant 0
#: before every launched stage has announced (``start_when_inputs_ready``): realtime streams
#: are volatile, and each producer sends its sample of instant 0 once. Not recorded.
INPUTS_READY = "/ghv/inputs_ready"
#: The recorder's progress (``std_msgs/msg/Header``: stamp t such that every sample stamped
#: before t of every stream of the launched nodes is written, frame_id the slowest stream; sent
#: every ``recorder.PROGRESS_STEP_S`` of it). In lockstep the plant keeps simulated time within
#: ``recorder_lag_max_s`` of it, so that no node nobody waits for (the recorder; the sensors
#: when no stage reads them), run at a lower priority by ``ghv launch``, falls out of its
#: publishers' lockstep history and loses samples. Not recorded.
RECORDER_PROGRESS = "/ghv/recorder_progress"
#: Each node's bring-up report (``std_msgs/msg/String``, JSON; transient-local): its endpoints
#: and the number of peers each has matched, sent while the node is not yet active
#: (``nodes/base.GhvNode.bringup_report``); ``ghv launch`` activates the graph once every
#: endpoint has matched (``cli/bringup.py``). Not recorded.
BRINGUP = "/ghv/bringup"
#: Run-time parameter changes (``ghv_msgs/msg/ParameterChange``), one message per parameter, sent
#: by the NDI nodes at the instant a change takes effect (``nodes/tuning.py``); recorded, so that
#: ``ghv sim --tuning-from`` replays them.
PARAMETER_CHANGES = "/ghv/parameter_changes"
#: The nodes that publish ``PARAMETER_CHANGES`` (those with in-flight-tunable gains).
TUNABLE_NODES = ("position_ndi", "velocity_ndi")
#: Topics whose endpoints a node's bring-up report leaves out: ROS's own, and the report itself.
_NOT_BRINGUP = ("/rosout", "/parameter_events", BRINGUP)


def bringup_endpoint(topic: str) -> bool:
    """Whether an endpoint on ``topic`` (fully qualified) is one the bring-up waits for."""
    return topic not in _NOT_BRINGUP and not topic.endswith("/transition_event")


class Topic(NamedTuple):
    name: str
    msg_type: str  # "package/msg/Type"
    qos: str  # "sensor", "command" or "report"
    publisher: str  # node that publishes it ("*": every node; "external": no graph node)
    doc: str


TOPICS: tuple[Topic, ...] = (
    Topic("/clock", "rosgraph_msgs/msg/Clock", "command", "plant", "simulated time"),
    Topic("truth/state", "ghv_msgs/msg/VehicleState", "sensor", "plant", "truth vehicle state"),
    Topic("truth/actuators", "ghv_msgs/msg/ActuatorState", "sensor", "plant", "actuator positions and rates"),
    Topic("sensors/measurement", "ghv_msgs/msg/Measurement", "sensor", "sensors", "noisy measurements"),
    Topic("estimate/state", "ghv_msgs/msg/StateEstimate", "sensor", "estimator", "state estimate and diagnostics"),
    Topic("reference/command", "ghv_msgs/msg/ReferenceCommand", "command", "reference", "commanded trajectory"),
    Topic("control/body_rate_command", "ghv_msgs/msg/BodyRateCommand", "command", "position_ndi", "desired p, q, r"),
    Topic("control/surface_command", "ghv_msgs/msg/SurfaceCommand", "command", "velocity_ndi", "surface and throttle command"),
    Topic("control/position_diagnostics", "ghv_msgs/msg/AdaptiveDiagnostics", "sensor", "position_ndi", "adaptive state, position level"),
    Topic("control/velocity_diagnostics", "ghv_msgs/msg/AdaptiveDiagnostics", "sensor", "velocity_ndi", "adaptive state, velocity level"),
    Topic("inlet/status", "ghv_msgs/msg/InletStatus", "command", "unstart_monitor", "inlet started/unstarted, margins, events"),
    Topic("disturbance", "ghv_msgs/msg/Disturbance", "command", "external",
          "exogenous force and moment from a user's tool (the experiments use the plant's "
          "disturbance_pulses instead); recorded if anyone publishes it"),
    Topic(PUBLISH_COUNTS, "ghv_msgs/msg/PublishCounts", "report", "*",
          "per node, once at the end of its run: messages published per topic (loss accounting)"),
    Topic(PARAMETER_CHANGES, "ghv_msgs/msg/ParameterChange", "report", "*",
          "a parameter changed in flight by position_ndi or velocity_ndi, at the instant it takes effect"),
)

BY_NAME = {t.name: t for t in TOPICS}

#: Topics a stage can consume (every graph topic but /clock and the end-of-run report).
DATA_TOPICS = tuple(t.name for t in TOPICS if t.name not in ("/clock", PUBLISH_COUNTS, PARAMETER_CHANGES))
