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

#: A value's ROS type, for messages: the noun, and with its article.
TYPE_NOUNS = {bool: "boolean", int: "integer", float: "double", str: "string"}
TYPE_WORDS = {t: f"{'an' if n[0] in 'aeiou' else 'a'} {n}" for t, n in TYPE_NOUNS.items()}


def value_kind(value) -> type | None:
    """The ROS scalar type of ``value`` (bool, int, float, str), None for anything else."""
    for t in (bool, int, float, str):  # bool before int: True is an int in Python
        if isinstance(value, t):
            return t
    return None


def type_problem(default, value) -> str | None:
    """Why ``value`` does not have the type that ``default`` declares, as rclpy declares it (an
    integer is not a double: ``3`` for a double is refused, ``3.0`` accepted; a list holds
    elements of its default's element type), as one phrase starting ``= <value>``; None if it
    has. A default of no ROS type, or an empty list, declares nothing."""
    if isinstance(default, (list, tuple)):
        if not isinstance(value, (list, tuple)) and type(value).__name__ != "array":
            kinds = {value_kind(v) for v in default}
            what = f"list of {TYPE_NOUNS[kinds.pop()]}s" if len(kinds) == 1 and None not in kinds else "list"
            return f"= {value!r} must be a {what}"
        kinds = {value_kind(v) for v in default}
        if len(kinds) != 1 or None in kinds:
            return None
        want = kinds.pop()
        bad = [v for v in value if value_kind(v) is not want]
        if not bad:
            return None
        hint = " (write every number with a decimal point, e.g. 1.0)" if want is float else ""
        got = TYPE_WORDS[value_kind(bad[0])] if value_kind(bad[0]) else repr(bad[0])
        return f"= {list(value)!r}: its elements must be {TYPE_NOUNS[want]}s, not {got}{hint}"
    want = value_kind(default)
    if want is None or value_kind(value) is want:
        return None
    hint = f" (write {float(value)!r})" if want is float and value_kind(value) is int else ""
    got = TYPE_WORDS.get(value_kind(value), f"a {type(value).__name__}")
    return f"= {value!r} is {got}; it is declared {TYPE_WORDS[want]}{hint}"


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
        word = TYPE_WORDS.get(self.type, self.type.__name__)
        return f"{word} in {self.range_text()}" if self.type in (int, float) else word

    def range_text(self) -> str:
        lo = "-inf" if self.low is None else f"{self.low:g}"
        hi = "inf" if self.high is None else f"{self.high:g}"
        return f"[{lo}, {hi}]" + (" or NaN" if self.allow_nan else "")

    def problem(self, value) -> str | None:
        """Why ``value`` is not accepted (one phrase), or None."""
        want = self.type
        err = type_problem(self.default, value)
        if err or want is tuple:
            return err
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


class ParameterError(ValueError):
    """A node parameter whose value is not accepted, in one line: ``parameter '<name>' of node
    '<node>' <reason>``; a node adds the file that sets it (:meth:`located`)."""

    def __init__(self, node: str, name: str, reason: str):
        self.node, self.name, self.reason = node, name, reason
        super().__init__(self.located(""))

    def located(self, where: str) -> str:
        """The message with ``where`` (e.g. `` (set in e01.yaml)``) after the node's name."""
        return f"parameter '{self.name}' of node '{self.node}'{where} {self.reason}"


def values_of(params: dict, schema: tuple[ParamSpec, ...], node: str) -> dict:
    """{name: value} of every parameter of ``schema`` (:func:`value_of` each)."""
    return {s.name: value_of(params, s, node) for s in schema}


def value_of(params: dict, spec: ParamSpec, node: str):
    """The value of ``spec`` in a node's parameters (from its files), else its default;
    ValueError in one line naming the node and parameter when it is not accepted."""
    value = params.get(spec.name, spec.default)
    err = spec.problem(value)
    if err:
        raise ParameterError(node, spec.name, err)
    return tuple(value) if spec.type is tuple else value


def field_default(cls, f: dataclasses.Field):
    """The default of a dataclass field (its factory's value); TypeError if it has none."""
    if f.default is not dataclasses.MISSING:
        return f.default
    if f.default_factory is not dataclasses.MISSING:  # type: ignore[misc]
        return f.default_factory()  # type: ignore[misc]
    raise TypeError(f"{cls.__name__}.{f.name} has no default; it cannot be a parameter")


def described(default, description: str, unit: str = "", low: float | None = None,
              high: float | None = None, choices: tuple[str, ...] = (), allow_nan: bool = False):
    """A field of a component configuration dataclass, with what its parameter means:
    ``k_diag: tuple = described((1.0, 4.0), "feedback gain diagonal Kp (1.9)", "1/s")``. The
    dataclass still validates the value (``__post_init__``); ``low``/``high`` are the closed
    bounds a ROS descriptor can carry; ``allow_nan``: NaN is accepted besides them (a "not set" value)."""
    meta = {"description": description, "unit": unit, "low": low, "high": high, "choices": tuple(choices),
            "allow_nan": allow_nan}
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
