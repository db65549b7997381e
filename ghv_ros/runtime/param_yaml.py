"""ROS 2 parameter files read with the rules of rcl's YAML parser, the one the nodes run on.

``ghv sim``, the launcher's checks and the nodes must give every value of a parameter file the
same type and number. YAML 1.1 (PyYAML's ``safe_load``) and rcl disagree on plain scalars
(``1.0e12`` is a string for the first and a double for the second), so the YAML structure is
read with PyYAML (``yaml.compose``: mappings, sequences, scalars and their quoting style) and
every scalar is typed as ``rcl_yaml_param_parser``'s ``get_value`` types it:

* quoted (``'...'`` or ``"..."``): a string;
* plain: a bool for ``true``/``false``, ``yes``/``no``, ``on``/``off``, ``y``/``n`` (lower,
  capitalised or upper case); else an integer when C ``strtol(text, 0)`` reads all of it
  within int64 (base 0: ``0x1F`` is hexadecimal, ``010`` octal); else a double when it is one
  of ``.inf``, ``+.inf``, ``-.inf``, ``.nan`` (each also ``.Inf``/``.INF``, ``.NaN``/``.NAN``) or
  when C ``strtod`` reads all of it without over- or underflow (``1e3``, ``3.``, ``inf``,
  ``nan``, hexadecimal ``0x1p3``); else a string (``~`` and ``null`` too, and ``1_000``);
* an empty plain value: an error (rcl: "No value at line N").

A sequence holds scalars of one type (rcl refuses ``[1, 2.0]``); a nested mapping is a
parameter namespace. ``load(path)`` returns the document as nested dicts and lists of those
values and raises ``ValueError`` naming the file and line.
"""

from __future__ import annotations

import copy
import math
import re
import sys

import yaml

_TRUE = {"Y", "y", "yes", "Yes", "YES", "true", "True", "TRUE", "on", "On", "ON"}
_FALSE = {"N", "n", "no", "No", "NO", "false", "False", "FALSE", "off", "Off", "OFF"}
_YAML_SPECIAL = {f"{sign}.{word}": value for sign, s in (("", 1.0), ("+", 1.0), ("-", -1.0))
                 for word, value in (("inf", s * math.inf), ("Inf", s * math.inf), ("INF", s * math.inf))}
_YAML_SPECIAL.update({".nan": math.nan, ".NaN": math.nan, ".NAN": math.nan})
_SPACE = " \t\n\v\f\r"
# C strtol, base 0, after leading white space: sign, then 0x-hex, 0-octal or decimal digits.
_INT = re.compile(r"[+-]?(?:0[xX][0-9a-fA-F]+|0[0-7]*|[1-9][0-9]*)")
# C strtod: decimal (digits with an optional point and exponent), hexadecimal, inf/infinity, nan.
_DEC = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
_HEX = re.compile(r"[+-]?0[xX](?:[0-9a-fA-F]+\.?[0-9a-fA-F]*|\.[0-9a-fA-F]+)(?:[pP][+-]?[0-9]+)?")
_WORD = re.compile(r"[+-]?(?:inf|infinity|nan)", re.IGNORECASE)
_INT64 = (-(2**63), 2**63 - 1)


def _strtol(text: str) -> int | None:
    body = text.lstrip(_SPACE)
    if not _INT.fullmatch(body):
        return None
    sign = -1 if body.startswith("-") else 1
    digits = body.lstrip("+-")
    if digits[:2] in ("0x", "0X"):
        value = int(digits[2:], 16)
    elif digits.startswith("0") and len(digits) > 1:
        value = int(digits, 8)
    else:
        value = int(digits)
    value *= sign
    return value if _INT64[0] <= value <= _INT64[1] else None  # ERANGE: not an integer


def _strtod(text: str) -> float | None:
    body = text.lstrip(_SPACE)
    if _WORD.fullmatch(body):
        return float(body)
    if _HEX.fullmatch(body):
        mant = body.lstrip("+-")
        value = float.fromhex(mant) if "p" in mant.lower() else float.fromhex(mant + "p0")
        value = -value if body.startswith("-") else value
    elif _DEC.fullmatch(body):
        value = float(body)
    else:
        return None
    digits = re.sub(r"[eEpP].*", "", body.lstrip("+-"))
    nonzero = any(c not in "0.xX" for c in digits)
    if math.isinf(value) or (nonzero and abs(value) < sys.float_info.min):
        return None  # ERANGE (overflow, or underflow below the smallest normal double)
    return value


def scalar(text: str, quoted: bool = False):
    """The value rcl gives a YAML scalar ``text`` (``quoted``: written in quotes)."""
    if quoted:
        return text
    if text in _TRUE:
        return True
    if text in _FALSE:
        return False
    value = _strtol(text)
    if value is not None:
        return value
    if text in _YAML_SPECIAL:
        return _YAML_SPECIAL[text]
    value = _strtod(text)
    if value is not None:
        return value
    return text


def _value(node, path: str, keys: tuple[str, ...] = ()):
    line = node.start_mark.line + 1
    where = f"{path}: '{': '.join(keys)}'"
    if isinstance(node, yaml.ScalarNode):
        quoted = node.style in ("'", '"')
        if not quoted and node.value == "" and node.tag != "tag:yaml.org,2002:str":
            raise ValueError(f"{where} has no value (line {line})")
        return scalar(node.value, quoted)
    if isinstance(node, yaml.SequenceNode):
        items = []
        for item in node.value:
            if not isinstance(item, yaml.ScalarNode):
                raise ValueError(f"{where} (line {line}): list elements must be numbers, booleans or strings")
            items.append(_value(item, path, keys))
        return items
    out = {}
    for key, value in node.value:
        if not isinstance(key, yaml.ScalarNode):
            raise ValueError(f"{path}, line {key.start_mark.line + 1}: a key must be a name")
        out[key.value] = _value(value, path, keys + (key.value,))
    return out


def loads(text: str, path: str = "<text>"):
    """The document in ``text`` (None when empty), its scalars typed as rcl types them."""
    try:
        node = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError as exc:
        raise ValueError(f"parameter file {path} is not valid YAML: {exc}") from None
    return None if node is None else _value(node, path)


#: (path, text) -> parsed document: PyYAML's pure-Python parser is the slow part of reading a
#: file, and the launcher, ``ghv sim`` and every node read the same few files many times.
_PARSED: dict[tuple[str, str], object] = {}


def load(path: str):
    """The document of the parameter file ``path`` (None when empty); ValueError naming the file
    when it cannot be read or is not valid YAML. The file is read at every call; a text parsed
    before is not parsed again (the caller gets its own copy)."""
    try:
        with open(path, encoding="utf-8") as f:
            text = f.read()
    except OSError as exc:
        raise ValueError(f"cannot read parameter file {path}: {exc}") from None
    key = (str(path), text)
    if key not in _PARSED:
        if len(_PARSED) > 256:
            _PARSED.clear()
        _PARSED[key] = loads(text, path)
    return copy.deepcopy(_PARSED[key])
