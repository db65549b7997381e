"""E10 on the node graph: the F-16 plant, the chapter-7 velocity-level laws at T = 0.4 s (the
velocity stage runs at 2.5 Hz and the plant holds its command), only the nodes E10 uses; each
run equals `ghv sim` of the same file bit for bit, up to the instant the F-16 leaves its model's
domain where it does."""

import subprocess
import sys

import numpy as np
import pytest

from conftest import REPO
from ghv_ros.analysis.load import load_run
from ghv_ros.sim.divergence import DivergedError
from ghv_ros.sim.runner import run as sim_run

# Outcomes that do not depend on wall-clock timing: tools/test.sh runs these two at a time.
pytestmark = pytest.mark.lockstep

STATE = ("airspeed", "phi", "theta", "psi", "beta", "alpha", "p", "q", "r", "north", "east", "altitude")


def _run(ros_env, tmp_path, name):
    mcap = tmp_path / f"{name}.mcap"
    r = subprocess.run([sys.executable, "-P", "-m", "ghv_ros.cli.main", "launch", "--params",
                        str(REPO / "config/experiments" / f"{name}.yaml"), "--record", str(mcap)],
                       env=ros_env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    assert "started 6 nodes" in r.stdout and "position_ndi" not in r.stdout.split("started")[1].split("\n")[0]
    return load_run(str(mcap))


def _sim(name):
    files = [str(REPO / "config/default.yaml"), str(REPO / "config/experiments" / f"{name}.yaml")]
    try:
        return sim_run(files).streams
    except DivergedError as exc:  # the run up to the instant the plant ends it, as the plant node does
        return exc.result.streams


def test_e10_sampled_data_tracks_at_0p4_s_where_continuous_law_with_zoh_does_not(ros_env, tmp_path):
    names = ("e10_f16_sampled_data_T0p4", "e10_f16_continuous_zoh_T0p4")
    sd, cz = (_run(ros_env, tmp_path, n) for n in names)
    for name, run in zip(names, (sd, cz)):
        assert set(run["truth/state"]["vehicle"]) == {"f16"}
        cmd = run["control/surface_command"]
        assert np.allclose(np.diff(cmd.t), 0.4)   # one command per 0.4 s, held
        assert cmd["names"][0] == ["elevator", "aileron", "rudder"]
        oracle = _sim(name)
        truth = run["truth/state"]
        assert np.allclose(truth.t, oracle["truth/state"]["t"], rtol=0, atol=1e-9), name
        assert np.array_equal(np.column_stack([truth[f] for f in STATE]), oracle["truth/state"]["x"]), name
        assert np.array_equal(np.array(list(cmd["deflection"]), float),
                              oracle["control/surface_command"]["deflection"]), name
    assert len(sd["control/surface_command"]) == 26
    p_sd, t_sd = np.degrees(sd["truth/state"]["p"]), sd["truth/state"].t
    p_cz, t_cz = np.degrees(cz["truth/state"]["p"]), cz["truth/state"].t
    assert t_sd[-1] == 10.0                                # flown to the end
    assert np.max(np.abs(p_sd[t_sd > 8.0])) < 5.0         # the roll doublet is over: back near 0
    assert np.max(np.abs(p_sd[(t_sd > 1.5) & (t_sd < 3.0)])) > 10.0   # the +20 deg/s half is flown
    # The continuous law with ZOH oscillates with growing amplitude. Where the model leaves its
    # tables before 10 s the plant ends the run (DIVERGED): on another CPU the last digits of
    # BLAS/numba arithmetic differ, and so may the instant it leaves them. Both are divergence.
    assert t_cz[-1] > 8.0 and np.max(np.abs(p_cz[t_cz > 7.0])) > 20.0
