"""The ROS graph (lockstep, every node its own process over DDS) against `ghv sim` (the same
components in one process): the same parameter files give the same numbers, to the bit.
(E1 on the graph against `ghv sim`, bit for bit, is also checked by test_runtime_tuning,
test_fault_bad_values and test_isolation.)"""

import re
import subprocess
import sys

import numpy as np
import pytest

from conftest import REPO, duration_layer
from ghv_ros.analysis.load import load_run
from ghv_ros.sim.runner import run as sim_run

FIELDS = ("airspeed", "phi", "theta", "psi", "beta", "alpha", "p", "q", "r")


@pytest.mark.lockstep
def test_lockstep_e3_graph_equals_in_process_oracle_twice_in_a_row(ros_env, tmp_path):
    """Issue 7: an E3 case (BFSC outer law, 10 deg α doublet, assumed model perturbed with seed 1)
    flown twice on the lockstep graph; each run's truth trajectory, rate and surface commands
    equal `ghv sim` of the same files bit for bit (so the two runs equal each other)."""
    short = tmp_path / "short.yaml"
    short.write_text("plant:\n  ros__parameters:\n    duration_s: 4.0\n")
    files = [str(REPO / "config/default.yaml"), str(REPO / "config/experiments/e03_bfsc_alpha10.yaml"), str(short)]
    oracle = sim_run(files)
    x = oracle.streams["truth/state"]["x"]
    runs = []
    for k in range(2):
        mcap = tmp_path / f"e3_{k}.mcap"
        argv = [sys.executable, "-P", "-m", "ghv_ros.cli.main", "launch", "--record", str(mcap)]
        for f in files:
            argv += ["--params", f]
        r = subprocess.run(argv, env=ros_env, capture_output=True, text=True, timeout=300)
        assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
        graph = load_run(str(mcap))
        truth = graph["truth/state"]
        assert len(truth) == len(x) == 401
        for i, f in enumerate(FIELDS):
            assert np.array_equal(truth[f], x[:, i]), (k, f)
        assert np.array_equal(np.asarray(graph["control/surface_command"]["deflection"]),
                              oracle.streams["control/surface_command"]["deflection"]), k
        rates = graph["control/body_rate_command"]
        assert np.array_equal(np.c_[rates["p"], rates["q"], rates["r"]],
                              oracle.streams["control/body_rate_command"]["rates"]), k
        runs.append(graph)
    # the BFSC law acted: its bounding-function diagnostics are in both recordings
    assert set(runs[0]["control/position_diagnostics"]["law"]) == {"bfsc"}
    a = np.degrees(x[:, 5])
    assert a.max() - a[0] > 5.0        # the +10 deg half of the doublet is being flown


def _fly_realtime(ros_env, tmp_path, files, rate_factor: float):
    """``ghv launch`` of ``files`` in realtime at ``rate_factor``: (mcap, first late instant or
    None, late instants in all nodes)."""
    layer = tmp_path / f"realtime_{rate_factor:g}.yaml"
    layer.write_text("/**:\n  ros__parameters:\n    graph.clock_mode: realtime\n"
                     f"plant:\n  ros__parameters:\n    duration_s: 4.0\n    rate_factor: {rate_factor}\n"
                     "    start_delay_s: 1.0\n")
    mcap = tmp_path / f"rt_{rate_factor:g}.mcap"
    # late instants on a loaded machine make the run degraded; the comparison bounds them
    argv = [sys.executable, "-P", "-m", "ghv_ros.cli.main", "launch", "--record", str(mcap), "--allow-degraded"]
    for f in files + [str(layer)]:
        argv += ["--params", f]
    r = subprocess.run(argv, env=ros_env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    firsts = [float(v) for v in re.findall(r"the first at t = ([0-9.]+) s", r.stdout)]
    late = sum(int(v) for v in re.findall(r"late instants (\d+)", r.stdout)) + sum(
        int(v) for v in re.findall(r"instants computed, (\d+) without their exact inputs", r.stdout))
    assert (late == 0) == (not firsts)
    return mcap, min(firsts, default=None), late


def test_realtime_graph_equals_oracle_until_its_first_late_instant(ros_env, tmp_path):
    """Realtime semantics (nodes/stage.py, nodes/plant.py): each instant is computed once its
    inputs of that instant have arrived, at the latest when the next instant is due (then counted
    late, the first one named). So an E3 case flown in realtime equals `ghv sim` of the same files
    bit for bit up to the first late instant any node reports; on a quiet machine that is the
    whole run. Rate factor 0.25 (a quarter of real time) leaves the 2-core test machine the
    headroom that the graph's 8 processes need at 100 Hz (about 1.5 cores at rate factor 1; at
    0.5, late instants within the first second were seen on an idle machine); when the machine is
    busy enough for a late instant within the first second, the run is flown once more at 0.1,
    and the comparison needs one second before the first late instant of that run."""
    files = [str(REPO / "config/default.yaml"), str(REPO / "config/experiments/e03_bfsc_alpha10.yaml")]
    oracle = sim_run(files + [str(duration_layer(tmp_path, 4.0))])
    tried = []
    for rate_factor in (0.25, 0.1):
        mcap, first_late, late = _fly_realtime(ros_env, tmp_path, files, rate_factor)
        t_end = 4.0 if first_late is None else first_late
        tried.append(f"rate factor {rate_factor:g}: {late} late instants, the first at {t_end:.2f} s")
        if t_end >= 1.0:
            break
    print(f"realtime E3: {'; '.join(tried)}")
    assert t_end >= 1.0, f"a late instant within the first second ({'; '.join(tried)}): the machine is too loaded to show anything"
    graph = load_run(str(mcap))
    truth = graph["truth/state"]
    x = oracle.streams["truth/state"]["x"]
    n_in_time = int(round(t_end * 100)) + 1  # truth stamped up to t_end: commands before it only
    # truth/state is best effort in realtime: compare every recorded sample of the span
    k, first = np.unique(np.round(np.asarray(truth.t) * 100).astype(int), return_index=True)
    sel = k < n_in_time
    assert sel.sum() >= 0.95 * n_in_time
    for i, f in enumerate(FIELDS):
        assert np.array_equal(np.asarray(truth[f])[first][sel], x[k[sel], i]), f
    cmd = graph["control/surface_command"]
    kc = np.round(np.asarray(cmd.t) * 100).astype(int)
    selc = kc < n_in_time - 1
    assert np.array_equal(kc[selc], np.arange(n_in_time - 1))  # reliable: every command recorded
    assert np.array_equal(np.asarray(cmd["deflection"])[selc],
                          oracle.streams["control/surface_command"]["deflection"][: n_in_time - 1])
