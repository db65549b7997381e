"""The inlet unstart monitor stage: its parameters and the hysteresis model of section 3.7.1
built from them (ROS-free). The monitor node and ``ghv sim`` both call :func:`inlet_model`."""

from __future__ import annotations

from ghv_ros.models.ghv.unstart import InletUnstartModel
from ghv_ros.runtime.parameters import ParamSpec

UNSTART_MONITOR_PARAMETERS = (
    ParamSpec("outer_alpha_max_deg", 14.5, "outer (unstart) ellipse, largest angle of attack at Mach 6",
              "deg", 0.1, 90.0),
    ParamSpec("outer_alpha_min_deg", -5.7, "outer (unstart) ellipse, smallest angle of attack at Mach 6",
              "deg", -90.0, -0.1),
    ParamSpec("outer_beta_max_deg", 5.4, "outer (unstart) ellipse, sideslip limit at Mach 6", "deg",
              0.1, 90.0),
    ParamSpec("inner_scale", 0.3, "inner (restart) ellipse as a fraction of the outer", "", 0.01, 0.99),
)


def inlet_model(v: dict) -> InletUnstartModel:
    """The model of the values ``v`` of :data:`UNSTART_MONITOR_PARAMETERS` (by name)."""
    return InletUnstartModel(outer_deg=(v["outer_alpha_max_deg"], v["outer_alpha_min_deg"],
                                        v["outer_beta_max_deg"]), inner_scale=v["inner_scale"])
