"""Component configurations from parameters, the same way for the ROS nodes and `ghv sim`.

A component's configuration is a frozen dataclass whose fields are its parameters (name, type
from the default, validation in the dataclass). The node declares every field as a ROS parameter
(``GhvNode.declare_config``); ``ghv sim`` reads the same fields from the same YAML file
(``node_parameters``). Both build the dataclass with ``config_from_params``, so a value is
validated once, by the same code, with the same message. The files are read with rcl's typing
rules (``param_yaml``), so that a value has the type and number the nodes give it.
"""

from __future__ import annotations

import dataclasses
from typing import Any

from ghv_ros.runtime import param_yaml
from ghv_ros.runtime.parameters import TYPE_NOUNS, field_default, type_problem, value_kind


def field_defaults(cls) -> dict[str, Any]:
    """name -> default of every field of a config dataclass (tuples as lists, for ROS)."""
    out = {}
    for f in dataclasses.fields(cls):
        value = field_default(cls, f)
        out[f.name] = list(value) if isinstance(value, tuple) else value
    return out


def check_declared_type(name: str, default, value, where: str = "") -> None:
    """A parameter's value must have the type of its default (``parameters.type_problem``);
    ValueError naming the parameter otherwise."""
    err = type_problem(default, value)
    if err:
        raise ValueError(f"parameter '{name}'{where} {err}")


def config_from_params(cls, params: dict[str, Any], where: str = "", fixed: dict[str, Any] | None = None):
    """Build ``cls`` from parameter values (unknown names refused, each value of its default's
    type as ``check_declared_type`` says, lists -> tuples)."""
    names = {f.name for f in dataclasses.fields(cls)}
    unknown = sorted(set(params) - names)
    if unknown:
        raise ValueError(f"unknown parameter(s) {unknown}{where}; allowed: {sorted(names)}")
    defaults = field_defaults(cls)
    for name, value in params.items():
        check_declared_type(name, defaults.get(name), value, where)
    kwargs = {}
    for name, value in {**params, **(fixed or {})}.items():
        default = defaults.get(name)
        if isinstance(default, list):
            value = tuple(value) if isinstance(value, (list, tuple)) or type(value).__name__ == "array" else value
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
    doc = param_yaml.load(path) or {}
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


def _check_value(path: str, section: str, key: str, value) -> None:
    where = f"{path}: '{section}: ros__parameters: {key}'"
    if isinstance(value, dict):
        for k, v in value.items():  # nested keys are dotted parameter names (alpha: {shape: ..})
            _check_value(path, section, f"{key}.{k}", v)
        return
    if isinstance(value, list):
        kinds = {value_kind(v) for v in value}
        if None in kinds:
            raise ValueError(f"{where} = {value!r}: list elements must be numbers, booleans or strings")
        if len(kinds) > 1:
            hint = " (write every number with a decimal point, e.g. 1.0)" if kinds == {int, float} else ""
            raise ValueError(f"{where} = {value!r} mixes {' and '.join(sorted(TYPE_NOUNS[k] for k in kinds))} elements; a ROS "
                             f"parameter list has one type{hint}")
        return
    if value is None:
        raise ValueError(f"{where} has no value")
    if value_kind(value) is None:
        raise ValueError(f"{where} = {value!r} is not a ROS parameter value (number, boolean, string or a list of one of them)")
    if (key.startswith("graph.") and key.endswith("_rate_hz") and value_kind(value) is float
            and 0.0 < value < float("inf")):  # the node's declared range judges the others
        from ghv_ros.runtime.schedule import period_ns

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
        doc = param_yaml.load(path)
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
    silently: only ``graph_parameters.global_parameters()`` (what more than one node reads) are
    allowed."""
    from ghv_ros.runtime.graph_parameters import global_parameters

    allowed = global_parameters()
    unknown = sorted(set(map(str, params)) - allowed)
    if unknown:
        raise ValueError(
            f"{path}: section '/**' sets {unknown}, which no node reads for the whole graph; "
            f"allowed there: {sorted(allowed)} (node-specific parameters go in the "
            "node's own section)")

