"""Run-time gain tuning through the ROS 2 parameter services (issue 7).

The components' ``set_gains`` (ROS-free): which gains may change, from which sample they act, and
that a refused change leaves everything as it was. Then the real graph: a lockstep E1 whose
velocity-level Kv and position-level Kp are changed mid-run by a test-side parameter client,
with invalid requests refused with their reasons; the change is effective from the instant the
node logs, and the whole run equals ``ghv sim`` with the same change at that instant, bit for bit.
"""

from __future__ import annotations

import contextlib
import re
import subprocess

import numpy as np
import pytest

from conftest import REPO, ClockProbe, duration_layer, launch_argv
from ghv_ros.analysis.load import load_run
from ghv_ros.stages.assumed_model import controller_assumed_model
from ghv_ros.stages.position_ndi import PositionNdiComponent, PositionNdiConfig
from ghv_ros.stages.velocity_ndi import VelocityNdiComponent, VelocityNdiConfig
from ghv_ros.sim.runner import run as sim_run

NOT_TUNABLE = "not tunable in flight: restart the node with the new value"


# -- components (ROS-free) -----------------------------------------------------------------------
@pytest.fixture(scope="module")
def model():
    trim, assumed = controller_assumed_model(6.0, 80_000.0, 1, 0.2)
    x = np.zeros(12)
    x[:9] = trim.x[:9]
    x[11] = trim.x[11]
    return trim, assumed, x


def _velocity_pair(model):
    trim, assumed, _ = model
    cfg = VelocityNdiConfig(vt_cmd_fps=float(trim.x[0]), throttle_trim=float(trim.u[4]))
    return VelocityNdiComponent(cfg, assumed), VelocityNdiComponent(cfg, assumed)


def _run_velocity(comps, x, n, k0=0):
    out = []
    for k in range(k0, k0 + n):
        rates = [0.0, 0.02 * np.sin(0.3 * k), 0.0]   # a moving rate command: the error is not 0
        out.append([c.step(0.01 * k, x, rates).surfaces_rad.copy() for c in comps])
    return out


def test_velocity_gains_act_from_the_next_sample_and_refusals_change_nothing(model):
    x = model[2]
    a, b = _velocity_pair(model)
    for ua, ub in _run_velocity((a, b), x, 20):
        assert np.array_equal(ua, ub)
    cfg = b.config
    # refused: not tunable, out of range, not finite, wrong shape -- and nothing changed
    for bad, why in (({"lambda0": 1.0}, NOT_TUNABLE), ({"surface_limit_deg": 20.0}, NOT_TUNABLE),
                     ({"kv_diag": [-1.0, 7.5, 7.5]}, "must be 3 finite numbers > 0"),
                     ({"kv_diag": [7.5, 7.5]}, "must be 3 finite numbers > 0"),
                     ({"ref_pole": float("nan")}, "must be finite"),
                     ({"gamma_lambda": 0.0}, "must be finite and > 0")):
        with pytest.raises(ValueError, match=re.escape(why)):
            b.set_gains(**bad)
        assert b.config is cfg
    # Kv: the very next command differs
    b.set_gains(kv_diag=[9.0, 9.0, 9.0])
    assert b.config.kv_diag == (9.0, 9.0, 9.0)
    (ua, ub), = _run_velocity((a, b), x, 1, 20)
    assert not np.array_equal(ua, ub)
    # an adaptation gain: that sample's command is the same, the next one differs
    c, d = _velocity_pair(model)
    _run_velocity((c, d), x, 20)
    d.set_gains(gamma_w_blocks=[1e-4, 1e-2])
    (uc, ud), (uc2, ud2) = _run_velocity((c, d), x, 2, 20)
    assert np.array_equal(uc, ud) and not np.array_equal(uc2, ud2)


def test_position_gains_per_law(model):
    trim, assumed, x = model
    pos = [PositionNdiComponent(PositionNdiConfig(law="tracking"), assumed) for _ in range(2)]
    ref = [float(trim.x[5]) + 0.02, 0.0]
    for k in range(10):
        o = [p.step(0.01 * k, x, ref).body_rate_cmd for p in pos]
        assert np.array_equal(*o)
    assert pos[1].tunable_gains == ("k_diag", "gamma_w")
    for bad, why in (({"k2_diag": [2.0, 2.0]}, NOT_TUNABLE), ({"law": "smsc"}, NOT_TUNABLE),
                     ({"constraints_deg": [10.0, -4.0, 0.5, 4.0, -4.0, 0.5]}, NOT_TUNABLE),
                     ({"k_diag": [0.0, 4.0]}, "must be > 0"), ({"gamma_w": -1.0}, "must be finite and > 0")):
        with pytest.raises(ValueError, match=re.escape(why)):
            pos[1].set_gains(**bad)
    pos[1].set_gains(k_diag=[2.0, 4.0])
    o = [p.step(0.1, x, ref).body_rate_cmd for p in pos]
    assert not np.array_equal(*o)
    smsc = PositionNdiComponent(PositionNdiConfig(law="smsc"), assumed)
    assert "k2_diag" in smsc.tunable_gains
    smsc.step(0.0, x, ref)
    smsc.set_gains(k_diag=[2.0, 3.0], k2_diag=[3.0, 5.0])
    assert np.array_equal(np.diag(smsc.law.K1), [2.0, 3.0]) and np.array_equal(np.diag(smsc.law.K2), [3.0, 5.0])


# -- the graph -------------------------------------------------------------------------------------
@contextlib.contextmanager
def _tuned_graph(ros_env, files, mcap, log_path, nodes):
    """Launch the graph of ``files`` (recorded to ``mcap``, output to ``log_path``) and yield
    (executor, {node: AsyncParameterClient}, ClockProbe, launcher process) of a test-side rclpy
    node whose parameter clients have found their services; on leaving, the launcher must have
    exited 0 (it is killed if it still runs)."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter_client import AsyncParameterClient

    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    try:
        with ClockProbe() as clock, open(log_path, "w") as log:
            proc = subprocess.Popen(launch_argv(files[1:], mcap, ["--allow-degraded"]), env=ros_env, stdout=log,
                                    stderr=subprocess.STDOUT, text=True)
            try:
                node = rclpy.create_node("tuner", context=ctx)
                ex = SingleThreadedExecutor(context=ctx)
                ex.add_node(node)
                clients = {n: AsyncParameterClient(node, n) for n in nodes}
                assert all(c.wait_for_services(timeout_sec=300.0) for c in clients.values())
                yield ex, clients, clock, proc
                assert proc.wait(timeout=400) == 0, log_path.read_text()[-4000:]
            finally:
                if proc.poll() is None:
                    proc.kill()
                    proc.wait()
    finally:
        rclpy.shutdown(context=ctx)


def _set(executor, client, params, timeout=60.0):
    future = client.set_parameters(params)
    executor.spin_until_future_complete(future, timeout_sec=timeout)
    assert future.done(), "no answer from the parameter service"
    return future.result().results[0]


def _effective_t(log: str, node: str, name: str) -> float:
    found = re.findall(rf"\[{node}\] tuned {name} = .* effective from t = ([0-9.]+) s", log)
    assert len(found) == 1, f"expected one 'tuned {name}' line of {node}:\n{log[-4000:]}"
    return float(found[0])


@pytest.mark.lockstep
def test_gain_changed_mid_run_takes_effect_at_the_logged_instant(ros_env, tmp_path):
    from rclpy.parameter import Parameter

    short = tmp_path / "short.yaml"
    short.write_text("plant:\n  ros__parameters:\n    duration_s: 4.0\n")
    files = [REPO / "config/default.yaml", REPO / "config/experiments/e01_tracking.yaml", short]
    mcap, log_path = tmp_path / "tuned.mcap", tmp_path / "launch.log"
    kv_new, kp_new = [9.0, 9.0, 9.0], [1.5, 4.0]
    with _tuned_graph(ros_env, files, mcap, log_path, ("velocity_ndi", "position_ndi")) as (ex, clients, clock, proc):
        vel, pos = clients["velocity_ndi"], clients["position_ndi"]
        clock.wait_until(0.5, timeout=400.0, proc=proc)
        # refused, each with its reason (and, below, without any effect on the run)
        r = _set(ex, vel, [Parameter("kv_diag", value=[-1.0, 7.5, 7.5])])
        assert not r.successful
        assert "'kv_diag' of node 'velocity_ndi'" in r.reason and "must be 3 finite numbers > 0" in r.reason
        # not tunable by any law: declared read-only, refused by rclpy itself
        r = _set(ex, vel, [Parameter("lambda0", value=1.0)])
        assert not r.successful and "read-only parameter: lambda0" in r.reason, r.reason
        # tunable by another law (SMSC's K2), not by this node's tracking law
        r = _set(ex, pos, [Parameter("k2_diag", value=[2.0, 2.0])])
        assert not r.successful and "'k2_diag' of node 'position_ndi' is " + NOT_TUNABLE in r.reason
        assert "in-flight-tunable: k_diag, gamma_w" in r.reason, r.reason
        r = _set(ex, vel, [Parameter("ref_pole", value="fast")])
        assert not r.successful and "Wrong parameter type" in r.reason
        r = _set(ex, pos, [Parameter("gamma_w", value=0.0)])
        assert not r.successful and "'gamma_w' of node 'position_ndi'" in r.reason
        assert "must be finite and > 0" in r.reason
        r = _set(ex, pos, [Parameter("law", value="bfsc")])
        assert not r.successful and "read-only parameter: law" in r.reason, r.reason
        # accepted: Kv at t >= 1 s, Kp at t >= 2 s
        clock.wait_until(1.0, timeout=400.0, proc=proc)
        r = _set(ex, vel, [Parameter("kv_diag", value=kv_new)])
        assert r.successful, r.reason
        clock.wait_until(2.0, timeout=400.0, proc=proc)
        r = _set(ex, pos, [Parameter("k_diag", value=kp_new)])
        assert r.successful, r.reason
        future = vel.get_parameters(["kv_diag"])
        ex.spin_until_future_complete(future, timeout_sec=60.0)
        assert list(future.result().values[0].double_array_value) == kv_new
    out = log_path.read_text()
    t_v = _effective_t(out, "velocity_ndi", "kv_diag")
    t_p = _effective_t(out, "position_ndi", "k_diag")
    assert "tuned kv_diag = [9.0, 9.0, 9.0] (was [7.5, 7.5, 7.5])" in out
    # the change was accepted after /clock reached 1 s (2 s): the node had computed 0.99 s at
    # least (the plant needs it to pass 1 s), so the first instant after it is >= 1 s
    assert 1.0 <= t_v < 4.0 and 2.0 <= t_p < 4.0, (t_v, t_p)

    graph = load_run(str(mcap))
    files = [str(f) for f in files]
    base = sim_run(files)                                                     # no change
    only_v = sim_run(files, tuning=[(t_v, "velocity_ndi", {"kv_diag": kv_new})])
    both = sim_run(files, tuning=[(t_v, "velocity_ndi", {"kv_diag": kv_new}),
                                  (t_p, "position_ndi", {"k_diag": kp_new})])
    cmd = graph["control/surface_command"]
    t = cmd.t
    u = np.asarray(cmd["deflection"])
    assert len(t) == 401 and np.allclose(t, base.streams["control/surface_command"]["t"], rtol=0, atol=1e-9)
    # Kv acts on the surface command of t_v itself: identical before, different at t_v
    k_v = int(np.flatnonzero(np.isclose(t, t_v, rtol=0, atol=1e-9))[0])
    u_base = base.streams["control/surface_command"]["deflection"]
    differs = np.flatnonzero(np.any(u != u_base, axis=1))
    assert differs[0] == k_v, (t[differs[0]], t_v)
    # Kp acts on the body-rate command of t_p (and so on the surface command of t_p)
    rates = np.c_[graph["control/body_rate_command"]["p"], graph["control/body_rate_command"]["q"],
                  graph["control/body_rate_command"]["r"]]
    k_p = int(np.flatnonzero(np.isclose(t, t_p, rtol=0, atol=1e-9))[0])
    differs = np.flatnonzero(np.any(rates != only_v.streams["control/body_rate_command"]["rates"], axis=1))
    assert differs[0] == k_p, (t[differs[0]], t_p)
    differs = np.flatnonzero(np.any(u != only_v.streams["control/surface_command"]["deflection"], axis=1))
    assert differs[0] == k_p, (t[differs[0]], t_p)
    # and the whole run is the in-process loop with the same two changes at the same instants
    assert np.array_equal(u, both.streams["control/surface_command"]["deflection"])
    assert np.array_equal(rates, both.streams["control/body_rate_command"]["rates"])
    truth = graph["truth/state"]
    assert np.array_equal(truth["alpha"], both.streams["truth/state"]["x"][:, 5])
    # the recording holds both changes, and `ghv sim --tuning-from` repeats the tuned run
    from ghv_ros.analysis.load import parameter_changes

    assert parameter_changes(str(mcap)) == [(t_v, "velocity_ndi", {"kv_diag": kv_new}),
                                            (t_p, "position_ndi", {"k_diag": kp_new})]
    npz = tmp_path / "repeat.npz"
    r = subprocess.run(["ghv", "sim", *files[1:], "--tuning-from", str(mcap), "--save", str(npz)],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "2 parameter change(s)" in r.stdout
    repeat = np.load(npz)
    assert np.array_equal(u, repeat["control/surface_command/deflection"])
    assert np.array_equal(rates, repeat["control/body_rate_command/rates"])


def test_gain_changed_mid_run_in_realtime_takes_effect_at_the_logged_instant(ros_env, tmp_path):
    """The same in realtime (rate factor 0.25: headroom on 2 cores for the graph and this test's
    clients): Kv set after 1 s of simulated time is installed at the instant the node logs, and
    the run equals `ghv sim` with that change at that instant, bit for bit, up to the first late
    instant any node reports (realtime computes every in-time instant as lockstep does;
    nodes/stage.py)."""
    from rclpy.parameter import Parameter

    layer = tmp_path / "realtime.yaml"
    layer.write_text("/**:\n  ros__parameters:\n    graph.clock_mode: realtime\n"
                     "plant:\n  ros__parameters:\n    duration_s: 3.0\n    rate_factor: 0.25\n    start_delay_s: 1.0\n")
    files = [REPO / "config/default.yaml", REPO / "config/experiments/e01_tracking.yaml", layer]
    mcap, log_path = tmp_path / "tuned_rt.mcap", tmp_path / "launch.log"
    kv_new = [9.0, 9.0, 9.0]
    with _tuned_graph(ros_env, files, mcap, log_path, ("velocity_ndi",)) as (ex, clients, clock, proc):
        vel = clients["velocity_ndi"]
        r = _set(ex, vel, [Parameter("kv_diag", value=[0.0, 7.5, 7.5])])
        assert not r.successful and "must be 3 finite numbers > 0" in r.reason
        clock.wait_until(1.0, timeout=400.0, proc=proc)
        r = _set(ex, vel, [Parameter("kv_diag", value=kv_new)])
        assert r.successful, r.reason
    out = log_path.read_text()
    t_v = _effective_t(out, "velocity_ndi", "kv_diag")
    assert 1.0 <= t_v < 3.0, t_v
    firsts = [float(v) for v in re.findall(r"the first at t = ([0-9.]+) s", out)]
    t_end = min(firsts, default=3.0)
    print(f"realtime tuning: Kv effective from t = {t_v:.2f} s; compared up to t = {t_end:.2f} s")
    assert t_end > t_v + 0.2, "a late instant before the change was seen: the machine is too loaded"
    files = [str(f) for f in files[:2]] + [str(duration_layer(tmp_path, 3.0))]
    tuned = sim_run(files, tuning=[(t_v, "velocity_ndi", {"kv_diag": kv_new})])
    base = sim_run(files)
    cmd = load_run(str(mcap))["control/surface_command"]
    k = np.round(np.asarray(cmd.t) * 100).astype(int)
    sel = k < round(t_end * 100)
    assert np.array_equal(k[sel], np.arange(sel.sum()))      # reliable: every command recorded
    u = np.asarray(cmd["deflection"])[sel]
    assert np.array_equal(u, tuned.streams["control/surface_command"]["deflection"][: sel.sum()])
    k_v = round(t_v * 100)
    u_base = base.streams["control/surface_command"]["deflection"][: sel.sum()]
    assert np.flatnonzero(np.any(u != u_base, axis=1))[0] == k_v      # the change acts at t_v
