"""Component configurations from parameters, the same way for the ROS nodes and `ghv sim`.

A component's configuration is a frozen dataclass whose fields are its parameters (name, type
from the default, validation in the dataclass). The node declares every field as a ROS parameter
(``GhvNode.declare_config``); ``ghv sim`` reads the same fields from the same YAML file
(``node_parameters``). Both build the dataclass with ``config_from_params``, so a value is
validated once, by the same code, with the same message.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import yaml


def field_defaults(cls) -> dict[str, Any]:
    """name -> default of every field of a config dataclass (tuples as lists, for ROS)."""
    out = {}
    for f in dataclasses.fields(cls):
        if f.default is not dataclasses.MISSING:
            value = f.default
        elif f.default_factory is not dataclasses.MISSING:  # type: ignore[misc]
            value = f.default_factory()  # type: ignore[misc]
        else:
            raise TypeError(f"{cls.__name__}.{f.name} has no default; it cannot be a parameter")
        out[f.name] = list(value) if isinstance(value, tuple) else value
    return out


def config_from_params(cls, params: dict[str, Any], where: str = "", fixed: dict[str, Any] | None = None):
    """Build ``cls`` from parameter values (unknown names refused, lists -> tuples)."""
    names = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(params) - names)
    if unknown:
        raise ValueError(f"unknown parameter(s) {unknown}{where}; allowed: {sorted(names)}")
    defaults = field_defaults(cls)
    kwargs = {}
    for name, value in {**params, **(fixed or {})}.items():
        default = defaults.get(name)
        if isinstance(default, list):
            value = tuple(value) if isinstance(value, (list, tuple)) else value
        elif isinstance(default, float) and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        kwargs[name] = value
    try:
        return cls(**kwargs)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{cls.__name__}{where}: {exc}") from None


def check_parameter_files(files: list[str]) -> None:
    """Refuse what no node would read: a top-level section that is not ``/**``, ``launcher`` or
    a node of the graph, and a ``/**`` key outside ``graph.GLOBAL_PARAMETERS``.

    The nodes check their own sections themselves (unknown keys, types, ranges); a typo in a
    section name or in ``/**`` would otherwise pass silently, since every node ignores the
    ``/**`` keys it does not declare.
    """
    from ghv_ros.graph import FILE_SECTIONS, GLOBAL_PARAMETERS

    for path in files:
        doc = _load(path)
        for section, block in doc.items():
            name = section[1:] if section.startswith("/") and section != "/**" else section
            if name not in FILE_SECTIONS:
                raise ValueError(f"{path}: section '{section}' is not a node of the graph; allowed: "
                                 f"{list(FILE_SECTIONS)}")
            if section == "/**" and isinstance(block, dict):
                keys = set((block.get("ros__parameters") or {}))
                unknown = sorted(keys - GLOBAL_PARAMETERS)
                if unknown:
                    raise ValueError(
                        f"{path}: section '/**' sets {unknown}, which no node reads for the whole "
                        f"graph; allowed there: {sorted(GLOBAL_PARAMETERS)} (node-specific "
                        "parameters go in the node's own section)")


def _load(path: str) -> dict:
    try:
        with open(path, encoding="utf-8") as f:
            doc = yaml.safe_load(f) or {}
    except OSError as exc:
        raise ValueError(f"cannot read parameter file {path}: {exc}") from None
    except yaml.YAMLError as exc:
        raise ValueError(f"parameter file {path} is not valid YAML: {exc}") from None
    if not isinstance(doc, dict):
        raise ValueError(f"parameter file {path} must map node names to 'ros__parameters'")
    return doc


def node_parameters(files: list[str], node: str) -> dict[str, Any]:
    """A node's parameters from ROS-format YAML files: ``/**`` then ``node`` sections, later files win."""
    out: dict[str, Any] = {}
    for path in files:
        doc = _load(path)
        for section in ("/**", node, "/" + node):
            block = doc.get(section)
            if block is None:
                continue
            if not isinstance(block, dict) or set(block) != {"ros__parameters"}:
                raise ValueError(f"{path}: section '{section}' must contain exactly 'ros__parameters'")
            out.update(block["ros__parameters"] or {})
    return out
