"""Realtime timing of the node graph (issue 7): rates, timer jitter, end-to-end latency, missed
control ticks, for 60 s of simulated time at rate factor 1.0.

    .venv/bin/python benchmarks/realtime_timing.py [--seconds 60] [--experiment e03_bfsc_alpha10]

Runs ``ghv launch`` of config/default.yaml + the experiment + ``graph.clock_mode: realtime``,
``rate_factor: 1.0``, ``duration_s: --seconds``, recorded, and meanwhile listens itself on the
graph's output topics with a probe node in this process (best effort subscriptions, receive time
on the host's monotonic clock, which all processes share). Afterwards it prints, per node
(its output topic):

* set rate, achieved rate in wall time (probe: distinct stamps over their arrival span) and in
  simulated time (the recording's stamps), and the deviation of the wall rate, %;
* the node's own timer jitter (|interval − median| of the wall intervals between consecutive
  timer callbacks, p50/p99/max, measured by each node: ``nodes/stage.py`` end-of-run line) and
  its missed ticks (instants computed in a later instant's callback; the plant: its lasting
  pacing lag in periods);
* the arrival jitter at the probe (|Δ arrival − median|, p50/p99), which adds DDS delivery;
* end-to-end latency, wall ms, per instant: probe arrival of ``control/surface_command`` stamped t
  minus probe arrival of ``truth/state`` stamped t (the loop's causal chain: plant → estimator →
  position NDI → velocity NDI) and minus that of ``sensors/measurement`` stamped t (in the E1-E4
  graph the measurement is recorded but not in the loop: the truth estimator reads truth/state);
  for comparison the recorder's receive times (simulated time, quantised to the 10 ms /clock);
* missed control ticks: instants of [0, T) with no surface command in the recording, the
  plant's late instants (advanced at its next tick without the command of the instant) and the
  NDI stages' (computed at their deadline without their exact inputs; nodes/stage.py);
* the recorded truth against ``ghv sim`` of the same files, sample for sample, up to the first
  late instant of any node (the realtime semantics compute each in-time instant as lockstep does).

Then a verdict line: rates within 1 %: yes/no; missed control ticks: N (the sum of the counts
above). Not a test: on a shared 2-core machine realtime figures depend on the load, so the load
average (os.getloadavg) is printed before and after.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
OUTPUTS = {"plant": "truth/state", "sensors": "sensors/measurement", "estimator": "estimate/state",
           "position_ndi": "control/body_rate_command", "velocity_ndi": "control/surface_command",
           "unstart_monitor": "inlet/status", "reference": "reference/command"}
STAGE_LATE = re.compile(r"\[(\w+)\] \d+ instants computed, (\d+) without their exact inputs"
                        r"(?:, the first at t = ([\d.]+) s)?")
#: realtime_warmup_s of the run (nodes/plant.py): those instants run unpaced, outside the rates
WARMUP_S = 0.2
TIMER = re.compile(r"\[(\w+)\] timer: wall interval p50 ([\d.]+) ms, jitter p50 ([\d.]+) ms p99 ([\d.]+) ms "
                   r"max ([\d.]+) ms \((\d+) intervals\); missed ticks (\d+)")


class Probe:
    """Receive times (monotonic ns) of the first arrival of each stamp, per topic."""

    def __init__(self, topics) -> None:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.qos import QoSDurabilityPolicy, QoSHistoryPolicy, QoSProfile, QoSReliabilityPolicy

        from ghv_ros.nodes.executable import message_class
        from ghv_ros.topics import BY_NAME

        self.arrivals: dict[str, dict[int, int]] = {t: {} for t in topics}
        self._ctx = rclpy.Context()
        rclpy.init(context=self._ctx)
        self._node = rclpy.create_node("timing_probe", context=self._ctx)
        qos = QoSProfile(depth=100, reliability=QoSReliabilityPolicy.BEST_EFFORT,
                         durability=QoSDurabilityPolicy.VOLATILE, history=QoSHistoryPolicy.KEEP_LAST)
        for t in topics:
            cls = message_class(BY_NAME[t].msg_type if t in BY_NAME else BY_NAME["/" + t].msg_type)
            self._node.create_subscription(cls, t, lambda m, t=t: self._on(t, m), qos)
        self._executor = SingleThreadedExecutor(context=self._ctx)
        self._executor.add_node(self._node)
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _on(self, topic, msg) -> None:
        now = time.monotonic_ns()
        s = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        self.arrivals[topic].setdefault(s, now)

    def _spin(self) -> None:
        try:
            while self._ctx.ok():
                self._executor.spin_once(timeout_sec=0.1)
        except Exception:  # noqa: BLE001 - context shut down under the spin
            pass

    def close(self) -> None:
        import rclpy

        rclpy.shutdown(context=self._ctx)
        self._thread.join(timeout=5.0)


def _q(x, q):
    return float(np.quantile(x, q)) if len(x) else float("nan")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=60.0, help="simulated (= wall) seconds")
    ap.add_argument("--experiment", default="e03_bfsc_alpha10")
    ap.add_argument("--out", default=None, help="folder for the recording and the launch log")
    ap.add_argument("--rt-priority", type=int, default=None, metavar="N",
                    help="pass --rt-priority N to ghv launch (SCHED_RR for the loop's nodes; root)")
    args = ap.parse_args(argv)
    out = Path(args.out or tempfile.mkdtemp(prefix="realtime_timing_"))
    out.mkdir(parents=True, exist_ok=True)
    params = out / "realtime.yaml"
    params.write_text("/**:\n  ros__parameters:\n    graph.clock_mode: realtime\n"
                      f"plant:\n  ros__parameters:\n    duration_s: {args.seconds}\n    rate_factor: 1.0\n"
                      f"    realtime_warmup_s: {WARMUP_S}\n")
    os.environ.setdefault("ROS_DOMAIN_ID", str(40 + os.getpid() % 50))
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    mcap = out / "run.mcap"
    cmd = [sys.executable, "-m", "ghv_ros.cli.main", "launch",
           "--params", str(REPO / "config/default.yaml"),
           "--params", str(REPO / "config/experiments" / f"{args.experiment}.yaml"),
           "--params", str(params), "--record", str(mcap), "--overwrite"]
    if args.rt_priority is not None:
        cmd += ["--rt-priority", str(args.rt_priority)]
    load0 = os.getloadavg()
    print(f"[timing] {args.experiment}, realtime, rate factor 1.0, {args.seconds:g} s simulated"
          f"{'' if args.rt_priority is None else f', SCHED_RR priority {args.rt_priority}'}; "
          f"ROS_DOMAIN_ID {os.environ['ROS_DOMAIN_ID']}; load average {load0[0]:.2f} {load0[1]:.2f} {load0[2]:.2f}; "
          f"log {out}/launch.log", flush=True)
    probe = Probe(list(OUTPUTS.values()))
    with open(out / "launch.log", "w") as log:
        status = subprocess.call(cmd, stdout=log, stderr=subprocess.STDOUT, env=dict(os.environ, PYTHONUNBUFFERED="1"))
    probe.close()
    load1 = os.getloadavg()
    text = (out / "launch.log").read_text(errors="replace")
    print(f"[timing] launcher exit status {status}; load average after {load1[0]:.2f} {load1[1]:.2f} {load1[2]:.2f}")
    if status != 0:
        print(text[-3000:])
        return 1

    from ghv_ros.analysis.load import load_run
    from ghv_ros.analysis.metrics import timing

    run = load_run(str(mcap))
    timers = {m.group(1): m.groups()[1:] for m in TIMER.finditer(text)}
    print("\n| node | output | set Hz | achieved Hz (wall) | dev % | achieved Hz (sim) | timer jitter p50 / p99 / max ms "
          "| missed ticks | probe arrival jitter p50 / p99 ms |")
    print("|---|---|---|---|---|---|---|---|---|")
    worst = 0.0
    for node, topic in OUTPUTS.items():
        arr = probe.arrivals[topic]
        # paced instants only: the warm-up runs unpaced (nodes/plant.py)
        stamps = np.array(sorted(s for s in arr if s >= WARMUP_S * 1e9), dtype=np.int64)
        if len(stamps) < 3 or not run.has(topic):
            print(f"| {node} | {topic} | — | no data | | | | | |")
            worst = float("inf")
            continue
        wall = np.array([arr[s] for s in stamps], dtype=np.int64)
        order = np.argsort(wall)
        wall_sorted = wall[order]
        n_distinct = len(stamps)
        rate_wall = (n_distinct - 1) / ((wall_sorted[-1] - wall_sorted[0]) * 1e-9)
        set_hz = 100.0
        dev = 100.0 * (rate_wall - set_hz) / set_hz
        worst = max(worst, abs(dev))
        sim = timing(np.unique(run[topic].t[run[topic].t > 0]), 0.01)
        d = np.diff(wall_sorted) * 1e-6
        aj = np.abs(d - np.median(d))
        tm = timers.get(node)
        tj = f"{tm[1]} / {tm[2]} / {tm[3]}" if tm else "—"
        missed = tm[5] if tm else "—"
        print(f"| {node} | {topic} | {set_hz:g} | {rate_wall:.2f} | {dev:+.2f} | {sim.get('rate_hz', float('nan')):.2f} "
              f"| {tj} | {missed} | {_q(aj, 0.5):.3f} / {_q(aj, 0.99):.3f} |")

    def e2e(src):
        a, b = probe.arrivals[src], probe.arrivals["control/surface_command"]
        common = [s for s in b if s in a and s > 0]
        return np.array([(b[s] - a[s]) * 1e-6 for s in common])

    print("\nend-to-end latency, wall ms (probe arrival of control/surface_command stamped t minus arrival of the "
          "source stamped t):")
    for src in ("truth/state", "sensors/measurement"):
        lat = e2e(src)
        print(f"  {src:20s} -> surface command: n {len(lat)}, p50 {_q(lat, 0.5):.2f}, p99 {_q(lat, 0.99):.2f}, "
              f"max {np.max(lat) if len(lat) else float('nan'):.2f}")
    cmd_t, truth_t = run["control/surface_command"], run["truth/state"]
    first_log = {}
    for s, lt in zip(truth_t.t, truth_t.log_t):
        first_log.setdefault(round(s, 3), lt)
    rec = np.array([lt - first_log[round(s, 3)] for s, lt in zip(cmd_t.t, cmd_t.log_t) if round(s, 3) in first_log])
    print(f"  recorder receive times (simulated s, 10 ms /clock quantum): truth/state -> surface command "
          f"p50 {1e3 * _q(rec, 0.5):.0f} ms, p99 {1e3 * _q(rec, 0.99):.0f} ms, max {1e3 * rec.max():.0f} ms")

    instants = np.arange(0, int(round(args.seconds * 100)))
    have = set(np.round(cmd_t.t * 100).astype(int))
    no_command = int(sum(1 for k in instants if k not in have))
    m = re.search(r"\[plant\] stopped at .*late instants (\d+)", text)
    late = int(m.group(1)) if m else -1
    pacing = re.search(r"\[plant\] pacing: the last tick ([\d.-]+) ms behind", text)
    print(f"\nmissed control ticks: {no_command} instants of [0, {args.seconds:g}) s without a surface command in the "
          f"recording; plant late instants (command not there in time) {late}; plant pacing lag at the end "
          f"{pacing.group(1) if pacing else '?'} ms")
    onsets = sum(1 for line in text.splitlines() if " SLOW at " in line or " LATE at " in line)
    print(f"rate/latency watch: {onsets} onsets logged (SLOW / LATE); per node:")
    for line in text.splitlines():
        if "rate/latency watch:" in line:
            print("  " + line.strip())
    stage_late = {m.group(1): (int(m.group(2)), m.group(3)) for m in STAGE_LATE.finditer(text)}
    first = re.search(r"\[plant\] stopped at .*late instants \d+ \(the first at t = ([\d.]+) s\)", text)
    firsts = [float(f) for _, f in stage_late.values() if f] + ([float(first.group(1))] if first else [])
    print("late instants (computed without their exact inputs, at the deadline): plant "
          f"{late}, " + ", ".join(f"{n} {k}" for n, (k, _) in sorted(stage_late.items())))
    control_late = max(late, 0) + sum(stage_late.get(n, (0, None))[0] for n in ("position_ndi", "velocity_ndi"))
    # The realtime semantics compute every in-time instant exactly as lockstep does: compare the
    # recorded truth with `ghv sim` of the same files up to the first late instant of any node.
    from ghv_ros.sim.runner import run as sim_run

    duration = out / "duration.yaml"
    duration.write_text(f"plant:\n  ros__parameters:\n    duration_s: {args.seconds}\n")
    oracle = sim_run([str(REPO / "config/default.yaml"), str(REPO / "config/experiments" / f"{args.experiment}.yaml"),
                      str(duration)]).streams["truth/state"]["x"]
    t_end = min(firsts, default=args.seconds)
    truth = run["truth/state"]
    k, idx = np.unique(np.round(np.asarray(truth.t) * 100).astype(int), return_index=True)
    sel = k <= round(t_end * 100)
    fields = ("airspeed", "phi", "theta", "psi", "beta", "alpha", "p", "q", "r")
    equal = np.all([np.asarray(truth[f])[idx][sel] == oracle[k[sel], i] for i, f in enumerate(fields)], axis=0)
    print(f"against ghv sim (lockstep semantics), truth samples stamped up to t = {t_end:g} s (the first late "
          f"instant, or the end): {int(equal.sum())} of {int(sel.sum())} recorded samples equal bit for bit")
    ok = worst <= 1.0
    print(f"\n[timing] verdict: rates within 1 %: {'yes' if ok else 'no'} (worst {worst:.2f} %); "
          f"missed control ticks: {no_command + control_late} (instants without a command {no_command}, late at the "
          f"plant or an NDI stage {control_late}); load average before/after {load0[0]:.2f} / {load1[0]:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
