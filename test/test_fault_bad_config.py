"""Bad configuration (issue 10): every kind of invalid parameter file or value given to
`ghv launch` ends with a clear message (naming the file, the section or node, the key and what is
allowed), exit status 2, and no process left behind."""

from __future__ import annotations

import subprocess
import time

import pytest

from conftest import launch_argv, processes_matching
from ghv_ros.runtime.config_io import check_parameter_files

KNOWN = ["plant", "reference", "recorder", "launcher"]

# (case, YAML text, what the message must contain, whether nodes start before it is caught)
CASES = [
    ("yaml_syntax", "reference:\n  ros__parameters:\n    alpha.shape: [doublet\n",
     ["is not valid YAML", "line 3"], False),
    ("not_a_mapping", "- plant\n- reference\n", ["must map node names", "got a list"], False),
    ("unknown_section", "refernce:\n  ros__parameters:\n    alpha.shape: doublet\n",
     ["section 'refernce' names no node of the graph", "'reference'"], False),
    ("missing_ros__parameters", "reference:\n  alpha.shape: doublet\n",
     ["section 'reference' must contain exactly 'ros__parameters:'"], False),
    ("mixed_list", "position_ndi:\n  ros__parameters:\n    k_diag: [1, 4.0]\n",
     ["k_diag", "mixes double and integer", "e.g. 1.0"], False),
    ("unknown_node_in_launcher_nodes", "launcher:\n  ros__parameters:\n    nodes: [plant, refrence]\n",
     ["'launcher: nodes'", "unknown: ['refrence']", "'reference'"], False),
    ("unknown_launcher_key", "launcher:\n  ros__parameters:\n    node: [plant]\n",
     ["'launcher' section (in", "has no parameter(s) ['node']; its only parameter is 'nodes'"], False),
    ("unknown_key", "reference:\n  ros__parameters:\n    amplitud_deg: 3.0\n",
     ["node 'reference' has no parameter 'amplitud_deg'", "alpha.amplitude_deg", "configuration error in node(s) reference"],
     True),
    ("wrong_type", "reference:\n  ros__parameters:\n    alpha.amplitude_deg: big\n",
     ["parameter 'alpha.amplitude_deg' of node 'reference'", "DOUBLE"], True),
    ("out_of_range", "/**:\n  ros__parameters:\n    graph.reference_rate_hz: -5.0\n",
     ["parameter 'graph.reference_rate_hz'", "10000.0"], True),
    ("component_range", "position_ndi:\n  ros__parameters:\n    k_diag: [1.0, -4.0]\n",
     ["k_diag", "must be > 0", "position_ndi"], True),
    ("recorder_lag_beyond_history", "plant:\n  ros__parameters:\n    recorder_lag_max_s: 2.0\n",
     ["parameter 'recorder_lag_max_s' of node 'plant'", "must be in [0, 0.9] s", "lockstep history of 100"], True),
    ("unknown_fault_topic", "/**:\n  ros__parameters:\n    fault.drop_topics: [sensors/measurment]\n",
     ["fault.drop_topics", "sensors/measurment", "sensors/measurement"], True),
]


@pytest.mark.parametrize("case,text,expected,starts", CASES, ids=[c[0] for c in CASES])
def test_invalid_parameter_file_is_refused_clearly_and_leaves_no_process(ros_env, tmp_path, case, text,
                                                                          expected, starts):
    bad = tmp_path / f"bad_{case}.yaml"
    bad.write_text(text)
    t0 = time.monotonic()
    r = subprocess.run(launch_argv([bad], tmp_path / "run.mcap"), env=ros_env, capture_output=True, text=True,
                       timeout=120)
    out = r.stdout + r.stderr
    assert r.returncode == 2, out[-3000:]
    assert str(bad) in out, out[-3000:]                        # the file is named
    for part in expected:
        assert part in out, (part, out[-3000:])
    assert ("started 8 nodes" in out) == starts, out[-2000:]   # caught before any process when it can be
    if not starts:
        assert time.monotonic() - t0 < 30.0
    assert processes_matching(str(tmp_path)) == []             # nothing left running


def test_missing_parameter_file_is_refused_before_anything_starts(ros_env, tmp_path):
    missing = tmp_path / "no_such.yaml"
    r = subprocess.run(launch_argv([missing], tmp_path / "run.mcap"), env=ros_env, capture_output=True, text=True,
                       timeout=60)
    assert r.returncode == 2 and f"parameter file {missing} does not exist" in r.stderr, r.stderr
    assert processes_matching(str(tmp_path)) == []


def test_structure_check_accepts_nested_keys_and_rejects_values_ros_cannot_hold(tmp_path):
    ok = tmp_path / "ok.yaml"
    ok.write_text("reference:\n  ros__parameters:\n    alpha:\n      shape: doublet\n      amplitude_deg: 2.0\n"
                  "/**:\n  ros__parameters:\n    fault.drop_topics: []\n")
    check_parameter_files([str(ok)], KNOWN)
    bad = tmp_path / "bad.yaml"
    bad.write_text("reference:\n  ros__parameters:\n    alpha.amplitude_deg:\n")
    with pytest.raises(ValueError, match="alpha.amplitude_deg' has no value"):
        check_parameter_files([str(bad)], KNOWN)
    bad.write_text("reference:\n  ros__parameters:\n    alpha.offset_deg: [[1.0], [2.0]]\n")
    with pytest.raises(ValueError, match="list elements must be numbers, booleans or strings"):
        check_parameter_files([str(bad)], KNOWN)
