"""The plant node's parameters, and the trim flight condition every node of the graph shares.

The plant node declares :data:`PLANT_PARAMETERS` and :data:`FLIGHT_CONDITION`; ``ghv sim`` reads
the same files with the same defaults and checks (``runtime/parameters.values_of``). Which plant
component ``vehicle`` selects: ``stages/plant.py`` (GHV 6-DOF), ``stages/longitudinal_plant.py``,
``stages/f16_plant.py``. ROS-free.
"""

from __future__ import annotations

from ghv_ros.runtime.parameters import ParameterError, ParamSpec

#: The trim condition, normally set once in the ``/**`` section (plant, reference and NDI nodes).
FLIGHT_CONDITION = (
    ParamSpec("flight.mach", 6.0, "trim Mach number", "", 5.0, 8.0),
    ParamSpec("flight.altitude_ft", 80_000.0, "trim altitude", "ft", 70_000.0, 100_000.0),
)

VEHICLES = ("ghv6dof", "ghv_longitudinal", "f16")

#: The F-16's trim condition (chapter 7), normally set once in the ``/**`` section (plant and the
#: chapter-7 velocity node).
F16_TRIM_PARAMETERS = (
    ParamSpec("f16.vt_fps", 750.0, "F-16 trim airspeed", "ft/s", 300.0, 1000.0),
    ParamSpec("f16.altitude_ft", 20_000.0, "F-16 trim altitude", "ft", 0.0, 40_000.0),
    ParamSpec("f16.xcg", 0.25, "F-16 centre of gravity, fraction of the mean chord", "", 0.1, 0.5),
)

#: The parameters of the plant's model (``ghv sim`` reads these).
PLANT_MODEL_PARAMETERS = (
    ParamSpec("vehicle", "ghv6dof", "vehicle model: GHV 6-DOF (1.30)-(1.36), GHV longitudinal "
              "(4.1)-(4.14) (E5/E6; no unstart model, no disturbances), F-16 (chapter 7)", choices=VEHICLES),
    *F16_TRIM_PARAMETERS,
    ParamSpec("disturbance_pulses", "", "exogenous force/moment pulses at the c.g., body axes: "
              "'axis kind start_s duration_s magnitude; ...' (lbf, lbf*ft), e.g. 'z force 10.8 1.0 500'"),
    ParamSpec("unstart_enabled", True, "inlet unstart model on/off (section 3.7.1)"),
    ParamSpec("actuators", "dissertation", "GHV surface actuators: dissertation (section 1.4.1: second "
              "order, 25 Hz, zeta 0.7, +-30 deg, 100 deg/s) or direct (E11, section 7.6: 250 Hz, +-30 deg, "
              "10,000 deg/s, about 1 ms lag)", choices=("dissertation", "direct")),
    ParamSpec("dt_s", 0.001, "fixed integration step", "s", 1e-4, 0.01),
    ParamSpec("delay_s", 0.01, "input time delay (a whole number of steps)", "s", 0.0, 0.1),
    ParamSpec("duration_s", 0.0, "simulated duration (0: until stopped)", "s", 0.0, 1e6),
)

#: The parameters of the plant node's clock and start (the graph's; ``ghv sim`` has none).
PLANT_CLOCK_PARAMETERS = (
    ParamSpec("rate_factor", 1.0, "realtime: simulated seconds per wall second", "", 0.01, 100.0),
    ParamSpec("realtime_warmup_s", 0.2, "realtime: the first simulated seconds advance as in lockstep "
              "(each instant once its command has arrived, unpaced) so that the first calls of every "
              "node's code are not counted late; at least t = 0", "s", 0.0, 60.0),
    ParamSpec("start_delay_s", 3.0, "realtime: wall time given to discovery before t = 0 advances",
              "s", 0.0, 600.0),
    ParamSpec("start_when_subscribed", 0, "t = 0 does not advance until truth/state has this many "
              "subscribers (the launcher sets it, so that no node, the recorder included, misses the "
              "start)", "", 0, 1000),
    ParamSpec("start_when_recorder_ready", False, "t = 0 does not advance until the recorder has "
              "announced that all its subscriptions matched their publishers (the launcher sets it "
              "when it records)"),
    ParamSpec("recorder_lag_max_s", 0.5, "lockstep, with start_when_recorder_ready: simulated time does "
              "not run more than this ahead of what the recorder has written of every stream, so that no "
              "node nobody waits for falls out of its publishers' lockstep history and loses data "
              "(0: no limit)", "s", 0.0, 3600.0),
    ParamSpec("start_when_inputs_ready", "", "realtime: comma-separated stage names; instant 0 does not "
              "start before each has announced that its inputs matched their publishers (the launcher "
              "sets it to the launched stages)"),
    ParamSpec("stall_warning_s", 5.0, "lockstep: warn after waiting this long for an instant's inputs",
              "s", 0.1, 3600.0),
    ParamSpec("stall_timeout_s", 30.0, "lockstep: the run stops, incomplete, when an instant's inputs "
              "have not come for this long, wall time (0: wait for ever)", "s", 0.0, 86400.0),
    ParamSpec("lockstep_wait_for", ("control/surface_command",),
              "lockstep: topics whose sample for t_k the plant waits for"),
)

PLANT_PARAMETERS = PLANT_MODEL_PARAMETERS + PLANT_CLOCK_PARAMETERS


def check_plant_values(v: dict):
    """The checks between the plant node's values ``v`` of :data:`PLANT_MODEL_PARAMETERS` and
    :data:`FLIGHT_CONDITION`; returns the parsed disturbance schedule. ParameterError naming the
    parameter that must change."""
    from ghv_ros.models.disturbances import parse_pulses

    try:
        disturbance = parse_pulses(v["disturbance_pulses"])
    except ValueError as exc:
        raise ParameterError("plant", "disturbance_pulses", f": {exc}") from None
    vehicle = v["vehicle"]
    if vehicle == "ghv_longitudinal":
        # The longitudinal component refuses these; say which parameter to change.
        if v["unstart_enabled"]:
            raise ParameterError("plant", "unstart_enabled",
                                 "must be false with vehicle 'ghv_longitudinal': the inlet unstart model "
                                 "needs the sideslip angle (section 3.7.1), which the longitudinal model "
                                 "does not have")
        if disturbance.pulses:
            raise ParameterError("plant", "disturbance_pulses",
                                 "must be empty with vehicle 'ghv_longitudinal': disturbance pulses are "
                                 "modelled by the 6-DOF plant only (vehicle: ghv6dof)")
    if vehicle == "f16" and v["actuators"] != "dissertation":
        raise ParameterError("plant", "actuators",
                             "must be 'dissertation' with vehicle 'f16': the F-16 has its own surface "
                             f"actuators (models/f16/actuators.py); '{v['actuators']}' is a GHV surface model")
    return disturbance


def plant_config(v: dict):
    """The GHV plant's configuration (``stages/plant.PlantConfig``) of the values ``v``, after
    :func:`check_plant_values`."""
    from ghv_ros.stages.plant import ACTUATOR_MODELS, PlantConfig

    disturbance = check_plant_values(v)
    return PlantConfig(mach=v["flight.mach"], altitude_ft=v["flight.altitude_ft"], disturbance=disturbance,
                       unstart_enabled=v["unstart_enabled"], dt_s=v["dt_s"], delay_s=v["delay_s"],
                       **ACTUATOR_MODELS[v["actuators"]])


def plant_component(v: dict):
    """The plant component that ``vehicle`` selects, built from the values ``v`` (the GHV from
    :func:`plant_config`, the F-16 from ``f16.*`` and ``dt_s``); only the selected plant's
    modules are imported. ParameterError naming the parameter, ValueError from the model."""
    if v["vehicle"] == "ghv6dof":
        from ghv_ros.stages.plant import PlantComponent

        return PlantComponent(plant_config(v))
    if v["vehicle"] == "ghv_longitudinal":
        from ghv_ros.stages.longitudinal_plant import LongitudinalPlantComponent

        return LongitudinalPlantComponent(plant_config(v))
    from ghv_ros.stages.f16_plant import F16PlantComponent, F16PlantConfig

    check_plant_values(v)
    return F16PlantComponent(F16PlantConfig(v["f16.vt_fps"], v["f16.altitude_ft"], v["f16.xcg"], dt_s=v["dt_s"]))
