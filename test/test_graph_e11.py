"""E11 (section 7.6) on the node graph: the GHV 6-DOF plant node with no input delay, no unstart
model and the "direct" surfaces, the reference node's body-rate doublet/step (E11_TRAJECTORY), the
velocity node's chapter-7 law (``preset: e11``) at T. Each run is compared with the in-process
loop ``sim.sampled_data_loop.run_e11`` of the same T, law and seed: the semantics are the same
(the state of t_n read exactly, the command of t_n held from t_n, the rate command sampled at t_n,
the same plant kernels), so the comparison is bit for bit."""

from __future__ import annotations

import subprocess

import numpy as np
import pytest

from conftest import REPO, launch_argv
from ghv_ros.analysis.load import load_run
from ghv_ros.sim.sampled_data_loop import ghv_context, run_e11

STATE = ("airspeed", "phi", "theta", "psi", "beta", "alpha", "p", "q", "r", "north", "east", "altitude")


@pytest.fixture(scope="module")
def context():
    return ghv_context()  # trim and assumed-model fit, shared by the in-process runs


@pytest.mark.parametrize("name, T, law", [("e11_ghv_sampled_data_T0p15", 0.15, "sampled_data"),
                                          ("e11_ghv_continuous_zoh_T0p1", 0.1, "continuous_zoh")])
def test_e11_graph_run_equals_run_e11_bit_for_bit(ros_env, tmp_path, context, name, T, law):
    mcap = tmp_path / f"{name}.mcap"
    r = subprocess.run(launch_argv([REPO / "config/experiments" / f"{name}.yaml"], mcap), env=ros_env,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    assert "started 6 nodes" in r.stdout and "position_ndi" not in r.stdout.split("started")[1].split("\n")[0]
    run = load_run(str(mcap))
    res = run_e11(T, law, seed=1, context=context)
    assert not res.diverged

    truth = run["truth/state"]
    assert set(truth["vehicle"]) == {"ghv6dof"} and truth.t[-1] == 10.0 and len(truth) == 1001
    rows = np.round(truth.t / 1e-3).astype(int)          # 10 ms outputs -> the loop's 1 ms record
    keep = rows < len(res.t)                             # the loop ends at its last whole sample
    rows = rows[keep]
    assert res.t[-1] > 10.0 - T - 1e-9 and np.allclose(res.t[rows], truth.t[keep], rtol=0, atol=1e-9)
    x_graph = np.column_stack([truth[f] for f in STATE])[keep]
    assert np.array_equal(x_graph, res.x[rows]), np.max(np.abs(x_graph - res.x[rows]), axis=0)

    cmd = run["control/surface_command"]
    n = len(res.u_samples)                               # samples at n·T < 10 s; the graph adds t = 10
    assert len(cmd) == n + 1 and np.allclose(np.diff(cmd.t), T)   # one command per T, held
    assert cmd["names"][0] == ["delta_f_r", "delta_f_l", "delta_t_r", "delta_t_l"]
    u_graph = np.array(list(cmd["deflection"]), float)[:n]
    assert np.array_equal(u_graph, res.u_samples)
    assert np.array_equal(np.asarray(cmd["throttle"], float)[:n], res.throttle_samples)

    # the experiment's point, measured with these files: tracking without divergence, the roll
    # doublet flown (peak |p| above 4 deg/s of the 5 deg/s command), errors small after 8 s
    p = np.degrees(truth["p"])
    assert np.max(np.abs(p)) > 4.0
    assert np.all(res.rms_error_after(8.0) < np.radians(0.5))


def test_plant_refuses_the_ghv_surface_model_on_the_f16_naming_the_parameter(ros_env, tmp_path):
    bad = tmp_path / "bad_actuators.yaml"
    bad.write_text("launcher:\n  ros__parameters:\n    nodes: [plant]\nplant:\n  ros__parameters:\n"
                   "    vehicle: f16\n    actuators: direct\n")
    r = subprocess.run(launch_argv([bad], tmp_path / "run.mcap"), env=ros_env, capture_output=True,
                       text=True, timeout=120)
    out = r.stdout + r.stderr
    assert r.returncode == 2, out[-3000:]
    assert "parameter 'actuators' of node 'plant'" in out and "'f16'" in out, out[-3000:]
