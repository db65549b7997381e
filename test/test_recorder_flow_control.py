"""Lockstep flow control: simulated time stays within recorder_lag_max_s of what the recorder wrote.

``ghv launch`` runs the nodes no stage waits for (the recorder; the sensors when no stage reads
them) at a lower priority (``--background-nice``), so a busy machine serves the loop first. The
plant then keeps simulated time within ``recorder_lag_max_s`` of what the recorder has written of
every stream (``/ghv/recorder_progress``), so that a recorder held back never falls out of its
publishers' lockstep history (100 samples) and loses samples. Here the recorder is stopped
outright (SIGSTOP) for 3 s of wall time in the middle of a lockstep E1 run: simulated time must
stop within the budget, the plant must say why it waits, and after SIGCONT the run must end
normally with nothing lost.
"""

from __future__ import annotations

import os
import signal
import subprocess
import time

from mcap.reader import make_reader

from conftest import REPO, ClockProbe, child_pids, launch_argv, wait_for

LAG_MAX_S = 0.3


def test_a_stopped_recorder_holds_lockstep_time_and_loses_nothing(ros_env, tmp_path):
    layer = tmp_path / "layer.yaml"
    layer.write_text("plant:\n  ros__parameters:\n    duration_s: 4.0\n    stall_warning_s: 1.0\n"
                     f"    recorder_lag_max_s: {LAG_MAX_S}\n")
    mcap = tmp_path / "run.mcap"
    log = open(tmp_path / "launch.log", "w")
    proc = subprocess.Popen(launch_argv([REPO / "config/experiments/e01_tracking.yaml", layer], record=mcap),
                            env=ros_env, stdout=log, stderr=subprocess.STDOUT, text=True)
    try:
        with ClockProbe() as clock:
            clock.wait_until(1.0, timeout=180.0, proc=proc)
            recorder = wait_for(lambda: child_pids(proc.pid).get("recorder"), 10.0, what="the recorder's pid")
            os.kill(recorder, signal.SIGSTOP)
            t_stop = clock.t
            time.sleep(2.0)
            t_held = clock.t
            time.sleep(1.0)
            t_still = clock.t
            os.kill(recorder, signal.SIGCONT)
        assert proc.wait(timeout=180) == 0
    finally:
        if proc.poll() is None:
            proc.kill()
        log.close()
    out = (tmp_path / "launch.log").read_text()
    # Stopped within the budget (plus the recorder's progress step of 0.1 s and what it had
    # not yet taken), and not moving any more once there.
    assert t_held - t_stop <= LAG_MAX_S + 0.15, (t_stop, t_held)
    assert t_still == t_held, (t_held, t_still)
    assert "lockstep: waited" in out and "for the recorder (every stream written up to" in out, out[-3000:]
    assert "background nodes (no stage waits for them) at nice 10: sensors, recorder" in out
    assert "0 message(s) lost" in out, out[-3000:]
    with open(mcap, "rb") as f:
        counts = make_reader(f).get_summary().statistics.channel_message_counts
        channels = {c.id: c.topic for c in make_reader(open(mcap, "rb")).get_summary().channels.values()}
    by_topic = {channels[i]: n for i, n in counts.items()}
    assert by_topic["/truth/state"] == 401 and by_topic["/control/surface_command"] == 401, by_topic
