"""ghv_ros: an ament_python package, installable by colcon and by pip.

Under colcon, setup.cfg sends the console scripts to lib/ghv_ros (the `ros2 run` contract).
Under pip (a wheel or an editable wheel), console scripts land in bin/ and this file adds small
wrappers to lib/ghv_ros/ that exec them, so `ros2 run`'s lookup (package prefix from the ament
index, then lib/ghv_ros/<exe>) works in the virtual environment too.
"""

import os
import sys
from glob import glob

from setuptools import find_packages, setup

PACKAGE = "ghv_ros"

# Node executables: `ros2 run ghv_ros <name>`; each runs ghv_ros.nodes.<name>:main through
# ghv_ros.nodes.entry, which takes SIGINT/SIGTERM from the first line (a quiet stop while importing).
NODES = [
    "plant",
    "sensors",
    "estimator",
    "position_ndi",
    "velocity_ndi",
    "unstart_monitor",
    "reference",
    "recorder",
]

here = os.path.dirname(os.path.abspath(__file__))


def _pip_wrappers():
    """Write lib/ghv_ros wrappers for a pip-built wheel; return their paths (relative)."""
    out_dir = os.path.join("build", "ros2_run_wrappers")
    os.makedirs(os.path.join(here, out_dir), exist_ok=True)
    paths = []
    for name in NODES:
        rel = os.path.join(out_dir, name)
        with open(os.path.join(here, rel), "w", encoding="utf-8") as f:
            # lib/ghv_ros/<name> -> <prefix>/bin/<name> (the console script pip wrote).
            f.write('#!/bin/sh\nexec "$(dirname "$0")/../../bin/%s" "$@"\n' % name)
        os.chmod(os.path.join(here, rel), 0o755)
        paths.append(rel)
    return paths


data_files = [
    ("share/ament_index/resource_index/packages", ["resource/" + PACKAGE]),
    ("share/" + PACKAGE, ["package.xml"]),
    ("share/" + PACKAGE + "/launch", sorted(glob("launch/*.py"))),
    ("share/" + PACKAGE + "/config", sorted(glob("config/*.yaml"))),
    ("share/" + PACKAGE + "/config/experiments", sorted(glob("config/experiments/*.yaml"))),
]
if any(cmd in sys.argv for cmd in ("bdist_wheel", "editable_wheel")):
    data_files.append(("lib/" + PACKAGE, _pip_wrappers()))

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(include=[PACKAGE, PACKAGE + ".*"]),
    package_data={PACKAGE: ["data/**/*.json", "data/**/*.md", "nodes/*.xml"]},
    data_files=[(d, f) for d, f in data_files if f],
    install_requires=["setuptools"],
    zip_safe=False,
    maintainer="ghv_ros developers",
    maintainer_email="ghv-ros@example.org",
    description="SIL setup for NDI adaptive flight control of hypersonic vehicles (ROS 2)",
    license="Apache-2.0",
    python_requires="==3.11.*",
    entry_points={
        "console_scripts": [f"{n} = {PACKAGE}.nodes.entry:{n}" for n in NODES]
        + ["ghv = ghv_ros.cli.main:main"],
    },
)
