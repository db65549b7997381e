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
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _graph_procs import sample  # noqa: E402

REPO = Path(__file__).resolve().parents[1]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--experiment", default="e03_bfsc_beta6")
    args = ap.parse_args(argv)
    files = [str(REPO / "config/default.yaml"), str(REPO / "config/experiments" / f"{args.experiment}.yaml")]

    from ghv_ros.components.config_io import node_parameters
    from ghv_ros.sim.runner import run

    sim_s = float(node_parameters(files, "plant").get("duration_s", 10.0))
    t0 = time.perf_counter()
    run(files)
    wall_sim = time.perf_counter() - t0

    mcap = Path(tempfile.mkdtemp(prefix="bench_graph_")) / "run.mcap"
    cmd = [sys.executable, "-m", "ghv_ros.cli.main", "launch", "--record", str(mcap)]
    for f in files:
        cmd += ["--params", f]
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
    peak: dict[str, float] = {}
    cpu: dict[str, float] = {}
    while proc.poll() is None:
        for name, (rss, cpu_s) in sample(proc.pid).items():
            peak[name] = max(peak.get(name, 0.0), rss)
            cpu[name] = cpu_s
        time.sleep(0.5)
    wall_graph = time.perf_counter() - t0
    if proc.returncode != 0:
        print(f"graph run failed: exit {proc.returncode}")
        return 1

    print(f"experiment {args.experiment}: {sim_s:g} s simulated")
    print(f"  in process (ghv sim):      {wall_sim:7.2f} s wall, {sim_s / wall_sim:6.2f}x real time")
    print(f"  node graph (lockstep):     {wall_graph:7.2f} s wall, {sim_s / wall_graph:6.2f}x real time "
          "(start-up and shutdown included)")
    print(f"  graph / in process:        {wall_graph / wall_sim:7.1f}x slower")
    print("\n| node | peak RSS (MB) | CPU (s) | CPU share of the run |\n|---|---|---|---|")
    for name in sorted(peak):
        print(f"| {name} | {peak[name]:.0f} | {cpu[name]:.1f} | {100 * cpu[name] / wall_graph:.0f} % |")
    print(f"| all | {sum(peak.values()):.0f} | {sum(cpu.values()):.1f} | "
          f"{100 * sum(cpu.values()) / wall_graph:.0f} % of one core |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
