"""Stale data: in a realtime graph the estimator is frozen (SIGSTOP) for 1 s of simulated
time. Its consumers notice after ``stale_timeout_s`` of simulated time, say so in their
diagnostics, hold their last command with adaptation frozen, and resume when fresh estimates
come back; the run completes."""

from __future__ import annotations

import os
import signal
import subprocess

import numpy as np

from conftest import REPO, ClockProbe, child_pids, launch_argv
from ghv_ros.analysis.load import load_run
from ghv_ros.recording import verdict

TIMEOUT_S = 0.3


def test_frozen_estimator_makes_the_controllers_hold_their_commands_and_freeze_adaptation(ros_env, tmp_path):
    rt = tmp_path / "realtime.yaml"
    rt.write_text("/**:\n  ros__parameters:\n    graph.clock_mode: realtime\n"
                  f"    stale_timeout_s: {TIMEOUT_S}\n"
                  "plant:\n  ros__parameters:\n    duration_s: 6.0\n    rate_factor: 0.5\n    start_delay_s: 2.0\n")
    mcap = tmp_path / "stale.mcap"
    with ClockProbe() as clock:
        proc = subprocess.Popen(launch_argv([REPO / "config/default.yaml", rt], mcap), env=ros_env,
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        try:
            clock.wait_until(2.0, timeout=120.0, proc=proc)
            estimator = child_pids(proc.pid)["estimator"]
            os.kill(estimator, signal.SIGSTOP)
            t_stop = clock.t
            # 1 s of simulated time, not of wall time: a loaded machine paces the plant late.
            clock.wait_until(t_stop + 1.0, timeout=60.0, proc=proc)
            os.kill(estimator, signal.SIGCONT)
            out, _ = proc.communicate(timeout=120)
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    # Stale instants make the run degraded (exit status 4), and the verdict counts them.
    assert proc.returncode == verdict.EXIT_DEGRADED, out[-4000:]
    assert "[ghv] verdict: DEGRADED" in out and "stale_instants" in out, out[-4000:]
    run = load_run(str(mcap))
    v = verdict.from_metadata(run.metadata[verdict.METADATA_NAME])
    assert v.status == verdict.DEGRADED and v.counts["stale_instants"] > 0, v

    # The gap in the estimates' arrival (recorder receive times; on resuming, the estimator
    # publishes the instants it missed, late, so the stamps alone do not show it).
    est = run["estimate/state"]
    gap = int(np.argmax(np.diff(est.log_t)))
    t_last, t_back = est.t[gap], est.log_t[gap + 1]
    assert t_stop - 0.2 < t_last < t_stop + 0.2 and t_back - t_last > 0.6, (t_stop, t_last, t_back)

    for level, topic in (("velocity", "control/surface_command"), ("position", "control/body_rate_command")):
        diag = run[f"control/{level}_diagnostics"]
        stale = np.asarray(diag["stale"], dtype=bool)
        assert stale.any() and not stale[0] and not stale[-1], level          # noticed, then recovered
        first = int(np.argmax(stale))
        onset = diag.t[first] - t_last
        print(f"\n{level}: last estimate {t_last:.2f} s, stale from {diag.t[first]:.2f} s "
              f"({onset:.3f} s later), fresh again at {diag.t[first + int(np.argmin(stale[first:]))]:.2f} s")
        # stale once its newest estimate is older than the timeout: the first instant after it.
        # t_last is the newest estimate the recorder had before the gap; a process stopped in
        # the middle of a publication may have delivered its last samples to the recorder and
        # not yet to this consumer (its newest is then up to a few samples older), so the onset
        # may come up to 50 ms before TIMEOUT_S after t_last, never later than 50 ms after.
        assert TIMEOUT_S - 0.05 < onset <= TIMEOUT_S + 0.05, onset
        assert diag["stale_inputs"][first] == ["estimate/state"]
        # Realtime diagnostics are best effort: under load a few may not reach the recorder, so
        # the node's own counter can only be larger than what was recorded.
        assert diag["stale_instants"][-1] >= stale.sum() > 0
        # safe action: the last command is held and the adaptive weights do not move (inside
        # the recorded stale stretch, less 50 ms at its end, in case the diagnostics of its last
        # instants were among those lost)
        end = first + int(np.argmin(stale[first:]))
        t_end = diag.t[end] - 0.05
        window = (diag.t >= diag.t[first]) & (diag.t < t_end) & stale
        w = np.asarray(diag["weight_column_norms"], dtype=float)
        assert np.array_equal(w[window], np.repeat(w[first - 1:first], window.sum(), axis=0)), level
        cmd = run[topic]
        held = (cmd.t >= diag.t[first]) & (cmd.t < t_end)
        key = "deflection" if level == "velocity" else "q"
        values = np.asarray(cmd[key], dtype=float)[held]
        before = np.asarray(cmd[key], dtype=float)[cmd.t < diag.t[first]][-1]
        assert held.sum() > 50 and np.all(values == before), level
    assert "STALE" in out and "holding the last surface command, adaptation frozen" in out
