"""The parameter schema of each node that declares one (``runtime/parameters.ParamSpec``):
node name -> its parameters, in declaration order. ``tools/parameter_table.py`` writes
``docs/parameters.md`` from it; ``test/test_parameter_schema.py`` checks the running nodes
against it."""

from __future__ import annotations

from ghv_ros.stages.plant_parameters import FLIGHT_CONDITION, PLANT_PARAMETERS
from ghv_ros.stages.sensors import SENSORS_PARAMETERS
from ghv_ros.stages.unstart_monitor import UNSTART_MONITOR_PARAMETERS

NODE_SCHEMAS = {
    "plant": PLANT_PARAMETERS + FLIGHT_CONDITION,
    "sensors": SENSORS_PARAMETERS,
    "unstart_monitor": UNSTART_MONITOR_PARAMETERS,
}
