"""The sensors stage: its parameters and the noise model built from them (ROS-free).

The sensors node and ``ghv sim`` both build the model with :func:`sensor_model` from the values
of :data:`SENSORS_PARAMETERS`; the noise is seeded by ``seed`` (the run's seed).
"""

from __future__ import annotations

import math

from ghv_ros.models.sensors import GROUPS, SensorConfig, SensorModel
from ghv_ros.runtime.parameters import ParamSpec

SENSORS_PARAMETERS = (
    ParamSpec("measured", ("airspeed", "attitude", "rates"),
              f"measured channel groups, of {', '.join(sorted(GROUPS))}"),
    ParamSpec("std_airspeed_fps", 0.0, "airspeed noise, 1-sigma", "ft/s", 0.0, 1000.0),
    ParamSpec("std_attitude_deg", 0.0, "Euler angle noise, 1-sigma", "deg", 0.0, 10.0),
    ParamSpec("std_rates_dps", 0.0, "body rate noise, 1-sigma", "deg/s", 0.0, 10.0),
    ParamSpec("std_alpha_beta_deg", 0.0, "angle of attack and sideslip noise, 1-sigma", "deg", 0.0, 10.0),
    ParamSpec("seed", 0, "noise seed (the run's seed)", "", 0, 2**62),
)


def sensor_model(v: dict) -> SensorModel:
    """The model of the values ``v`` of :data:`SENSORS_PARAMETERS` (by name); ValueError if the
    groups are unknown."""
    att, rate, ab = (math.radians(v[k]) for k in ("std_attitude_deg", "std_rates_dps", "std_alpha_beta_deg"))
    std = {"airspeed": v["std_airspeed_fps"], "phi": att, "theta": att, "psi": att,
           "p": rate, "q": rate, "r": rate, "alpha": ab, "beta": ab}
    return SensorModel(SensorConfig(measured=tuple(v["measured"]), std=std, seed=v["seed"]))
