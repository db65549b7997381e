"""Layering of the package, checked on the source with ``ast`` (no import is run).

* nodes/, stages/, runtime/, control/, models/, estimation/ never import ``ghv_ros.sim`` or
  ``ghv_ros.cli``: what a node and the in-process runner share lives in stages/ (the logic
  behind each node) and runtime/ (sampling schedule, input gate, rate watch, configuration);
* stages/, runtime/, control/, models/, estimation/, sim/, analysis/ never import ``rclpy``: the
  numerical core, the in-process runner and the analysis run without ROS.

Every import counts, at module level or inside a function (the nodes import lazily), absolute or
relative (``from ..sim import x`` in ``ghv_ros/stages`` is ``ghv_ros.sim``), and so does
``importlib.import_module("...")`` / ``__import__("...")`` with a literal name. The checker itself
is tested on small sources that break each rule, so that a checker which finds nothing fails.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "ghv_ros"

NO_SIM_OR_CLI = ("nodes", "stages", "runtime", "control", "models", "estimation")
NO_RCLPY = ("stages", "runtime", "control", "models", "estimation", "sim", "analysis")
FORBIDDEN_SIM_CLI = ("ghv_ros.sim", "ghv_ros.cli")
FORBIDDEN_ROS = ("rclpy",)


def module_name(path: Path) -> str:
    """Dotted module name of a file under PACKAGE (``ghv_ros/a/b.py`` -> ``ghv_ros.a.b``;
    ``__init__.py`` -> its package)."""
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def imported_names(source: str, module: str, is_package: bool = False) -> list[tuple[int, str]]:
    """(line, absolute dotted name) of everything the source imports. ``from a import b`` gives
    both ``a`` and ``a.b`` (b may be a submodule); relative imports are resolved against
    ``module`` (a package's ``__init__`` when ``is_package``)."""
    tree = ast.parse(source)
    package = module if is_package else module.rpartition(".")[0]
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [(node.lineno, a.name) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                parts = package.split(".")
                if node.level - 1 > len(parts) - 1:
                    raise ValueError(f"{module}:{node.lineno}: relative import beyond the top package")
                base_parts = parts[:len(parts) - (node.level - 1)]
                base = ".".join(base_parts + ([node.module] if node.module else []))
            else:
                base = node.module or ""
            out.append((node.lineno, base))
            out += [(node.lineno, f"{base}.{a.name}") for a in node.names if a.name != "*"]
        elif isinstance(node, ast.Call) and node.args:
            f = node.func
            name = f.attr if isinstance(f, ast.Attribute) else (f.id if isinstance(f, ast.Name) else "")
            arg = node.args[0]
            if name in ("import_module", "__import__") and isinstance(arg, ast.Constant) \
                    and isinstance(arg.value, str):
                out.append((node.lineno, arg.value))
    return out


def hits(names, forbidden) -> list[tuple[int, str]]:
    return sorted({(ln, n) for ln, n in names
                   if any(n == f or n.startswith(f + ".") for f in forbidden)})


def violations(subpackages, forbidden) -> tuple[list[str], int]:
    """(['file:line imports name', ...], number of modules checked) over the subpackages."""
    found, n = [], 0
    for sub in subpackages:
        root = PACKAGE / sub
        files = sorted(root.rglob("*.py"))
        assert files, f"no modules under {root}: the layering test is looking in the wrong place"
        for path in files:
            n += 1
            names = imported_names(path.read_text(encoding="utf-8"), module_name(path),
                                   path.name == "__init__.py")
            found += [f"{path.relative_to(PACKAGE.parent)}:{ln} imports {name}"
                      for ln, name in hits(names, forbidden)]
    return found, n


def test_nodes_and_core_do_not_import_sim_or_cli():
    found, n = violations(NO_SIM_OR_CLI, FORBIDDEN_SIM_CLI)
    assert n > 50, f"only {n} modules found under {NO_SIM_OR_CLI}"
    assert not found, ("nodes/ and the ROS-free core must not import ghv_ros.sim or ghv_ros.cli "
                       "(move what they share into ghv_ros/stages or ghv_ros/runtime):\n" + "\n".join(found))


def test_core_sim_and_analysis_do_not_import_rclpy():
    found, n = violations(NO_RCLPY, FORBIDDEN_ROS)
    assert n > 50, f"only {n} modules found under {NO_RCLPY}"
    assert not found, ("stages/, runtime/, control/, models/, estimation/, sim/ and analysis/ must run "
                       "without ROS (no rclpy):\n" + "\n".join(found))


@pytest.mark.parametrize("source, module, is_package, forbidden, expected", [
    ("from ghv_ros.sim.runner import run\n", "ghv_ros.nodes.x", False, FORBIDDEN_SIM_CLI,
     [(1, "ghv_ros.sim.runner"), (1, "ghv_ros.sim.runner.run")]),
    ("def f():\n    from ..sim import observer_loops\n", "ghv_ros.stages.x", False,
     FORBIDDEN_SIM_CLI, [(2, "ghv_ros.sim"), (2, "ghv_ros.sim.observer_loops")]),
    ("from .. import cli\n", "ghv_ros.models.x", False, FORBIDDEN_SIM_CLI, [(1, "ghv_ros.cli")]),
    ("from ... import sim\n", "ghv_ros.models.ghv", True, FORBIDDEN_SIM_CLI, [(1, "ghv_ros.sim")]),
    ("import ghv_ros.cli.main as m\n", "ghv_ros.control.x", False, FORBIDDEN_SIM_CLI,
     [(1, "ghv_ros.cli.main")]),
    ("import importlib\nm = importlib.import_module('ghv_ros.sim.runner')\n", "ghv_ros.nodes.x",
     False, FORBIDDEN_SIM_CLI, [(2, "ghv_ros.sim.runner")]),
    ("import rclpy.node\n", "ghv_ros.sim.x", False, FORBIDDEN_ROS, [(1, "rclpy.node")]),
    ("if True:\n    from rclpy import qos\n", "ghv_ros.analysis.x", False, FORBIDDEN_ROS,
     [(2, "rclpy"), (2, "rclpy.qos")]),
    # not violations: similar names, and the allowed direction
    ("from ghv_ros.simulation import a\nimport ghv_ros.client\nimport rclpyx\n", "ghv_ros.nodes.x",
     False, FORBIDDEN_SIM_CLI + FORBIDDEN_ROS, []),
    ("from .observer_based_law import LoopParams\n", "ghv_ros.stages.x", False,
     FORBIDDEN_SIM_CLI, []),
    ("from ghv_ros.stages.assumed_model import controller_assumed_model\n", "ghv_ros.sim.x",
     False, FORBIDDEN_SIM_CLI, []),
])
def test_checker_finds_each_kind_of_import(source, module, is_package, forbidden, expected):
    assert hits(imported_names(source, module, is_package), forbidden) == expected
