"""Lockstep real-time factor of the full node graph beside the in-process runner, in one run.

    .venv/bin/python benchmarks/bench_graph.py [--experiment e03_bfsc_beta6]

Flies the experiment (default E3, BFSC, 6 deg β doublet, 28 s) once on the graph (`ghv launch`,
8 processes over DDS, lockstep, recorded) and once in process (`ghv_ros.sim.runner`, the same
files), and prints both wall times, the real-time factors and their ratio, and each node's peak
resident memory and CPU share (psutil, sampled every 0.5 s). Target (issue 7): the graph at least
3x faster than real time on this 2-core machine, under 1.5 GB resident in all. Ratios only mean
something within one run: the machine is shared.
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

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _graph_procs import sample  # noqa: E402

REPO = Path(__file__).resolve().parents[1]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--experiment", default="e03_bfsc_beta6")
    ap.add_argument("--executors", default="single,events",
                    help="comma-separated GHV_EXECUTOR values to fly the graph with, in this order")
    args = ap.parse_args(argv)
    files = [str(REPO / "config/default.yaml"), str(REPO / "config/experiments" / f"{args.experiment}.yaml")]

    from ghv_ros.runtime.config_io import node_parameters
    from ghv_ros.sim.runner import run

    sim_s = float(node_parameters(files, "plant").get("duration_s", 10.0))
    t0 = time.perf_counter()
    run(files)
    wall_sim = time.perf_counter() - t0

    print(f"experiment {args.experiment}: {sim_s:g} s simulated; load average before: "
          f"{os.getloadavg()[0]:.2f}")
    print(f"  in process (ghv sim):      {wall_sim:7.2f} s wall, {sim_s / wall_sim:6.2f}x real time")
    results = {}
    for executor in args.executors.split(","):
        mcap = Path(tempfile.mkdtemp(prefix="bench_graph_")) / "run.mcap"
        cmd = [sys.executable, "-m", "ghv_ros.cli.main", "launch", "--record", str(mcap)]
        for f in files:
            cmd += ["--params", f]
        env = dict(os.environ, GHV_EXECUTOR=executor)
        t0 = time.perf_counter()
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)
        peak: dict[str, float] = {}
        cpu: dict[str, float] = {}
        lines: list[str] = []
        reader = threading.Thread(target=lambda: lines.extend(proc.stdout), daemon=True)
        reader.start()
        while proc.poll() is None:
            for name, (rss, cpu_s) in sample(proc.pid).items():
                peak[name] = max(peak.get(name, 0.0), rss)
                cpu[name] = cpu_s
            time.sleep(0.5)
        wall_graph = time.perf_counter() - t0
        reader.join(timeout=5.0)
        if proc.returncode != 0:
            print(f"graph run ({executor} executor) failed: exit {proc.returncode}\n" + "".join(lines[-30:]))
            return 1
        m = next((re.search(r"simulated in ([0-9.]+) s wall", ln) for ln in lines if "[plant] lockstep:" in ln), None)
        wall_run = float(m.group(1)) if m else float("nan")
        results[executor] = wall_run
        print(f"  node graph, {executor:6s} executor: {wall_graph:7.2f} s wall in all, {sim_s / wall_graph:6.2f}x "
              f"real time; from t = 0 to the end {wall_run:6.2f} s, {sim_s / wall_run:6.2f}x real time "
              f"({wall_run / wall_sim:.1f}x slower than in process)")
        print(f"\n  | node ({executor}) | peak RSS (MB) | CPU (s) | CPU share of the run |\n  |---|---|---|---|")
        for name in sorted(peak):
            print(f"  | {name} | {peak[name]:.0f} | {cpu[name]:.1f} | {100 * cpu[name] / wall_graph:.0f} % |")
        print(f"  | all | {sum(peak.values()):.0f} | {sum(cpu.values()):.1f} | "
              f"{100 * sum(cpu.values()) / wall_graph:.0f} % of one core |\n")
    if len(results) > 1:
        base = next(iter(results.values()))
        print("  ratios of the run from t = 0 (same machine, same run): " + ", ".join(
            f"{k} {base / v:.2f}x" for k, v in results.items()))
    print(f"  load average after: {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
