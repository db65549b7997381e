"""Launch file for a real ROS 2 installation (`ros2 launch ghv_ros ghv_graph.launch.py`).

Starts the same executables as `ghv launch`, each with the default parameter file. (No `launch`
package exists on PyPI; on the venv use `ghv launch`, which does the same.)
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch_ros.actions import Node

NODES = ["plant", "sensors", "estimator", "position_ndi", "velocity_ndi", "unstart_monitor",
         "reference", "recorder"]


def generate_launch_description():
    params = os.path.join(get_package_share_directory("ghv_ros"), "config", "default.yaml")
    # The recorder waits (bounded) for the end-of-run publish counts of the other nodes.
    recorder = {"expected_publishers": [n for n in NODES if n != "recorder"]}
    return LaunchDescription(
        [Node(package="ghv_ros", executable=n, name=n, output="screen",
              parameters=[params] + ([recorder] if n == "recorder" else [])) for n in NODES]
    )
