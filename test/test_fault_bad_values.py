"""Bad values (issue 10): a real extra publisher process injects NaN, infinite and out-of-range
messages into every input of a running lockstep E1 graph. The run completes; every stage rejects
and counts them (end-of-run lines, diagnostics); nothing reaches a law: the graph's numbers stay
those of the in-process oracle, bit for bit."""

from __future__ import annotations

import re
import subprocess
import sys
import textwrap

import numpy as np

from conftest import REPO, launch_argv
from ghv_ros.recording import verdict
from ghv_ros.analysis.load import load_run
from ghv_ros.sim.runner import run as sim_run

INJECTOR = textwrap.dedent('''
    """Publishes invalid messages on the graph's topics until killed (lockstep QoS)."""
    import math, sys, time
    import rclpy
    from rclpy.time import Time
    from ghv_msgs.msg import (BodyRateCommand, InletStatus, ReferenceCommand, StateEstimate,
                              SurfaceCommand, VehicleState)
    from ghv_ros.nodes.executable import qos_for

    rclpy.init()
    node = rclpy.create_node("bad_value_injector")
    pubs = {t: node.create_publisher(c, t, qos_for(t, "lockstep")) for t, c in (
        ("estimate/state", StateEstimate), ("truth/state", VehicleState),
        ("reference/command", ReferenceCommand), ("control/body_rate_command", BodyRateCommand),
        ("inlet/status", InletStatus), ("control/surface_command", SurfaceCommand))}
    nan, inf = math.nan, math.inf

    def estimate(k):
        m = StateEstimate(airspeed=5900.0, alpha=0.03, theta=0.03, altitude=80000.0)
        field, value = [("alpha", nan), ("q", inf), ("airspeed", -5.0), ("alpha", 2.0), ("altitude", nan)][k % 5]
        setattr(m, field, value)
        return m

    def truth(k):
        m = VehicleState(vehicle="ghv6dof", airspeed=5900.0, altitude=80000.0, mach=6.0, throttle=0.36,
                         dynamic_pressure=1474.0, engine_power=nan)
        setattr(m, *[("airspeed", nan), ("beta", -inf), ("mach", nan)][k % 3])
        return m

    def ref(k):
        m = ReferenceCommand(command_type=0, alpha=0.03, beta=0.0, phi=nan, theta=nan, psi=nan, p=nan, q=nan,
                             r=nan, airspeed=nan)
        # NaN, inf, beyond 90 deg, the wrong command type
        kind = k % 4
        if kind == 0: m.alpha = nan
        elif kind == 1: m.beta = inf
        elif kind == 2: m.alpha = math.radians(120.0)
        else: m.command_type = 2
        return m

    makers = {"estimate/state": estimate, "truth/state": truth, "reference/command": ref,
              "control/body_rate_command": lambda k: BodyRateCommand(p=0.0, q=nan if k % 2 else inf, r=0.0),
              "inlet/status": lambda k: InletStatus(mach=nan, outer_level=0.1, inner_level=0.5),
              "control/surface_command": lambda k: SurfaceCommand(
                  names=[], deflection=[0.0, nan, 0.0, 0.0] if k % 2 else [2.0, 0.0, 0.0, 0.0], throttle=0.3)}
    from rosgraph_msgs.msg import Clock
    from rclpy.qos import QoSProfile, QoSReliabilityPolicy
    now = [0]
    node.create_subscription(Clock, "/clock", lambda c: now.__setitem__(0, c.clock.sec * 10**9 + c.clock.nanosec),
                             QoSProfile(depth=10, reliability=QoSReliabilityPolicy.RELIABLE))
    k = 0
    print("injecting", flush=True)
    while True:
        rclpy.spin_once(node, timeout_sec=0.0)
        for topic, make in makers.items():
            m = make(k)
            # Stamped between the 10 ms instants near the graph's time: invalid values. They can
            # never stand in for a genuine sample (which would change the run's numbers).
            m.header.stamp = Time(nanoseconds=now[0] + 5_000_000).to_msg()
            pubs[topic].publish(m)
        # And a *valid* estimate on the grid but 50 s ahead of the graph's time.
        m = StateEstimate(airspeed=5900.0, alpha=0.03, theta=0.03, altitude=80000.0)
        m.header.stamp = Time(nanoseconds=now[0] // 10**7 * 10**7 + 50 * 10**9).to_msg()
        pubs["estimate/state"].publish(m)
        k += 1
        # 20 Hz of bad messages per topic: enough to hit every node often; a faster flood can
        # push genuine samples out of a subscription's history on a loaded machine (the limit
        # of a lockstep graph against a flooding publisher, README "Faults").
        time.sleep(0.05)
''')

FIELDS = ("airspeed", "phi", "theta", "psi", "beta", "alpha", "p", "q", "r")


def _rejected(stdout: str, node: str, topic: str) -> int:
    line = next((l for l in stdout.splitlines() if l.startswith(f"[{node}]") and "inputs:" in l), None)
    assert line is not None, f"no end-of-run line of {node} in the launcher's output:\n{stdout[-6000:]}"
    m = re.search(re.escape(topic) + r": rejected (\d+)", line)
    assert m, line
    return int(m.group(1))


def _on_grid(data, period_ns=10_000_000):
    """Indices of the genuine samples (stamps on the 10 ms grid; the injector's are between)."""
    ns = np.round(data.t * 1e9).astype(np.int64)
    return np.flatnonzero(ns % period_ns == 0)


def test_injected_nan_inf_and_out_of_range_values_are_rejected_counted_and_never_used(ros_env, tmp_path):
    script = tmp_path / "injector.py"
    script.write_text(INJECTOR)
    short = tmp_path / "short.yaml"
    short.write_text("plant:\n  ros__parameters:\n    duration_s: 6.0\n")
    files = [REPO / "config/default.yaml", REPO / "config/experiments/e01_tracking.yaml", short]
    mcap = tmp_path / "e1_bad.mcap"
    log = open(tmp_path / "injector.log", "w")
    injector = subprocess.Popen([sys.executable, str(script)], env=ros_env, stdout=log, stderr=subprocess.STDOUT)
    try:
        r = subprocess.run(launch_argv(files, mcap), env=ros_env, capture_output=True, text=True, timeout=300)
    finally:
        injector.kill()
        injector.wait()
        log.close()
    out = r.stdout + r.stderr
    # The injector is a publisher outside the run: its samples are in the recording, so the run's
    # verdict is incomplete (the recording is not of this run alone), and says why.
    assert r.returncode == verdict.EXIT_INCOMPLETE, out[-4000:]
    assert "message(s) that no node of this run published" in out, out[-4000:]
    assert "injecting" in (tmp_path / "injector.log").read_text()

    # Counted per node and input, in the end-of-run lines.
    for node, topic in (("estimator", "truth/state"), ("sensors", "truth/state"), ("unstart_monitor", "truth/state"),
                        ("position_ndi", "estimate/state"), ("position_ndi", "reference/command"),
                        ("position_ndi", "inlet/status"), ("velocity_ndi", "estimate/state"),
                        ("velocity_ndi", "control/body_rate_command"), ("plant", "control/surface_command")):
        assert _rejected(out, node, topic) > 0, (node, topic)
    assert "rejected estimate/state sample" in out and "the last output is published again (hold_output)" in out
    assert "rejected truth/state sample" in out and "the last valid sample is used (hold_input)" in out
    # What was rejected, by kind, in the end-of-run line of the position-level node.
    line = next(l for l in out.splitlines() if l.startswith("[position_ndi]") and "inputs:" in l)
    for kind in ("alpha NaN", "q inf", "airspeed out of range", "alpha out of range", "altitude NaN",
                 "stamp ahead", "beta inf", "command_type", "mach NaN"):
        assert kind in line, (kind, line)

    run = load_run(str(mcap))
    # ... and in the nodes' diagnostics and estimates (genuine samples only).
    pos = run["control/position_diagnostics"]
    i = _on_grid(pos)[-1]
    topics = list(pos["input_topics"][i])
    assert topics == ["estimate/state", "reference/command", "inlet/status"]
    assert all(n > 0 for n in pos["rejected_inputs"][i]), pos["rejected_inputs"][i]
    assert not np.any(pos["stale"])
    vel = run["control/velocity_diagnostics"]
    assert all(n > 0 for n in vel["rejected_inputs"][_on_grid(vel)[-1]])
    est = run["estimate/state"]
    genuine = [k for k in _on_grid(est) if est["estimator"][k] == "truth"]  # not the injector's future one
    assert len(genuine) == 601 and est["rejected_inputs"][genuine[-1]] > 0

    # Nothing invalid reached a law: the genuine surface commands are finite and the whole run is
    # the oracle's, bit for bit.
    oracle = sim_run([str(f) for f in files])
    cmd = run["control/surface_command"]
    j = _on_grid(cmd)
    deflection = np.asarray([cmd["deflection"][k] for k in j], dtype=float)
    assert np.all(np.isfinite(deflection))
    assert np.array_equal(deflection, oracle.streams["control/surface_command"]["deflection"])
    truth = run["truth/state"]
    k = _on_grid(truth)
    x = oracle.streams["truth/state"]["x"]
    assert len(k) == len(x) == 601
    for n, f in enumerate(FIELDS):
        assert np.array_equal(np.asarray(truth[f])[k], x[:, n]), f


def test_reference_beyond_the_command_limits_is_clipped_by_its_consumer(ros_env, tmp_path):
    """The E1 α doublet (trim + 4 deg = 5.84 deg) against a position-level node whose α command
    limit is 4 deg: every command above it is clipped (and counted), and α stops near 4 deg."""
    extra = tmp_path / "limits.yaml"
    extra.write_text("plant:\n  ros__parameters:\n    duration_s: 5.0\n"
                     "position_ndi:\n  ros__parameters:\n    reference_limits.alpha_deg: [-10.0, 4.0]\n")
    mcap = tmp_path / "e1_clip.mcap"
    r = subprocess.run(launch_argv([REPO / "config/experiments/e01_tracking.yaml", extra], mcap),
                       env=ros_env, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    run = load_run(str(mcap))
    ref = run["reference/command"]
    beyond = int(np.sum(np.degrees(ref["alpha"]) > 4.0))
    assert beyond > 300                                   # [1, 5) s of the +4 deg half, as published
    diag = run["control/position_diagnostics"]
    assert diag["clipped_references"][-1] == beyond       # each one clipped once, by the consumer
    assert f"clipped {beyond}" in r.stdout
    s = run["truth/state"]
    alpha = np.degrees(s["alpha"][(s.t > 1.0) & (s.t <= 5.0)])
    assert 3.6 < alpha.max() < 4.3, alpha.max()           # unclipped, it reaches ~5.8 deg
