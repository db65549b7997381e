"""CPU seconds each node of a launch spends until the graph is up, and the bring-up time.

    .venv/bin/python benchmarks/bench_startup_cpu.py [--rounds 3] [--file config/experiments/e01_tracking.yaml]

A lockstep graph's bring-up on this 2-core machine is bound by the CPU its node processes spend
starting (imports, the models they build, the trim, the parameter declarations): every graph
test pays it. Each round runs ``ghv launch`` of the experiment file with a 1 s duration layer,
unrecorded, twice: with the trim store (``models/ghv/trim_cache.py``) and without it
(``GHV_ROS_NO_TRIM_CACHE=1``: every node that needs the trim solves it), in alternating order.
It samples the launcher's node processes every 20 ms (psutil) and takes each node's user +
system CPU at the launcher's line ``[ghv] bring-up complete in X s``, and X.

Prints per node the median CPU over the rounds in both modes, the sums, the median bring-up
times and the ratios store off / on, all measured in this one run. The DDS environment is the
caller's (``ROS_DOMAIN_ID``; default 83 here), with ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``
unless set.
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _graph_procs import NODE_NAMES, sample  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
BRING_UP = re.compile(r"\[ghv\] bring-up complete in ([\d.]+) s")


def launch_once(files: list[str], env: dict) -> tuple[float, dict[str, float]]:
    """(bring-up s, {node: CPU s at bring-up}) of one launch; RuntimeError when it fails."""
    argv = [sys.executable, "-P", "-m", "ghv_ros.cli.main", "launch", "--no-record"]
    for f in files:
        argv += ["--params", f]
    proc = subprocess.Popen(argv, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    lines: list[str] = []
    up = threading.Event()

    def read() -> None:
        for line in proc.stdout:
            lines.append(line)
            if BRING_UP.search(line):
                up.set()

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    cpu: dict[str, float] = {}
    while proc.poll() is None and not up.is_set():
        cpu.update({n: c for n, (_rss, c) in sample(proc.pid).items()})
        time.sleep(0.02)
    cpu.update({n: c for n, (_rss, c) in sample(proc.pid).items()})
    status = proc.wait(timeout=120)
    reader.join(timeout=10)
    found = [BRING_UP.search(line) for line in lines]
    found = [m for m in found if m]
    if status != 0 or not found:
        raise RuntimeError(f"ghv launch failed (exit {status}):\n{''.join(lines[-20:])}")
    return float(found[0].group(1)), cpu


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rounds", type=int, default=3, help="launches per mode (default 3)")
    ap.add_argument("--file", default=str(REPO / "config/experiments/e01_tracking.yaml"),
                    help="experiment file (default E1)")
    args = ap.parse_args()
    env = dict(os.environ)
    env.setdefault("ROS_DOMAIN_ID", "83")
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    on = {k: v for k, v in env.items() if k != "GHV_ROS_NO_TRIM_CACHE"}
    modes = {"store on": on, "store off": dict(on, GHV_ROS_NO_TRIM_CACHE="1")}
    results: dict[str, list[tuple[float, dict[str, float]]]] = {m: [] for m in modes}
    with tempfile.TemporaryDirectory() as tmp:
        layer = Path(tmp) / "duration.yaml"
        layer.write_text("plant:\n  ros__parameters:\n    duration_s: 1.0\n")
        files = [args.file, str(layer)]
        for r in range(args.rounds):
            order = list(modes) if r % 2 == 0 else list(reversed(modes))
            for mode in order:
                bring_up, cpu = launch_once(files, modes[mode])
                results[mode].append((bring_up, cpu))
                print(f"round {r + 1} {mode:9s}: bring-up {bring_up:5.2f} s, node CPU "
                      f"{sum(cpu.values()):5.2f} s", flush=True)
    nodes = [n for n in NODE_NAMES if any(n in cpu for _b, cpu in results["store on"])]
    med = {m: {n: statistics.median(cpu.get(n, 0.0) for _b, cpu in results[m]) for n in nodes}
           for m in modes}
    print(f"\nCPU s per node at bring-up, median of {args.rounds} ({Path(args.file).name}, 1 s):")
    print("| node | store on | store off |\n| --- | --- | --- |")
    for n in nodes:
        print(f"| {n} | {med['store on'][n]:.2f} | {med['store off'][n]:.2f} |")
    total = {m: statistics.median(sum(cpu.values()) for _b, cpu in results[m]) for m in modes}
    bring = {m: statistics.median(b for b, _cpu in results[m]) for m in modes}
    print(f"| all nodes | {total['store on']:.2f} | {total['store off']:.2f} |")
    print(f"| bring-up, s | {bring['store on']:.2f} | {bring['store off']:.2f} |")
    print(f"\nratios store off / on: node CPU {total['store off'] / total['store on']:.2f}, "
          f"bring-up {bring['store off'] / bring['store on']:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
