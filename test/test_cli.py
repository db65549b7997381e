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
