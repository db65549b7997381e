"""Launch file for a real ROS 2 installation: the SIL graph of one experiment.

    ros2 launch ghv_ros sil.launch.py experiment:=e04_bfsc_unstart_recovery

Starts the same executables as `ghv launch` (plant, sensors, estimator, position_ndi,
velocity_ndi, unstart_monitor, reference, recorder), each with `config/default.yaml` and then the
experiment's file from `config/experiments/` (later files win, as in `ghv launch`); only the nodes
the experiment lists under `launcher: nodes` (all by default). No `launch` package exists on
PyPI, so this file is not exercised on the venv; `ghv launch` does the same there. As there, in
lockstep the nodes no stage waits for (`ghv_ros.graph.background_nodes`) run at niceness 10
(`prefix`), and the plant keeps within `recorder_lag_max_s` of what the recorder has written.
"""

import os

import yaml
from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

NODES = ["plant", "sensors", "estimator", "position_ndi", "velocity_ndi", "unstart_monitor",
         "reference"]


def _nodes(context):
    share = get_package_share_directory("ghv_ros")
    files = [os.path.join(share, "config", "default.yaml")]
    name = LaunchConfiguration("experiment").perform(context)
    chosen = NODES
    if name:
        path = name if os.path.isfile(name) else os.path.join(share, "config", "experiments", f"{name}.yaml")
        files.append(path)
        with open(path, encoding="utf-8") as f:
            doc = yaml.safe_load(f) or {}
        chosen = (doc.get("launcher", {}).get("ros__parameters", {}) or {}).get("nodes", NODES)
    record = LaunchConfiguration("record").perform(context)
    overwrite = LaunchConfiguration("overwrite").perform(context).lower() == "true"
    recorder = {"expected_publishers": list(chosen), "output": record, "overwrite": overwrite}
    # The plant holds t = 0 until the recorder has matched every stream and (realtime) every
    # stage's inputs have matched their publishers, as `ghv launch` does.
    stages = [n for n in chosen if n != "plant"]
    extra = {"plant": [{"start_when_recorder_ready": True, "start_when_inputs_ready": ",".join(stages)}]}
    from ghv_ros.runtime.config_io import node_parameters
    from ghv_ros.graph import NODES as ALL_NODES, background_nodes

    params = {n: node_parameters(files, n) for n in ALL_NODES}
    lockstep = params["plant"].get("graph.clock_mode", "lockstep") == "lockstep"
    background = background_nodes(params, list(chosen) + ["recorder"]) if lockstep else []

    def prefix(n):
        return "nice -n 10" if n in background else None  # as ghv launch --background-nice

    return [Node(package="ghv_ros", executable=n, name=n, output="screen",
                 parameters=files + extra.get(n, []), prefix=prefix(n))
            for n in chosen] + [
        Node(package="ghv_ros", executable="recorder", name="recorder", output="screen",
             parameters=files + [recorder], prefix=prefix("recorder"))]


def generate_launch_description():
    return LaunchDescription([
        DeclareLaunchArgument("experiment", default_value="e04_bfsc_unstart_recovery",
                              description="experiment file in config/experiments (name or path)"),
        DeclareLaunchArgument("record", default_value="ghv_run.mcap", description="MCAP file to write"),
        DeclareLaunchArgument("overwrite", default_value="false",
                              description="replace an existing record file (the recorder refuses it "
                                          "otherwise)"),
        OpaqueFunction(function=_nodes),
    ])
