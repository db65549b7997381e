"""The node graph: plant, sensors, estimator (truth), unstart monitor, reference, both NDI levels and
the recorder in separate processes on simulated time, recorded to MCAP and read back."""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from conftest import REPO
from ghv_ros.sim.runner import run as sim_run


def read_run(path):
    out: dict[str, list] = {}
    with open(path, "rb") as f:
        for _s, channel, message, msg in make_reader(f, decoder_factories=[DecoderFactory()]).iter_decoded_messages():
            out.setdefault(channel.topic, []).append((message.log_time, msg))
    return out


def launch(ros_env, tmp_path, name, overrides: str):
    run = tmp_path / f"{name}.mcap"
    extra = tmp_path / f"{name}.yaml"
    extra.write_text(overrides)
    result = subprocess.run(
        # --allow-degraded: the realtime run's late instants on a loaded machine are not its subject
        [sys.executable, "-P", "-m", "ghv_ros.cli.main", "launch", "--wall-limit", "180", "--allow-degraded",
         "--params", str(REPO / "config" / "default.yaml"), "--params", str(extra), "--record", str(run)],
        env=ros_env, capture_output=True, text=True, timeout=240)
    assert result.returncode == 0, result.stdout + result.stderr
    return read_run(run), result


def stamps(msgs):
    return np.array([m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec for _, m in msgs])


@pytest.mark.lockstep
def test_lockstep_run_is_complete_consistent_and_deterministic(ros_env, tmp_path):
    overrides = "plant:\n  ros__parameters:\n    duration_s: 3.0\n"
    topics, result = launch(ros_env, tmp_path, "a", overrides)
    assert "[ghv] verdict: COMPLETE" in result.stdout
    # Lockstep: every stage computed every instant, nothing lost on the way to the recorder.
    for t in ("/truth/state", "/truth/actuators", "/sensors/measurement", "/estimate/state",
              "/inlet/status", "/reference/command", "/control/body_rate_command", "/control/surface_command"):
        assert len(topics.get(t, [])) == 301, (t, len(topics.get(t, [])), result.stdout)
    # /clock: every instant once, plus any re-announcement of an instant the plant waited at.
    assert len({m.clock.sec * 10**9 + m.clock.nanosec for _, m in topics["/clock"]}) == 301
    t = stamps(topics["/truth/state"])
    assert np.allclose(np.diff(t), 0.01, atol=1e-9) and t[-1] == 3.0
    assert np.array_equal(stamps(topics["/sensors/measurement"]), t), "same-instant sampling"

    truth = [m for _, m in topics["/truth/state"]]
    # The base graph (no experiment file) holds the trim command through the NDI loops: level
    # flight at Mach 6, 80,000 ft (the assumed model is perturbed, so it settles near trim).
    mach = np.array([m.mach for m in truth])
    h = np.array([m.altitude for m in truth])
    assert np.max(np.abs(mach - 6.0)) < 0.02 and np.max(np.abs(h - 80_000.0)) < 200.0, (mach[-1], h[-1])
    # The perturbed assumed model is not left/right symmetric (its Cl0, Cn0, CY0 are perturbed), so
    # the loop holds beta near zero rather than exactly at zero.
    beta_deg = np.degrees([m.beta for m in truth])
    assert np.max(np.abs(beta_deg)) < 0.2, np.max(np.abs(beta_deg))
    # Measurements: the truth of the same instant plus seeded noise of the configured size.
    dv = np.array([mm.airspeed - mt.airspeed for (_, mm), mt in zip(topics["/sensors/measurement"], truth)])
    assert 5.5 < float(np.std(dv)) < 8.7  # sigma = 7.07 ft/s, 301 samples
    assert all(math.isnan(mm.alpha) for _, mm in topics["/sensors/measurement"]), "alpha is not measured"
    assert not any(m.unstarted for _, m in topics["/inlet/status"])
    assert all(e.estimator == "truth" for _, e in topics["/estimate/state"])
    # Log times are simulated time (the recorder runs with use_sim_time).
    assert topics["/truth/state"][-1][0] <= 3.0e9

    # Same parameters and seed: the same numbers, message for message.
    again, _ = launch(ros_env, tmp_path, "b", overrides)
    for topic in ("/truth/state", "/sensors/measurement"):
        a = [(m.header.stamp.nanosec, m.airspeed, m.theta) for _, m in topics[topic]]
        b = [(m.header.stamp.nanosec, m.airspeed, m.theta) for _, m in again[topic]]
        assert a == b, topic
    # The noise is the seeded sensor model's: `ghv sim` of the same files draws the same samples,
    # and another seed other ones (in process: a third graph run would show nothing more).
    base = [str(REPO / "config" / "default.yaml"), str(tmp_path / "a.yaml")]
    graph_vt = np.array([m.airspeed for _, m in topics["/sensors/measurement"]])
    assert np.array_equal(sim_run(base).streams["sensors/measurement"]["airspeed"], graph_vt)
    other = tmp_path / "seed2.yaml"
    other.write_text("sensors:\n  ros__parameters:\n    seed: 2\n")
    other_vt = sim_run(base + [str(other)]).streams["sensors/measurement"]["airspeed"]
    assert other_vt.shape == graph_vt.shape and not np.array_equal(other_vt, graph_vt)


def test_realtime_run_paces_simulated_time(ros_env, tmp_path):
    overrides = ("/**:\n  ros__parameters:\n    graph.clock_mode: realtime\n"
                 "plant:\n  ros__parameters:\n    duration_s: 3.0\n    rate_factor: 2.0\n")
    topics, result = launch(ros_env, tmp_path, "rt", overrides)
    assert "(realtime)" in result.stdout
    truth = topics["/truth/state"]
    assert len(truth) > 250  # best-effort stream: allow a few drops
    log_t = np.array([lt for lt, _ in truth]) * 1e-9
    assert log_t[-1] <= 3.0 + 1e-9
