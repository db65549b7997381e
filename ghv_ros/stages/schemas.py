"""The parameter schema of each node (``runtime/parameters.ParamSpec``): node name -> the
parameters it declares from a schema, with its default law or kind (velocity-level NDI:
tracking; estimator: truth; reference: angles_aero, so the channels alpha and beta).
``tools/parameter_table.py`` writes
``docs/parameters.md`` from it; ``test/test_parameter_schema.py`` checks the running nodes
against it. Besides its own, every one of these nodes declares :data:`COMMON_SCHEMAS`."""

from __future__ import annotations

from ghv_ros.runtime.graph_parameters import (FAULT_DROP_PARAMETERS, GRAPH_NODE_PARAMETERS, LOST_SAMPLE_POLICY,
                                              REFERENCE_LIMITS_PARAMETERS, STAGE_PARAMETERS)
from ghv_ros.recording.recorder_parameters import RECORDER_PARAMETERS
from ghv_ros.stages.assumed_model import ASSUMED_MODEL_PARAMETERS
from ghv_ros.stages.estimator import ESTIMATOR_CONFIG_PARAMETERS, ESTIMATOR_KIND, ESTIMATOR_MODEL
from ghv_ros.stages.observer_based_law import LAW_RATES_PARAMETER, OBSERVER_BASED_PARAMETERS
from ghv_ros.stages.plant_parameters import F16_TRIM_PARAMETERS, FLIGHT_CONDITION, PLANT_PARAMETERS
from ghv_ros.stages.position_ndi import POSITION_NDI_PARAMETERS
from ghv_ros.stages.reference import COMMAND_TYPE_CHANNELS, REFERENCE_PARAMETERS, channels_parameters
from ghv_ros.stages.sampled_data_velocity_ndi import SAMPLED_DATA_PARAMETERS
from ghv_ros.stages.sensors import SENSORS_PARAMETERS
from ghv_ros.stages.unstart_monitor import UNSTART_MONITOR_PARAMETERS
from ghv_ros.stages.velocity_law import VELOCITY_LAW
from ghv_ros.stages.velocity_ndi import VELOCITY_NDI_PARAMETERS

NODE_SCHEMAS = {
    "plant": PLANT_PARAMETERS + FLIGHT_CONDITION,
    "sensors": SENSORS_PARAMETERS,
    "unstart_monitor": UNSTART_MONITOR_PARAMETERS,
    "reference": REFERENCE_PARAMETERS + FLIGHT_CONDITION + channels_parameters(COMMAND_TYPE_CHANNELS["angles_aero"]),
    "estimator": (ESTIMATOR_KIND,),
    "position_ndi": (LOST_SAMPLE_POLICY,) + FLIGHT_CONDITION + ASSUMED_MODEL_PARAMETERS + REFERENCE_LIMITS_PARAMETERS
    + POSITION_NDI_PARAMETERS,
    "velocity_ndi": (VELOCITY_LAW, LOST_SAMPLE_POLICY) + FLIGHT_CONDITION + ASSUMED_MODEL_PARAMETERS
    + VELOCITY_NDI_PARAMETERS,
}

#: The recorder node's own parameters (it is not a stage).
RECORDER_SCHEMAS = {"recorder": RECORDER_PARAMETERS}

#: What every node of :data:`NODE_SCHEMAS` declares besides its own schema (the recorder of
#: :data:`RECORDER_SCHEMAS`: the first two).
COMMON_SCHEMAS = {
    "every node": GRAPH_NODE_PARAMETERS,
    "every subscriber with fault injection (the stage nodes, the recorder)": FAULT_DROP_PARAMETERS,
    "every stage node (all but the recorder)": STAGE_PARAMETERS,
}

#: What a node declares in one of its modes only (listed in docs/parameters.md; the schema test
#: starts the nodes in their default modes).
MODE_SCHEMAS = {
    "estimator and velocity_ndi with the observer-based law (E5, E7, E9)": OBSERVER_BASED_PARAMETERS,
    "estimator with `estimator: observer | enkf` (E5, E7, E9)": (ESTIMATOR_MODEL,) + ESTIMATOR_CONFIG_PARAMETERS,
    "velocity_ndi with `law: observer_based`": (LAW_RATES_PARAMETER,),
    "reference with `command_type: euler` (in place of alpha.*, beta.*)":
    channels_parameters(COMMAND_TYPE_CHANNELS["euler"]),
    "reference with `command_type: body_rates` (E10, E11; in place of alpha.*, beta.*)":
    channels_parameters(COMMAND_TYPE_CHANNELS["body_rates"]),
    "velocity_ndi with `law: sampled_data | continuous_zoh` (E10, E11)": SAMPLED_DATA_PARAMETERS
    + REFERENCE_LIMITS_PARAMETERS,
    "velocity_ndi with a chapter-7 law and `sampled_data.vehicle: f16` (E10)": F16_TRIM_PARAMETERS,
}
