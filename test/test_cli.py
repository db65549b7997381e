"""The `ghv` command line (console script on the venv's PATH)."""

import subprocess

from conftest import REPO


def ghv(*args):
    return subprocess.run(["ghv", *args], capture_output=True, text=True, timeout=300)


def test_trim_ghv_prints_the_trim_and_its_residual():
    r = ghv("trim", "--vehicle", "ghv", "--mach", "6", "--altitude-ft", "80000")
    assert r.returncode == 0, r.stderr
    assert "alpha = theta      = 2.39" in r.stdout
    residual = float(r.stdout.split("max |residual|     =")[1].split()[0])
    assert residual < 1e-6


def test_trim_f16_e10_condition():
    r = ghv("trim", "--vehicle", "f16", "--vt-fps", "750", "--altitude-ft", "20000", "--xcg", "0.25")
    assert r.returncode == 0, r.stderr
    assert "converged" in r.stdout and "throttle = 0.3301" in r.stdout


def test_sim_of_a_diverging_run_says_so_in_one_line_saves_the_run_and_exits_1(tmp_path):
    """A closed loop that leaves the model's domain is a result, as on the graph (the plant node
    ends the run DIVERGED): `ghv sim` reports the run up to there, saves it, and exits 1. Here
    E10's continuous law with ZOH at T = 0.4 s with the gain K = 30 I3."""
    layer = tmp_path / "k30.yaml"
    layer.write_text("velocity_ndi:\n  ros__parameters:\n    sampled_data.K: 30.0\n")
    out = tmp_path / "run.npz"
    r = ghv("sim", str(REPO / "config/experiments/e10_f16_continuous_zoh_T0p4.yaml"), str(layer), "--save", str(out))
    assert r.returncode == 1, r.stdout + r.stderr
    line = [ln for ln in r.stderr.splitlines() if "DIVERGED" in ln]
    assert len(line) == 1 and line[0].startswith("ghv sim: DIVERGED: the closed loop diverged at t = "), r.stderr
    assert "F-16 left its envelope" in line[0] and "Traceback" not in r.stderr
    import numpy as np

    with np.load(out) as saved:
        t = saved["truth/state/t"]
    assert 1.0 < t[-1] < 10.0
