"""Node parameters declared once: name, type, unit, allowed range, default, tunable in flight.

A node's schema is a tuple of :class:`ParamSpec`. The node declares each one from it
(``nodes/base.py`` ``declare_spec``: a ``ParameterDescriptor`` with the range, ``read_only`` for
what cannot change in flight and the description with its unit), ``ghv sim`` reads the same
parameter files through :func:`value_of` with the same default and check, and
``tools/parameter_table.py`` writes the table of every parameter in ``docs/parameters.md``.
ROS-free.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

#: A value's ROS type word, for messages.
_TYPE_WORDS = {bool: "a boolean", int: "an integer", float: "a double", str: "a string"}


@dataclass(frozen=True)
class ParamSpec:
    """One parameter of a node.

    Attributes
    ----------
    name : str
        The ROS parameter name (dotted for groups, e.g. ``flight.mach``).
    default : bool | int | float | str | tuple
        The value when no file sets it; its type is the parameter's type (a tuple: a list of
        its elements' type).
    description : str
        What it does, without the unit.
    unit : str
        ``"ft/s"``, ``"deg"``, ``"s"`` ...; ``""`` for a pure number, a flag or a name.
    low, high : float, optional
        Closed range of a number (``None``: unbounded on that side).
    choices : tuple of str
        The accepted strings of a choice (empty: any string).
    tunable : bool
        Changeable in flight through the parameter services; otherwise declared ``read_only``.
    allow_nan : bool
        NaN is accepted besides the range (a "not set" value, e.g. hold the trim).
    """

    name: str
    default: object
    description: str
    unit: str = ""
    low: float | None = None
    high: float | None = None
    choices: tuple[str, ...] = ()
    tunable: bool = False
    allow_nan: bool = False

    def __post_init__(self):
        err = self.problem(self.default)
        if err:
            raise ValueError(f"schema of '{self.name}': its default {err}")

    @property
    def type(self) -> type:
        return type(self.default)

    def text(self) -> str:
        """The descriptor's description: what, unit, range or choices, and whether tunable."""
        out = self.description + (f" [{self.unit}]" if self.unit else "")
        if self.choices:
            out += f"; one of: {', '.join(self.choices)}"
        elif self.low is not None or self.high is not None:
            out += f"; range {self.range_text()}"
        return out + ("; tunable in flight" if self.tunable else "; read-only after start")

    def allowed(self) -> str:
        """What is accepted, for messages: ``a double in [0, 10]``, ``one of a, b``."""
        if self.choices:
            return "one of " + ", ".join(self.choices)
        if self.type is tuple:
            return "a list"
        word = _TYPE_WORDS.get(self.type, self.type.__name__)
        return f"{word} in {self.range_text()}" if self.type in (int, float) else word

    def range_text(self) -> str:
        lo = "-inf" if self.low is None else f"{self.low:g}"
        hi = "inf" if self.high is None else f"{self.high:g}"
        return f"[{lo}, {hi}]" + (" or NaN" if self.allow_nan else "")

    def problem(self, value) -> str | None:
        """Why ``value`` is not accepted (one phrase), or None."""
        want = self.type
        if want is tuple:
            if not isinstance(value, (tuple, list)):
                return f"= {value!r} must be a list"
            return None
        if want is float and isinstance(value, int) and not isinstance(value, bool):
            return f"= {value!r} is an integer; it is declared a double (write {value}.0)"
        if not isinstance(value, want) or (want is int and isinstance(value, bool)):
            return f"= {value!r} must be {_TYPE_WORDS.get(want, want.__name__)}"
        if self.choices and value not in self.choices:
            return f"= {value!r}; allowed: {', '.join(self.choices)}"
        if want in (int, float):
            if isinstance(value, float) and math.isnan(value):
                return None if self.allow_nan else f"= {value!r} must be a number in {self.range_text()}"
            if isinstance(value, float) and not math.isfinite(value):
                return f"= {value!r} must be finite"
            if (self.low is not None and value < self.low) or (self.high is not None and value > self.high):
                return f"= {value!r} is outside {self.range_text()}" + (f" {self.unit}" if self.unit else "")
        return None


def values_of(params: dict, schema: tuple[ParamSpec, ...], node: str) -> dict:
    """{name: value} of every parameter of ``schema`` (:func:`value_of` each)."""
    return {s.name: value_of(params, s, node) for s in schema}


def value_of(params: dict, spec: ParamSpec, node: str):
    """The value of ``spec`` in a node's parameters (from its files), else its default;
    ValueError in one line naming the node and parameter when it is not accepted."""
    value = params.get(spec.name, spec.default)
    err = spec.problem(value)
    if err:
        raise ValueError(f"parameter '{spec.name}' of node '{node}' {err}")
    return tuple(value) if spec.type is tuple else value


def field_default(cls, f: dataclasses.Field):
    """The default of a dataclass field (its factory's value); TypeError if it has none."""
    if f.default is not dataclasses.MISSING:
        return f.default
    if f.default_factory is not dataclasses.MISSING:  # type: ignore[misc]
        return f.default_factory()  # type: ignore[misc]
    raise TypeError(f"{cls.__name__}.{f.name} has no default; it cannot be a parameter")


def described(default, description: str, unit: str = "", low: float | None = None,
              high: float | None = None, choices: tuple[str, ...] = ()):
    """A field of a component configuration dataclass, with what its parameter means:
    ``k_diag: tuple = described((1.0, 4.0), "feedback gain diagonal Kp (1.9)", "1/s")``. The
    dataclass still validates the value (``__post_init__``); ``low``/``high`` are the closed
    bounds a ROS descriptor can carry."""
    meta = {"description": description, "unit": unit, "low": low, "high": high, "choices": tuple(choices)}
    return dataclasses.field(default=default, metadata={"param": meta})


def config_schema(cls, prefix: str = "", skip: tuple[str, ...] = (), tunable=()) -> tuple[ParamSpec, ...]:
    """The schema of a configuration dataclass's fields (those not in ``skip``), in field order:
    each field's default and :func:`described` metadata (a field without it is described by
    its name); ``tunable``: the fields that may change in flight."""
    out = []
    for f in dataclasses.fields(cls):
        if f.name in skip:
            continue
        default = field_default(cls, f)
        meta = dict(f.metadata.get("param") or {"description": f"{cls.__name__}.{f.name}"})
        out.append(ParamSpec(prefix + f.name, tuple(default) if isinstance(default, list) else default,
                             tunable=f.name in tunable, **meta))
    return tuple(out)
