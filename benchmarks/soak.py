"""Soak run: the node graph in realtime for a long time (10 min by default), with the resident
memory of every node and the achieved rates sampled every 10 s.

    .venv/bin/python benchmarks/soak.py [--minutes 10] [--every-s 10] [--out runs/soak]

It launches ``ghv launch`` with E1's files plus ``graph.clock_mode: realtime`` and the plant's
``duration_s`` set to the soak length, samples each node process's RSS with psutil while it
runs, and afterwards reads the recorded MCAP back to count, per 10 s window of simulated time,
the messages of every topic (the achieved rate) and the instants a stage computed without its
exact inputs (from each node's summary line). It prints the two series and a verdict:

* memory: the least-squares slope of each node's RSS over the second half of the run, MB/min;
  "no growth" when every slope is below ``--max-growth-mb-per-min`` (default 0.5);
* rates: every window of every 100 Hz stream within 1 % of its rate ("no drift").

Not a test (it takes 10 minutes and its rates depend on the machine's load); its output is what
the issue notes quote.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _graph_procs import sample  # noqa: E402

REPO = Path(__file__).resolve().parents[1]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--minutes", type=float, default=10.0)
    ap.add_argument("--every-s", type=float, default=10.0)
    ap.add_argument("--out", default=str(REPO / "runs" / "soak"))
    ap.add_argument("--max-growth-mb-per-min", type=float, default=0.5)
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    duration = 60.0 * args.minutes
    params = Path(tempfile.mkstemp(suffix=".yaml", prefix="soak_")[1])
    params.write_text("/**:\n  ros__parameters:\n    graph.clock_mode: realtime\n"
                      f"plant:\n  ros__parameters:\n    duration_s: {duration}\n")
    mcap = out / "soak.mcap"
    cmd = [sys.executable, "-m", "ghv_ros.cli.main", "launch",
           "--params", str(REPO / "config/experiments/e01_tracking.yaml"),
           "--params", str(params), "--record", str(mcap), "--overwrite"]
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    log = open(out / "launch.log", "w")
    print(f"[soak] {args.minutes:g} min realtime run, RSS every {args.every_s:g} s; log {out}/launch.log",
          flush=True)
    launcher = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=env)
    series = []   # (t_wall, {node: rss_MB})
    t0 = time.monotonic()
    try:
        while launcher.poll() is None:
            time.sleep(args.every_s)
            rss = {k: v[0] for k, v in sample(launcher.pid).items()}
            if not rss and launcher.poll() is not None:
                break
            if rss:
                series.append((time.monotonic() - t0, rss))
                print(f"[soak] t = {series[-1][0]:6.0f} s  " +
                      "  ".join(f"{k} {v:.0f}" for k, v in sorted(rss.items())) + "  (RSS MB)", flush=True)
    finally:
        if launcher.poll() is None:
            launcher.send_signal(2)
        status = launcher.wait(timeout=120)
        log.close()
    print(f"[soak] launcher exit status {status}", flush=True)

    # Memory growth: slope over the second half of the run.
    verdict_ok = status == 0
    names = sorted({k for _, r in series for k in r})
    half = [s for s in series if s[0] >= 0.5 * series[-1][0]] if series else []
    print("\n| node | RSS first (MB) | RSS last (MB) | slope, 2nd half (MB/min) |\n|---|---|---|---|")
    for n in names:
        pts = [(t, r[n]) for t, r in half if n in r]
        allp = [(t, r[n]) for t, r in series if n in r]
        slope = np.polyfit([p[0] / 60 for p in pts], [p[1] for p in pts], 1)[0] if len(pts) >= 3 else float("nan")
        verdict_ok &= bool(np.isfinite(slope) and slope < args.max_growth_mb_per_min)
        print(f"| {n} | {allp[0][1]:.1f} | {allp[-1][1]:.1f} | {slope:+.3f} |")

    # Achieved rates per window of simulated time, from the recording.
    from ghv_ros.analysis.load import load_run

    run = load_run(str(mcap))
    window = args.every_s
    print(f"\nmessages per {window:g} s window of simulated time (100 Hz streams expect {100 * window:.0f}):")
    streams = ["truth/state", "sensors/measurement", "estimate/state", "reference/command",
               "control/body_rate_command", "control/surface_command"]
    edges = np.arange(0.0, duration + 1e-9, window)
    worst = 0.0
    for s in streams:
        if not run.has(s):
            continue
        # distinct sample instants (the plant re-announces t = 0 while the graph starts)
        counts, _ = np.histogram(np.unique(run[s].t), bins=edges)
        dev = np.max(np.abs(counts - 100 * window)) / (100 * window)
        worst = max(worst, dev)
        print(f"  {s:28s} min {counts.min()} max {counts.max()} (largest deviation {100 * dev:.2f} %)")
    verdict_ok &= worst <= 0.01
    with open(out / "launch.log") as fh:
        summary = [ln.rstrip() for ln in fh if "instants computed" in ln]
    print("\n" + "\n".join(summary))
    print(f"\n[soak] verdict: {'no growth, no drift' if verdict_ok else 'CHECK: growth, drift or a failed run'}")
    return 0 if verdict_ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
