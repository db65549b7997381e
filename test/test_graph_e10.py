"""E10 on the node graph: the F-16 plant, the chapter-7 velocity-level laws at T = 0.4 s (the
velocity stage runs at 2.5 Hz and the plant holds its command), only the nodes E10 uses."""

import subprocess
import sys

import numpy as np

from conftest import REPO
from ghv_ros.analysis.load import load_run


def _run(ros_env, tmp_path, name):
    mcap = tmp_path / f"{name}.mcap"
    r = subprocess.run([sys.executable, "-P", "-m", "ghv_ros.cli.main", "launch", "--params",
                        str(REPO / "config/experiments" / f"{name}.yaml"), "--record", str(mcap)],
                       env=ros_env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    assert "started 6 nodes" in r.stdout and "position_ndi" not in r.stdout.split("started")[1].split("\n")[0]
    return load_run(str(mcap))


def test_e10_sampled_data_tracks_at_0p4_s_where_continuous_law_with_zoh_does_not(ros_env, tmp_path):
    sd = _run(ros_env, tmp_path, "e10_f16_sampled_data_T0p4")
    cz = _run(ros_env, tmp_path, "e10_f16_continuous_zoh_T0p4")
    for run in (sd, cz):
        assert set(run["truth/state"]["vehicle"]) == {"f16"}
        cmd = run["control/surface_command"]
        assert len(cmd) == 26 and np.allclose(np.diff(cmd.t), 0.4)   # one command per 0.4 s, held
        assert cmd["names"][0] == ["elevator", "aileron", "rudder"]
    p_sd, t_sd = np.degrees(sd["truth/state"]["p"]), sd["truth/state"].t
    p_cz, t_cz = np.degrees(cz["truth/state"]["p"]), cz["truth/state"].t
    assert t_sd[-1] == 10.0                                # flown to the end
    assert np.max(np.abs(p_sd[t_sd > 8.0])) < 5.0         # the roll doublet is over: back near 0
    assert np.max(np.abs(p_sd[(t_sd > 1.5) & (t_sd < 3.0)])) > 10.0   # the +20 deg/s half is flown
    # The continuous law with ZOH oscillates with growing amplitude. Where the model leaves its
    # tables before 10 s the plant ends the run (DIVERGED): on another CPU the last digits of
    # BLAS/numba arithmetic differ, and so may the instant it leaves them. Both are divergence.
    assert t_cz[-1] > 8.0 and np.max(np.abs(p_cz[t_cz > 7.0])) > 20.0
