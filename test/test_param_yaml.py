"""One meaning for every parameter file: `param_yaml` (what `ghv sim` and the launcher's checks
read) types each value as rcl does for the nodes. Each case is written to a real parameter file
and read both by rcl (a real rclpy node declaring its parameters from the file's overrides) and
by `param_yaml`; the types and numbers must be the same, and a file rcl refuses is refused."""

import math
import subprocess
import sys

import pytest

from ghv_ros.runtime import param_yaml

SCALARS = ["1.0e12", "1e3", "3", "3.0", "-3", "+7", ".inf", "-.inf", "+.INF", ".nan", ".NaN", "~", "null",
           "'3.0'", '"1e3"', "yes", "n", "On", "True", "FALSE", "0x1F", "010", "08", "1_000", "3.", ".5", "inf",
           "-Infinity", "nan", "1e999", "1e-400", "9223372036854775807", "9223372036854775808", "0x1p3",
           "abc", "'true'", "1.5e+3", "e3", "-0.0"]
LISTS = ["[1.0, 2.0]", "[1, 2]", "['a', 'b']", "[true, no]", "[1.0e12, .inf]", "['1', '2.0']"]

READ_WITH_RCL = r"""
import json, math, sys
import rclpy
from rclpy.context import Context
from rclpy.node import Node
ctx = Context()
try:
    rclpy.init(args=["x", "--ros-args", "--params-file", sys.argv[1]], context=ctx)
except Exception as exc:
    print(json.dumps({"refused": type(exc).__name__})); sys.exit(0)
node = Node("probe", context=ctx, automatically_declare_parameters_from_overrides=True)
def enc(v):
    if isinstance(v, float) and not math.isfinite(v):
        return {"float": repr(v)}
    if isinstance(v, (list, tuple)) or type(v).__name__ == "array":
        return [enc(x) for x in v]
    return {type(v).__name__: v if not isinstance(v, float) else repr(v)}
out = {p.name: enc(p.value) for p in node._parameters.values() if p.name.startswith("v")}
print(json.dumps(out))
node.destroy_node(); rclpy.shutdown(context=ctx)
"""


def _enc(v):
    """param_yaml's value in the form the rcl probe prints (type name and value, floats by repr)."""
    if isinstance(v, list):
        return [_enc(x) for x in v]
    if isinstance(v, float):
        return {"float": repr(v)}
    return {type(v).__name__: v}


def _rcl(path):
    import json

    r = subprocess.run([sys.executable, "-P", "-c", READ_WITH_RCL, str(path)], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout.strip().splitlines()[-1])


def test_every_scalar_and_list_has_the_type_and_number_rcl_gives_it(tmp_path):
    texts = SCALARS + LISTS
    path = tmp_path / "cases.yaml"
    path.write_text("/**:\n  ros__parameters:\n" + "".join(f"    v{i}: {t}\n" for i, t in enumerate(texts)))
    rcl = _rcl(path)
    ours = param_yaml.load(str(path))["/**"]["ros__parameters"]
    for i, text in enumerate(texts):
        assert _enc(ours[f"v{i}"]) == rcl[f"v{i}"], (text, ours[f"v{i}"], rcl[f"v{i}"])
    # the cases the two YAML dialects read differently, as rcl reads them
    assert ours["v0"] == 1.0e12 and ours["v1"] == 1000.0 and ours["v2"] == 3 and isinstance(ours["v2"], int)
    assert ours["v11"] == "~" and ours["v13"] == "3.0" and math.isinf(ours["v6"])


@pytest.mark.parametrize("text", ["[1, 2.0]", "[1.0, 'a']", "[true, 1]", ""])
def test_a_file_rcl_refuses_is_refused_naming_the_file(tmp_path, text):
    path = tmp_path / "bad.yaml"
    path.write_text(f"/**:\n  ros__parameters:\n    v0: {text}\n")
    assert "refused" in _rcl(path)
    from ghv_ros.runtime.config_io import check_parameter_files

    with pytest.raises(ValueError, match=str(path).replace("/", ".")):
        check_parameter_files([str(path)])


def test_nested_mappings_are_parameter_namespaces(tmp_path):
    path = tmp_path / "nested.yaml"
    path.write_text("/**:\n  ros__parameters:\n    va:\n      b: 2.5\n      c: [1, 2]\n")
    rcl = _rcl(path)
    ours = param_yaml.load(str(path))["/**"]["ros__parameters"]
    assert rcl["va.b"] == _enc(ours["va"]["b"]) and rcl["va.c"] == _enc(ours["va"]["c"])


def test_a_run_id_is_always_a_string_for_rcl():
    """`ghv launch` gives every node `-p run_id:=ID`; an id of bare hex digits would read as an
    integer (642388977090) or a double (12e4567) about once in 140 launches, and the node would
    refuse it. Every id reads as a string."""
    from ghv_ros.cli.bringup import new_run_id

    assert param_yaml.scalar("642388977090") == 642388977090 and param_yaml.scalar("12e45") == 1.2e46
    for _ in range(20000):
        run_id = new_run_id()
        assert isinstance(param_yaml.scalar(run_id), str), run_id
