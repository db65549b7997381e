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


#: Why a configuration field outside a component's in-flight-tunable gains is refused at run time.
NOT_TUNABLE = "not tunable in flight: restart the node with the new value"


def tuned_config(config, tunable: tuple[str, ...], gains: dict[str, Any]):
    """``config`` (a frozen config dataclass) with the run-time ``gains`` replaced.

    Only fields named in ``tunable`` may change; each new value is converted as at start-up
    (lists -> tuples, integers -> float for float fields), must be finite, and the new
    configuration is validated by the dataclass itself (the same checks and messages as at
    start-up). Raises ValueError naming the field and what is allowed; ``config`` is unchanged.
    """
    import math

    cls = type(config)
    fields = {f.name for f in dataclasses.fields(cls)}
    kwargs = {}
    for name, value in gains.items():
        if name not in fields:
            raise ValueError(f"{name}: {cls.__name__} has no such field; allowed: {sorted(fields)}")
        if name not in tunable:
            raise ValueError(f"{name}: {NOT_TUNABLE} (tunable in flight: {', '.join(tunable) or 'none'})")
        old = getattr(config, name)
        values = list(value) if isinstance(value, (list, tuple)) else [value]
        if isinstance(old, tuple) != isinstance(value, (list, tuple)) or any(
                isinstance(v, bool) or not isinstance(v, (int, float)) for v in values):
            raise ValueError(f"{name} = {value!r} must be {'a list of numbers' if isinstance(old, tuple) else 'a number'}")
        if not all(math.isfinite(v) for v in values):
            raise ValueError(f"{name} = {value!r} must be finite")
        kwargs[name] = tuple(float(v) for v in values) if isinstance(old, tuple) else float(value)
    try:
        return dataclasses.replace(config, **kwargs)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{cls.__name__}: {exc}") from None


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


def node_parameters(files: list[str], node: str, wildcard: bool = True) -> dict[str, Any]:
    """A node's parameters from ROS-format YAML files: ``/**`` (unless ``wildcard`` is False)
    then ``node`` sections, later files win."""
    out: dict[str, Any] = {}
    for path in files:
        doc = _load(path)
        for section in (("/**",) if wildcard else ()) + (node, "/" + node):
            block = doc.get(section)
            if block is None:
                continue
            if not isinstance(block, dict) or set(block) != {"ros__parameters"}:
                raise ValueError(f"{path}: section '{section}' must contain exactly 'ros__parameters'")
            out.update(block["ros__parameters"] or {})
    return out


def _scalar_kind(v) -> str | None:
    if isinstance(v, bool):
        return "bool"
    if isinstance(v, int):
        return "integer"
    if isinstance(v, float):
        return "float"
    if isinstance(v, str):
        return "string"
    return None


def _check_value(path: str, section: str, key: str, value) -> None:
    where = f"{path}: '{section}: ros__parameters: {key}'"
    if isinstance(value, dict):
        for k, v in value.items():  # nested keys are dotted parameter names (alpha: {shape: ..})
            _check_value(path, section, f"{key}.{k}", v)
        return
    if isinstance(value, list):
        kinds = {_scalar_kind(v) for v in value}
        if None in kinds:
            raise ValueError(f"{where} = {value!r}: list elements must be numbers, booleans or strings")
        if len(kinds) > 1:
            hint = " (write every number with a decimal point, e.g. 1.0)" if kinds == {"integer", "float"} else ""
            raise ValueError(f"{where} = {value!r} mixes {' and '.join(sorted(kinds))} elements; a ROS "
                             f"parameter list has one type{hint}")
        return
    if value is None:
        raise ValueError(f"{where} has no value")
    if _scalar_kind(value) is None:
        raise ValueError(f"{where} = {value!r} is not a ROS parameter value (number, boolean, string or a list of one of them)")
    if key.startswith("graph.") and key.endswith("_rate_hz") and _scalar_kind(value) == "float":
        from ghv_ros.components.schedule import period_ns

        try:
            period_ns(rate_hz=value)  # a stage's period must be a whole number of µs
        except ValueError as exc:
            raise ValueError(f"{where}: {exc}") from None


def check_parameter_files(files: list[str], sections: tuple[str, ...] | list[str] | None = None) -> None:
    """Check ROS-format parameter files before any node starts: each readable, valid YAML, a
    mapping of known sections (``sections``, ``/**``, or ``/name``) to exactly
    ``ros__parameters:`` with a mapping of values ROS can hold (no mixed-type lists). Raises
    ValueError naming the file, the section and the key. (Each node checks its own keys, types
    and ranges when it starts.)"""
    if sections is None:
        from ghv_ros.graph import FILE_SECTIONS

        sections = [name for name in FILE_SECTIONS if name != "/**"]
    allowed = set(sections) | {"/**"} | {"/" + s for s in sections}
    for path in files:
        try:
            with open(path, encoding="utf-8") as f:
                doc = yaml.safe_load(f)
        except OSError as exc:
            raise ValueError(f"cannot read parameter file {path}: {exc}") from None
        except yaml.YAMLError as exc:
            raise ValueError(f"parameter file {path} is not valid YAML: {exc}") from None
        if doc is None:
            continue
        if not isinstance(doc, dict):
            raise ValueError(f"parameter file {path} must map node names to 'ros__parameters:' "
                             f"(got a {type(doc).__name__})")
        for section, block in doc.items():
            if section not in allowed:
                raise ValueError(f"{path}: section '{section}' names no node of the graph; allowed: "
                                 f"{sorted(set(sections) | {'/**'})}")
            if not isinstance(block, dict) or set(block) != {"ros__parameters"}:
                raise ValueError(f"{path}: section '{section}' must contain exactly 'ros__parameters:'")
            params = block["ros__parameters"]
            if params is None:
                continue
            if not isinstance(params, dict):
                raise ValueError(f"{path}: '{section}: ros__parameters' must be a mapping of parameter names "
                                 "to values")
            for key, value in params.items():
                _check_value(path, section, str(key), value)
            if section == "/**":
                _check_global_keys(path, params)


def _check_global_keys(path: str, params: dict) -> None:
    """Every node ignores the ``/**`` keys it does not declare, so a typo there would pass
    silently: only ``graph.GLOBAL_PARAMETERS`` (what more than one node reads) are allowed."""
    from ghv_ros.graph import GLOBAL_PARAMETERS

    unknown = sorted(set(map(str, params)) - GLOBAL_PARAMETERS)
    if unknown:
        raise ValueError(
            f"{path}: section '/**' sets {unknown}, which no node reads for the whole graph; "
            f"allowed there: {sorted(GLOBAL_PARAMETERS)} (node-specific parameters go in the "
            "node's own section)")

