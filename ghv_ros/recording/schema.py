"""Full concatenated ``ros2msg`` definitions, as rosbag2 writes them into MCAP schemas.

The schema of a type is its own ``.msg`` text followed, for every type it depends on (depth
first, each once), by a line of 80 ``=``, a line ``MSG: pkg/Type`` and that type's text. The
``.msg`` files are read from the installed packages' ``share/<pkg>/msg/`` (ament index), so this
needs no ROS runtime.
"""

from __future__ import annotations

import functools
import os
import re

from ament_index_python.packages import get_package_share_directory

from ghv_ros.ament import ensure_ament_prefix_path

SEPARATOR = "=" * 80
PRIMITIVES = {
    "bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16",
    "int32", "uint32", "int64", "uint64", "string", "wstring",
}


@functools.lru_cache(maxsize=None)
def msg_text(pkg: str, name: str) -> str:
    """The .msg text of pkg/Type, from the installed share directory."""
    ensure_ament_prefix_path()
    path = os.path.join(get_package_share_directory(pkg), "msg", name + ".msg")
    with open(path, encoding="utf-8") as f:
        return f.read()


def _dependencies(pkg: str, text: str) -> list[tuple[str, str]]:
    """Non-primitive field types of a .msg text, as (package, Type), in field order."""
    deps = []
    for line in text.splitlines():
        code = line.split("#", 1)[0].strip()
        tokens = code.split()
        if len(tokens) < 2 or "=" in code:  # blank, comment or constant (constants are primitive)
            continue
        base = re.sub(r"(<=\d+)?(\[[^\]]*\])?$", "", tokens[0])
        base = re.sub(r"<=\d+$", "", base)
        if base in PRIMITIVES:
            continue
        dep_pkg, _, dep_name = base.rpartition("/")
        deps.append((dep_pkg or pkg, dep_name))
    return deps


def full_definition(msg_type: str) -> str:
    """'pkg/msg/Type' -> the rosbag2-style concatenated definition."""
    pkg, _, name = msg_type.split("/")
    root = msg_text(pkg, name)
    parts = [root.rstrip("\n")]
    seen: set[tuple[str, str]] = set()

    def visit(p: str, text: str) -> None:
        for dep in _dependencies(p, text):
            if dep in seen:
                continue
            seen.add(dep)
            dep_text = msg_text(*dep)
            parts.append(f"{SEPARATOR}\nMSG: {dep[0]}/{dep[1]}\n{dep_text.rstrip(chr(10))}")
            visit(dep[0], dep_text)

    visit(pkg, root)
    return "\n".join(parts) + "\n"
