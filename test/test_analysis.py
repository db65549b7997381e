"""Analysis: metrics against known signals, and a report of a real recorded run."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from conftest import REPO
from ghv_ros.analysis import metrics

# Outcomes that do not depend on wall-clock timing: tools/test.sh runs these two at a time.
pytestmark = pytest.mark.lockstep


def test_ise_of_a_known_signal():
    t = np.linspace(0.0, 2.0, 2001)
    assert metrics.ise(t, np.full_like(t, 3.0)) == pytest.approx(18.0)
    assert metrics.ise(t, np.sin(math.pi * t)) == pytest.approx(1.0, rel=1e-6)  # ∫0^2 sin² = 1
    with pytest.raises(ValueError):
        metrics.ise(t, t[:-1])


def test_exceedance_events_and_saturation_time():
    y = np.array([0.0, 5.0, 14.0, 13.0, -6.0])
    assert metrics.exceedance(y, -4.5, 13.5) == pytest.approx(1.5)
    assert metrics.exceedance(np.zeros(3), -1, 1) == 0.0
    t = np.arange(10) * 0.1
    flag = np.array([0, 1, 1, 0, 0, 1, 1, 1, 1, 1], bool)
    ev = metrics.events(t, flag)
    assert ev[0] == pytest.approx((0.1, 0.3)) and ev[1][0] == pytest.approx(0.5) and ev[1][1] is None
    assert metrics.time_true(t, flag) == pytest.approx(0.6)


def test_timing_counts_missing_instants():
    t = np.delete(np.arange(101) * 0.01, [10, 50])
    row = metrics.timing(t, 0.01)
    assert row["expected_samples"] == 101 and row["missing_samples"] == 2


def test_analyze_a_recorded_run(ros_env, tmp_path):
    run = tmp_path / "run.mcap"
    extra = tmp_path / "short.yaml"
    extra.write_text("plant:\n  ros__parameters:\n    duration_s: 2.0\n")
    r = subprocess.run([sys.executable, "-P", "-m", "ghv_ros.cli.main", "launch", "--params", str(REPO / "config/default.yaml"),
                        "--params", str(extra), "--record", str(run), "--analyze"],
                       env=ros_env, capture_output=True, text=True, timeout=240)
    assert r.returncode == 0, r.stdout + r.stderr
    out = tmp_path / "run_report"
    report = (out / "report.md").read_text()
    m = json.loads((out / "metrics.json").read_text())
    assert m["duration_s"] == pytest.approx(2.0)
    assert m["unstart_events"] == 0 and m["alpha_exceedance_deg"] == 0.0
    assert "| /truth/state | 201 | 100.00 |" in report
    for png in ("aero_angles_surfaces_speed.png", "euler_and_rates.png", "alpha_beta_plane.png"):
        assert (out / png).stat().st_size > 10_000
    # The run's parameters travel in the file: it can be repeated from the MCAP alone.
    from ghv_ros.analysis.load import load_run
    meta = load_run(str(run)).metadata
    resolved = json.loads(meta["ghv_ros.parameters"]["resolved"])
    assert resolved["plant"]["ros__parameters"]["duration_s"] == 2.0
    assert meta["ghv_ros"]["seed"] == "1"
    # compare overlays two runs
    r = subprocess.run(["ghv", "compare", str(run), str(run), "--out", str(tmp_path / "cmp"), "--labels", "a", "b"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "| alpha_max_deg |" in (tmp_path / "cmp" / "compare.md").read_text()
