"""The parameter schema of each node (``runtime/parameters.ParamSpec``): node name -> the
parameters it declares from a schema, with its default law or kind (velocity-level NDI:
tracking; estimator: truth). A reference node also declares the profile parameters of its
channels (``scenarios/profiles.CHANNEL_FIELDS``). ``tools/parameter_table.py`` writes
``docs/parameters.md`` from it; ``test/test_parameter_schema.py`` checks the running nodes
against it. Besides its own, every one of these nodes declares :data:`COMMON_SCHEMAS`."""

from __future__ import annotations

from ghv_ros.runtime.graph_parameters import (FAULT_DROP_PARAMETERS, GRAPH_NODE_PARAMETERS,
                                              REFERENCE_LIMITS_PARAMETERS, STAGE_PARAMETERS)
from ghv_ros.stages.assumed_model import ASSUMED_MODEL_PARAMETERS
from ghv_ros.stages.estimator import ESTIMATOR_KIND
from ghv_ros.stages.observer_based_law import LAW_RATES_PARAMETER, OBSERVER_BASED_PARAMETERS
from ghv_ros.stages.plant_parameters import F16_TRIM_PARAMETERS, FLIGHT_CONDITION, PLANT_PARAMETERS
from ghv_ros.stages.position_ndi import POSITION_NDI_PARAMETERS
from ghv_ros.stages.reference import REFERENCE_PARAMETERS
from ghv_ros.stages.sampled_data_velocity_ndi import SAMPLED_DATA_PARAMETERS
from ghv_ros.stages.sensors import SENSORS_PARAMETERS
from ghv_ros.stages.unstart_monitor import UNSTART_MONITOR_PARAMETERS
from ghv_ros.stages.velocity_ndi import VELOCITY_LAW, VELOCITY_NDI_PARAMETERS

NODE_SCHEMAS = {
    "plant": PLANT_PARAMETERS + FLIGHT_CONDITION,
    "sensors": SENSORS_PARAMETERS,
    "unstart_monitor": UNSTART_MONITOR_PARAMETERS,
    "reference": REFERENCE_PARAMETERS + FLIGHT_CONDITION,
    "estimator": (ESTIMATOR_KIND,),
    "position_ndi": FLIGHT_CONDITION + ASSUMED_MODEL_PARAMETERS + REFERENCE_LIMITS_PARAMETERS + POSITION_NDI_PARAMETERS,
    "velocity_ndi": (VELOCITY_LAW,) + FLIGHT_CONDITION + ASSUMED_MODEL_PARAMETERS + VELOCITY_NDI_PARAMETERS,
}

#: What every node of :data:`NODE_SCHEMAS` declares besides its own schema (the recorder: the
#: first two).
COMMON_SCHEMAS = {
    "every node": GRAPH_NODE_PARAMETERS,
    "every subscriber with fault injection (the stage nodes, the recorder)": FAULT_DROP_PARAMETERS,
    "every stage node (all but the recorder)": STAGE_PARAMETERS,
}

#: What a node declares in one of its modes only (listed in docs/parameters.md; the schema test
#: starts the nodes in their default modes).
MODE_SCHEMAS = {
    "estimator and velocity_ndi with the observer-based law (E5, E7, E9)": OBSERVER_BASED_PARAMETERS,
    "velocity_ndi with `law: observer_based`": (LAW_RATES_PARAMETER,),
    "velocity_ndi with `law: sampled_data | continuous_zoh` (E10, E11)": SAMPLED_DATA_PARAMETERS
    + REFERENCE_LIMITS_PARAMETERS,
    "velocity_ndi with a chapter-7 law and `sampled_data.vehicle: f16` (E10)": F16_TRIM_PARAMETERS,
}
