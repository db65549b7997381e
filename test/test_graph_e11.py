"""E11 (section 7.6) on the node graph: the GHV 6-DOF plant node with no input delay, no unstart
model and the "direct" surfaces, the reference node's body-rate doublet/step, the velocity node's
chapter-7 law (``sampled_data.vehicle: ghv``) at T. Each run is compared with `ghv sim` of the same
files: the semantics are the same (the state of t_n read exactly, the command of t_n held from
t_n, the rate command sampled at t_n, the same plant and law code), so the comparison is bit for
bit."""

from __future__ import annotations

import subprocess

import numpy as np
import pytest

from conftest import REPO, launch_argv
from ghv_ros.analysis.load import load_run
from ghv_ros.analysis.metrics import rate_tracking_error
from ghv_ros.runtime.config_io import node_parameters
from ghv_ros.sim.runner import run as sim_run

# Outcomes that do not depend on wall-clock timing: tools/test.sh runs these two at a time.
pytestmark = pytest.mark.lockstep

STATE = ("airspeed", "phi", "theta", "psi", "beta", "alpha", "p", "q", "r", "north", "east", "altitude")


@pytest.mark.parametrize("name, T", [("e11_ghv_sampled_data_T0p15", 0.15), ("e11_ghv_continuous_zoh_T0p1", 0.1)])
def test_e11_graph_run_equals_ghv_sim_bit_for_bit(ros_env, tmp_path, name, T):
    files = [REPO / "config/default.yaml", REPO / "config/experiments" / f"{name}.yaml"]
    mcap = tmp_path / f"{name}.mcap"
    r = subprocess.run(launch_argv(files[1:], mcap), env=ros_env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    assert "started 6 nodes" in r.stdout and "position_ndi" not in r.stdout.split("started")[1].split("\n")[0]
    run = load_run(str(mcap))
    oracle = sim_run([str(f) for f in files]).streams

    truth = run["truth/state"]
    assert set(truth["vehicle"]) == {"ghv6dof"} and truth.t[-1] == 10.0 and len(truth) == 1001
    x = oracle["truth/state"]["x"]
    assert np.allclose(truth.t, oracle["truth/state"]["t"], rtol=0, atol=1e-9)
    x_graph = np.column_stack([truth[f] for f in STATE])
    assert np.array_equal(x_graph, x), np.max(np.abs(x_graph - x), axis=0)

    cmd = run["control/surface_command"]
    sim_cmd = oracle["control/surface_command"]
    assert np.allclose(np.diff(cmd.t), T) and np.allclose(cmd.t, sim_cmd["t"], rtol=0, atol=1e-9)   # one command per T, held
    assert cmd["names"][0] == ["delta_f_r", "delta_f_l", "delta_t_r", "delta_t_l"]
    assert np.array_equal(np.array(list(cmd["deflection"]), float), sim_cmd["deflection"])
    assert np.array_equal(np.asarray(cmd["throttle"], float), sim_cmd["throttle"])

    # the experiment's point, measured with these files: tracking without divergence, the roll
    # doublet flown (peak |p| above 4 deg/s of the 5 deg/s command), errors small after 8 s
    assert np.max(np.abs(np.degrees(truth["p"]))) > 4.0
    bandwidth = node_parameters([str(f) for f in files], "velocity_ndi")["sampled_data.reference_bandwidth_rad_s"]
    t, e = rate_tracking_error(oracle, bandwidth)
    assert np.all(np.sqrt(np.mean(e[t >= 8.0] ** 2, axis=0)) < np.radians(0.5))


def test_plant_refuses_the_ghv_surface_model_on_the_f16_naming_the_parameter(ros_env, tmp_path):
    bad = tmp_path / "bad_actuators.yaml"
    bad.write_text("launcher:\n  ros__parameters:\n    nodes: [plant]\nplant:\n  ros__parameters:\n"
                   "    vehicle: f16\n    actuators: direct\n")
    r = subprocess.run(launch_argv([bad], tmp_path / "run.mcap"), env=ros_env, capture_output=True,
                       text=True, timeout=120)
    out = r.stdout + r.stderr
    assert r.returncode == 2, out[-3000:]
    assert "parameter 'actuators' of node 'plant'" in out and "'f16'" in out, out[-3000:]
