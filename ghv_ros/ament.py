"""Locate the ament index of the environment ghv_ros runs in.

A sourced ROS 2 install sets AMENT_PREFIX_PATH. The virtual environment that tools/bootstrap.sh
builds is itself an ament prefix (the wheels put share/ament_index there) but nothing sets the
variable unless ``.venv/setup.bash`` is sourced, so fall back to this interpreter's prefix.
"""

from __future__ import annotations

import os
import sys


def ensure_ament_prefix_path() -> str:
    """Make sure AMENT_PREFIX_PATH includes an ament prefix; return its value."""
    current = os.environ.get("AMENT_PREFIX_PATH", "")
    if not current and os.path.isdir(os.path.join(sys.prefix, "share", "ament_index")):
        os.environ["AMENT_PREFIX_PATH"] = sys.prefix
    return os.environ.get("AMENT_PREFIX_PATH", "")
