"""Topic names of the node graph, their message types and QoS class, in one place.

Kept free of rclpy so that the recorder, the analysis tools and the in-process runner share the
same names. ``qos`` is "sensor" (best effort, keep last 10: a late sample is worth less than the
next one) or "command" (reliable, keep last 10: a lost command would silently change the loop).
"""

from typing import NamedTuple


class Topic(NamedTuple):
    name: str
    msg_type: str  # "package/msg/Type"
    qos: str  # "sensor" or "command"
    publisher: str  # node that publishes it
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
    Topic("disturbance", "ghv_msgs/msg/Disturbance", "command", "reference", "exogenous force and moment"),
)

BY_NAME = {t.name: t for t in TOPICS}
