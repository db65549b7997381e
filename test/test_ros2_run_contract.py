"""Node executables: found the way `ros2 run` finds them, start, and exit 0 on SIGINT."""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path

import pytest
import rclpy
from ament_index_python.packages import get_package_prefix

from conftest import VENV_PREFIX, wait_for

NODES = ["plant", "sensors", "estimator", "position_ndi", "velocity_ndi",
         "unstart_monitor", "reference", "recorder"]


def ros2_run_path(package: str, executable: str) -> Path:
    """What `ros2 run PACKAGE EXECUTABLE` executes: <package prefix>/lib/<package>/<executable>."""
    prefix = get_package_prefix(package)  # via the ament index on AMENT_PREFIX_PATH
    path = Path(prefix) / "lib" / package / executable
    if not (path.is_file() and os.access(path, os.X_OK)):
        raise FileNotFoundError(f"no executable {executable!r} in {path.parent}")
    return path


def test_every_node_is_in_lib_and_on_path(ros_env):
    assert get_package_prefix("ghv_ros") == str(VENV_PREFIX)
    for name in NODES:
        assert ros2_run_path("ghv_ros", name).is_file()
        console = shutil.which(name, path=str(Path(sys.executable).parent))
        assert console, f"{name} is not a console script in {Path(sys.executable).parent}"


def test_unknown_executable_is_not_found(ros_env):
    with pytest.raises(FileNotFoundError):
        ros2_run_path("ghv_ros", "no_such_node")


def test_every_node_starts_joins_the_graph_and_exits_zero_on_sigint(ros_env, node_processes, tmp_path):
    procs = {}
    for name in NODES:
        argv = [str(ros2_run_path("ghv_ros", name))]
        if name == "recorder":
            argv += ["--ros-args", "-p", f"output:={tmp_path / 'run.mcap'}"]
        procs[name] = node_processes(argv, ros_env, name)

    rclpy.init()
    try:
        probe = rclpy.create_node("contract_probe")
        try:
            def all_visible():
                rclpy.spin_once(probe, timeout_sec=0.1)
                for name, p in procs.items():
                    assert p.proc.poll() is None, f"{name} exited early:\n{p.output()}"
                return set(NODES) <= set(probe.get_node_names())

            wait_for(all_visible, timeout=60.0, what="every node in the ROS graph")
        finally:
            probe.destroy_node()
    finally:
        rclpy.shutdown()

    for name, p in procs.items():
        status = p.interrupt()
        assert status == 0, f"{name} exited {status} on SIGINT:\n{p.output()}"
    assert (tmp_path / "run.mcap").stat().st_size > 0


def test_bad_parameter_stops_node_with_a_message_naming_it(ros_env, node_processes):
    p = node_processes([str(ros2_run_path("ghv_ros", "reference")), "--ros-args",
                        "-p", "graph.reference_rate_hz:=0.0"], ros_env, "reference_bad")
    status = p.proc.wait(timeout=30)
    out = p.output()
    assert status == 2, out
    assert "graph.reference_rate_hz" in out and "0.1" in out and "10000.0" in out, out


def _run_reference_with(ros_env, node_processes, tmp_path, yaml_text: str, name: str):
    params = tmp_path / f"{name}.yaml"
    params.write_text(yaml_text)
    p = node_processes([str(ros2_run_path("ghv_ros", "reference")), "--ros-args", "--params-file", str(params)],
                       ros_env, name)
    status = p.proc.wait(timeout=30)
    return status, p.output(), str(params)


def test_unknown_parameter_key_stops_the_node_naming_key_and_file(ros_env, node_processes, tmp_path):
    status, out, path = _run_reference_with(
        ros_env, node_processes, tmp_path, "reference:\n  ros__parameters:\n    amplitud_deg: 3.0\n", "typo")
    assert status == 2, out
    assert "amplitud_deg" in out and path in out and "amplitude_deg" in out, out


def test_wrong_parameter_type_stops_the_node_naming_parameter_and_file(ros_env, node_processes, tmp_path):
    status, out, path = _run_reference_with(
        ros_env, node_processes, tmp_path, "reference:\n  ros__parameters:\n    alpha.amplitude_deg: big\n", "type")
    assert status == 2, out
    assert "alpha.amplitude_deg" in out and path in out and "DOUBLE" in out, out


def test_out_of_range_value_in_a_file_names_the_file(ros_env, node_processes, tmp_path):
    status, out, path = _run_reference_with(
        ros_env, node_processes, tmp_path, "/**:\n  ros__parameters:\n    graph.reference_rate_hz: -5.0\n", "range")
    assert status == 2, out
    assert "graph.reference_rate_hz" in out and path in out and "10000.0" in out, out
