"""Shared start-up and shutdown of every ghv_ros node executable.

Conventions (as in the ROS 2 ``examples`` package): ``rclpy.init`` parses ``--ros-args``
(``--params-file``, remapping, ``use_sim_time``); SIGINT and SIGTERM end the spin and the process
exits 0; an invalid parameter ends it with exit status 2 and a message naming the parameter; any
other failure is logged with its traceback and gives exit status 1, never silently absorbed.
"""

from __future__ import annotations

import sys
import traceback
from typing import Callable

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import QoSProfile, QoSReliabilityPolicy, QoSHistoryPolicy, qos_profile_sensor_data

from ghv_ros.topics import BY_NAME


class ConfigurationError(ValueError):
    """A parameter value outside its allowed set; the message names parameter and range."""


def qos_for(topic: str) -> QoSProfile:
    """QoS of a graph topic by its class in ghv_ros.topics (sensor: best effort; command: reliable)."""
    kind = BY_NAME[topic].qos
    if kind == "sensor":
        return qos_profile_sensor_data
    return QoSProfile(
        depth=10,
        reliability=QoSReliabilityPolicy.RELIABLE,
        history=QoSHistoryPolicy.KEEP_LAST,
    )


def run(node_factory: Callable[[], Node], args: list[str] | None = None) -> int:
    """Create the node, spin it until shutdown, and return the process exit status."""
    rclpy.init(args=args if args is not None else sys.argv)
    node = None
    status = 0
    try:
        node = node_factory()
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except ConfigurationError as exc:
        print(f"[{getattr(node, 'name', 'ghv_ros')}] configuration error: {exc}", file=sys.stderr)
        status = 2
    except Exception:  # noqa: BLE001 - reported, with traceback, and turned into exit status 1
        traceback.print_exc()
        status = 1
    finally:
        if node is not None:
            close = getattr(node, "close", None)
            if close is not None:
                try:
                    close()  # e.g. the recorder finishing its MCAP file
                except Exception:  # noqa: BLE001 - reported, and the exit status says so
                    traceback.print_exc()
                    status = status or 1
            node.destroy_node()
        rclpy.try_shutdown()
    return status
