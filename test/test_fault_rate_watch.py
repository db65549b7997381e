"""Rate and latency watch (issue 10) on the real realtime graph: half of a stream lost at its
consumer is reported (log line naming the input with achieved vs set rate, episode counts in the
end-of-run line and in the NDI node's diagnostics); a clean realtime run reports nothing.

The thresholds are looser than the defaults (drop run: ``watch.min_rate_fraction`` 0.7,
``watch.max_latency_s`` 0.2 s; clean run: 0.1 and 1 s) so that a loaded machine (other test
sessions on the 2 cores) does not produce genuine but unwanted episodes; the test asserts
episodes only on the streams that lose half their samples. Each run is 5 s simulated at rate
factor 0.25: on a busy machine the graph cannot keep every stream at its set rate at factor 1,
and at 0.5 a stream was once seen at 20 Hz instead of 50 for a stretch."""

from __future__ import annotations

import re
import subprocess

import numpy as np

from conftest import REPO, launch_argv
from ghv_ros.analysis.load import load_run

WATCH = ("    graph.clock_mode: realtime\n    watch.window_s: 1.0\n    watch.min_rate_fraction: 0.7\n"
         "    watch.max_latency_s: 0.2\n")
PLANT = "plant:\n  ros__parameters:\n    duration_s: 5.0\n    rate_factor: 0.25\n    start_delay_s: 2.0\n"
NODES = ("plant", "sensors", "estimator", "position_ndi", "velocity_ndi", "unstart_monitor")


def _run(tmp_path, extra: str, name: str, watch: str = WATCH):
    params = tmp_path / f"{name}.yaml"
    params.write_text("/**:\n  ros__parameters:\n" + watch + PLANT + extra)
    mcap = tmp_path / f"{name}.mcap"
    # a slowed input makes late instants: the run is degraded on purpose
    proc = subprocess.run(launch_argv([REPO / "config/default.yaml", params], mcap, ["--allow-degraded"]), env=_run.env,
                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout[-4000:]
    return proc.stdout, load_run(str(mcap))


def _episodes(out: str) -> dict[str, tuple[int, int]]:
    """node -> (rate episodes, latency episodes) from the end-of-run lines."""
    found = {}
    for node in NODES:
        m = re.search(rf"\[{node}\] .*(?:instants computed|stopped at).*rate episodes (\d+), latency episodes (\d+)",
                      out)
        assert m, f"no end-of-run line with episodes for {node}:\n{out[-3000:]}"
        found[node] = (int(m.group(1)), int(m.group(2)))
    return found


def test_half_of_a_stream_lost_is_reported_by_its_consumer(ros_env, tmp_path):
    _run.env = ros_env
    # The unstart monitor loses half of truth/state, the position NDI half of its reference
    # (hold_input: the doublet's previous sample is used; the loop itself is not the point).
    extra = ("unstart_monitor:\n  ros__parameters:\n    fault.drop_topics: [truth/state]\n"
             "    fault.drop_fraction: 0.5\n    fault.drop_seed: 3\n"
             "position_ndi:\n  ros__parameters:\n    fault.drop_topics: [reference/command]\n"
             "    fault.drop_fraction: 0.5\n    fault.drop_seed: 3\n    lost_sample_policy: hold_input\n")
    out, run = _run(tmp_path, extra, "drop")
    for node, topic in (("unstart_monitor", "truth/state"), ("position_ndi", "reference/command")):
        m = re.search(rf"\[{node}\]: input {re.escape(topic)} SLOW at t = ([\d.]+) s: achieved ([\d.]+) Hz of its set "
                      r"100 Hz", out)
        assert m, f"{node} did not report {topic} slow:\n{out[-4000:]}"
        # judged once a full 1 s window has passed since the first sample; 50 % loss is 50 Hz
        assert 1.0 <= float(m.group(1)) < 3.0 and 30.0 < float(m.group(2)) < 70.0, m.group(0)
    assert out.count("reported only (the stale timeout triggers the hold)") >= 2
    episodes = _episodes(out)
    assert episodes["unstart_monitor"][0] >= 1 and episodes["position_ndi"][0] >= 1, episodes
    assert re.search(r"\[unstart_monitor\] rate/latency watch: truth/state: rate episodes [1-9]", out), out[-3000:]

    diag = run["control/position_diagnostics"]
    topics = diag["input_topics"][-1]
    k = topics.index("reference/command")
    rates = np.asarray([r[k] for r in diag["input_rate_hz"]], dtype=float)
    late = rates[diag.t > 3.0]
    assert np.all((30.0 < late) & (late < 70.0)), late
    assert all(s == ["reference/command"] for s, t in zip(diag["slow_inputs"], diag.t) if t > 3.0)
    assert diag["rate_episodes"][-1] >= 1
    # the estimate is not dropped at the position NDI: full rate there, not slow
    e = topics.index("estimate/state")
    est_rates = np.asarray([r[e] for r in diag["input_rate_hz"]], dtype=float)[diag.t > 3.0]
    assert np.all(est_rates > 70.0), est_rates
    # the velocity NDI's diagnostics carry the watch of its own inputs (no verdict on its
    # episodes: on a loaded machine its inputs may genuinely be slow for a while)
    vdiag = run["control/velocity_diagnostics"]
    assert len(vdiag["input_rate_hz"][-1]) == len(vdiag["input_topics"][-1]) == 2
    assert np.all(np.isnan(np.asarray(vdiag["input_rate_hz"][0], dtype=float)))  # no full window at t = 0


def test_a_clean_realtime_run_reports_no_rate_or_latency_episode(ros_env, tmp_path):
    _run.env = ros_env
    # Loosest thresholds: at load average 17 a clean run here genuinely dipped to 32 Hz and
    # 0.35 s for a while (benchmarks/realtime_timing.py); what this checks is that the mechanism
    # raises nothing of its own (start-up hold, re-announced t = 0, duplicates).
    loose = ("    graph.clock_mode: realtime\n    watch.window_s: 2.0\n    watch.min_rate_fraction: 0.1\n"
             "    watch.max_latency_s: 1.0\n")
    out, run = _run(tmp_path, "", "clean", loose)
    assert _episodes(out) == {n: (0, 0) for n in NODES}, _episodes(out)
    assert "SLOW" not in out and "LATE" not in out
    for node in NODES:  # every stage measured its timer (realtime only)
        assert re.search(rf"\[{node}\] timer: wall interval p50 [\d.]+ ms, jitter p50 [\d.]+ ms p99 [\d.]+ ms", out), node
    diag = run["control/velocity_diagnostics"]
    rates = np.asarray(diag["input_rate_hz"][-1], dtype=float)
    assert np.all((10.0 < rates) & (rates < 130.0)), rates
    assert diag["rate_episodes"][-1] == 0 and diag["latency_episodes"][-1] == 0
