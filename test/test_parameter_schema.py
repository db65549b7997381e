"""Node parameters are declared once, by their schema (``runtime/parameters.ParamSpec``).

* The real node processes declare exactly their schema: each parameter's default, type, range,
  ``read_only`` and description (with unit) read back through the ROS parameter services.
* ``ghv sim`` takes every default from the same schema: a default changed in the schema changes
  the in-process run, with no file setting that parameter.
* The schema refuses what the nodes refuse, in one line naming node and parameter.
"""

from __future__ import annotations

import dataclasses
import math
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest

from ghv_ros.runtime.parameters import ParamSpec, value_of, values_of
from ghv_ros.stages import plant_parameters, sensors, unstart_monitor
from ghv_ros.stages.plant import ACTUATOR_MODELS
from ghv_ros.stages.schemas import COMMON_SCHEMAS, NODE_SCHEMAS

# Outcomes that do not depend on wall-clock timing: tools/test.sh runs these two at a time.
pytestmark = pytest.mark.lockstep

REPO = Path(__file__).resolve().parents[1]

#: node executable -> the schema it declares: its own and the common ones
SCHEMAS = {node: schema + sum(COMMON_SCHEMAS.values(), ()) for node, schema in NODE_SCHEMAS.items()}


def test_a_schema_refuses_what_a_node_refuses_in_one_line():
    spec = ParamSpec("std_rates_dps", 0.0, "body rate noise", "deg/s", 0.0, 10.0)
    assert value_of({}, spec, "sensors") == 0.0
    assert value_of({"std_rates_dps": 2.5}, spec, "sensors") == 2.5
    cases = {11.0: "is outside [0, 10] deg/s", 1: "is an integer; it is declared a double (write 1.0)",
             "x": "is a string; it is declared a double", math.inf: "must be finite", math.nan: "must be a number in [0, 10]"}
    for value, words in cases.items():
        with pytest.raises(ValueError) as err:
            value_of({"std_rates_dps": value}, spec, "sensors")
        assert str(err.value).startswith("parameter 'std_rates_dps' of node 'sensors' "), err.value
        assert words in str(err.value) and "\n" not in str(err.value)
    choice = ParamSpec("vehicle", "ghv6dof", "vehicle model", choices=("ghv6dof", "f16"))
    with pytest.raises(ValueError, match="'vehicle' of node 'plant' = 'f15'; allowed: ghv6dof, f16"):
        value_of({"vehicle": "f15"}, choice, "plant")
    with pytest.raises(ValueError, match="its default"):
        ParamSpec("bad", 20.0, "out of its own range", "", 0.0, 10.0)


def test_the_plant_schema_offers_the_actuator_models_of_the_plant():
    spec = {s.name: s for s in plant_parameters.PLANT_PARAMETERS}["actuators"]
    assert spec.choices == tuple(ACTUATOR_MODELS)


def _unstarted(files) -> np.ndarray:
    from ghv_ros.sim import runner

    res = runner.run([str(f) for f in files])
    return np.asarray(res.streams["inlet/status"]["unstarted"], dtype=bool)


def test_ghv_sim_takes_its_defaults_from_the_schema(tmp_path, monkeypatch):
    """The unstart monitor's outer ellipse is set by no file of E4: its schema default decides
    it in ``ghv sim``. With the schema's α limit moved below the trim α the inlet is unstarted
    from the first instant; with the schema as it is, it is started."""
    from ghv_ros.sim import runner

    short = tmp_path / "short.yaml"
    short.write_text("plant:\n  ros__parameters:\n    duration_s: 0.2\n")
    files = [REPO / "config/default.yaml", REPO / "config/experiments/e04_bfsc_unstart_recovery.yaml", short]
    assert "outer_alpha_max_deg" not in "".join(Path(f).read_text() for f in files)
    assert not _unstarted(files).any()
    schema = tuple(dataclasses.replace(s, default=0.1) if s.name == "outer_alpha_max_deg" else s
                   for s in unstart_monitor.UNSTART_MONITOR_PARAMETERS)
    monkeypatch.setattr(runner, "UNSTART_MONITOR_PARAMETERS", schema)
    assert _unstarted(files).all()


def test_ghv_sim_reads_the_plant_and_sensor_values_of_the_schema():
    v = values_of({"dt_s": 0.002}, plant_parameters.PLANT_MODEL_PARAMETERS, "plant")
    assert v["dt_s"] == 0.002 and v["delay_s"] == 0.01 and v["vehicle"] == "ghv6dof"
    model = sensors.sensor_model(values_of({"std_rates_dps": 1.0}, sensors.SENSORS_PARAMETERS, "sensors"))
    assert model.config.std["q"] == pytest.approx(math.radians(1.0))


def _described(env, executable: str, names: list[str], args: tuple[str, ...] = ()):
    """(descriptors, values) of ``names`` read from a running ``executable`` (command-line
    ``args``) through the parameter services (a bounded wait; the node is stopped afterwards)."""
    import subprocess

    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter_client import AsyncParameterClient

    exe = shutil.which(executable, path=str(Path(sys.executable).parent))
    assert exe, f"{executable} is not a console script of this environment"
    proc = subprocess.Popen([exe, *args], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=int(env["ROS_DOMAIN_ID"]))
    try:
        node = rclpy.create_node("schema_probe", context=ctx)
        ex = SingleThreadedExecutor(context=ctx)
        ex.add_node(node)
        client = AsyncParameterClient(node, executable)
        if not client.wait_for_services(timeout_sec=60.0):
            proc.kill()
            raise AssertionError(f"{executable}: no parameter services within 60 s:\n"
                                 f"{proc.communicate(timeout=10)[0].decode(errors='replace')}")
        out = []
        for call in (client.describe_parameters(names), client.get_parameters(names)):
            ex.spin_until_future_complete(call, timeout_sec=30.0)
            assert call.done(), f"{executable}: no answer from its parameter service within 30 s"
            out.append(call.result())
        return out[0].descriptors, out[1].values
    finally:
        rclpy.shutdown(context=ctx)
        proc.terminate()
        try:
            proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


@pytest.mark.parametrize("executable", sorted(SCHEMAS))
def test_every_node_declares_its_schema(ros_env, executable):
    schema = SCHEMAS[executable]
    _check_declared(executable, schema, *_described(ros_env, executable, [s.name for s in schema]))


def test_the_velocity_node_declares_the_chapter_7_schema_with_a_chapter_7_law(ros_env):
    """``law: sampled_data`` (E10's default vehicle, the F-16): the ``sampled_data.*`` settings,
    the F-16 trim and the reference consumer's limits, as their schemas say."""
    from ghv_ros.runtime.graph_parameters import REFERENCE_LIMITS_PARAMETERS
    from ghv_ros.stages.plant_parameters import F16_TRIM_PARAMETERS
    from ghv_ros.stages.sampled_data_velocity_ndi import SAMPLED_DATA_PARAMETERS

    schema = SAMPLED_DATA_PARAMETERS + F16_TRIM_PARAMETERS + REFERENCE_LIMITS_PARAMETERS
    names = [s.name for s in schema]
    _check_declared("velocity_ndi", schema, *_described(ros_env, "velocity_ndi", names,
                                                        ("--ros-args", "-p", "law:=sampled_data")))


def test_the_recorder_declares_its_schema(ros_env, tmp_path):
    from ghv_ros.runtime.graph_parameters import FAULT_DROP_PARAMETERS, GRAPH_NODE_PARAMETERS
    from ghv_ros.stages.schemas import RECORDER_SCHEMAS

    out = str(tmp_path / "probe.mcap")
    schema = RECORDER_SCHEMAS["recorder"] + GRAPH_NODE_PARAMETERS + FAULT_DROP_PARAMETERS
    descriptors, values = _described(ros_env, "recorder", [s.name for s in schema],
                                     ("--ros-args", "-p", f"output:={out}"))
    _check_declared("recorder", schema, descriptors, values, given={"output": out})


def _check_declared(executable: str, schema, descriptors, values, given: dict | None = None) -> None:
    from rcl_interfaces.msg import ParameterType
    from rclpy.parameter import parameter_value_to_python

    kinds = {bool: ParameterType.PARAMETER_BOOL, int: ParameterType.PARAMETER_INTEGER,
             float: ParameterType.PARAMETER_DOUBLE, str: ParameterType.PARAMETER_STRING}
    for spec, d, v in zip(schema, descriptors, values):
        where = f"{executable}.{spec.name}"
        assert d.name == spec.name, where
        assert d.description == spec.text(), where
        assert d.read_only == (not spec.tunable), where
        value = parameter_value_to_python(v)
        if spec.name in (given or {}):
            assert value == given[spec.name], where
        elif spec.type is tuple:
            assert tuple(value) == spec.default, where
        else:
            assert d.type == kinds[spec.type], where
            assert type(value) is spec.type, where
            nan = isinstance(value, float) and math.isnan(value) and math.isnan(spec.default)
            assert value == spec.default or nan, where
        if spec.type is float and spec.low is not None and spec.high is not None and spec.allow_nan:
            assert not d.floating_point_range, where  # a ROS range would refuse the NaN
        elif spec.type is float and spec.low is not None and spec.high is not None:
            (r,) = d.floating_point_range
            assert (r.from_value, r.to_value) == (spec.low, spec.high), where
        if spec.type is int and spec.low is not None and spec.high is not None:
            (r,) = d.integer_range
            assert (r.from_value, r.to_value) == (spec.low, spec.high), where


def test_the_parameter_table_in_the_docs_is_current():
    """docs/parameters.md is generated from the schemas (tools/parameter_table.py)."""
    import subprocess

    r = subprocess.run([sys.executable, str(REPO / "tools/parameter_table.py"), "--check"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
