"""Where the wall time of a short `ghv launch` goes: before the nodes start, bring-up, flight, after.

    .venv/bin/python benchmarks/bench_launch_phases.py [--rounds 3] [--baseline REV]
        [--file config/experiments/e01_tracking.yaml] [--duration 0.5]

Every graph test and every short run pays these phases, whatever it flies. Each round runs
``ghv launch`` of the experiment file with a ``duration`` s layer, recorded to a temporary
folder, and reads the launcher's output as it comes:

* *before start*: from the launch to the line ``[ghv] started N nodes`` (the launcher's imports,
  its checks of the parameter files and across nodes, the shared-memory clean-up);
* *bring-up*: the launcher's own figure (``[ghv] bring-up complete in X s``);
* *flight*: from that line to ``[ghv] the plant ended the run``;
* *after*: from there to the launcher's exit (end-of-run reports, the recording finished and
  summarised, the clean-up).

With ``--baseline REV`` the launcher of that commit (``git worktree`` in a temporary folder,
first on the launcher's ``sys.path``, not on its nodes') runs in alternate rounds beside this
one; the nodes are the installed ones in both, so the comparison is of the launcher's phases
(*before start* mostly).
Prints each launch's phases, the medians, and the ratios baseline / this, measured in one run.
``ROS_DOMAIN_ID`` is the environment's, else 84.
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
MARKS = {
    "started": re.compile(r"^\[ghv\] started \d+ nodes"),
    "up": re.compile(r"^\[ghv\] bring-up complete in ([\d.]+) s"),
    "ended": re.compile(r"^\[ghv\] the plant ended the run"),
}
PHASES = ("before start", "bring-up", "flight", "after", "total")


def launcher_argv(tree: Path | None) -> list[str]:
    """``ghv`` of the installed ghv_ros, or of the source tree ``tree`` (for the launcher only:
    the nodes it starts are the installed executables)."""
    if tree is None:
        return [sys.executable, "-P", "-m", "ghv_ros.cli.main"]
    return [sys.executable, "-P", "-c", f"import sys; sys.path.insert(0, {str(tree)!r}); "
            "from ghv_ros.cli.main import main; raise SystemExit(main(sys.argv[1:]))"]


def launch_once(ghv: list[str], files: list[str], record: Path, env: dict) -> dict[str, float]:
    """The phases (s) of one ``ghv launch``; RuntimeError when it fails."""
    argv = ghv + ["launch", "--record", str(record)]
    for f in files:
        argv += ["--params", f]
    t0 = time.monotonic()
    proc = subprocess.Popen(argv, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    seen: dict[str, float] = {}
    bring_up = None
    tail: list[str] = []
    for line in proc.stdout:
        tail = (tail + [line])[-30:]
        for name, pattern in MARKS.items():
            m = pattern.search(line)
            if m and name not in seen:
                seen[name] = time.monotonic() - t0
                if name == "up":
                    bring_up = float(m.group(1))
    status = proc.wait(timeout=300)
    total = time.monotonic() - t0
    if status != 0 or len(seen) != len(MARKS):
        raise RuntimeError(f"ghv launch failed (exit {status}; lines seen: {sorted(seen)}):\n{''.join(tail)}")
    return {"before start": seen["started"], "bring-up": bring_up, "flight": seen["ended"] - seen["up"],
            "after": total - seen["ended"], "total": total}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rounds", type=int, default=3, help="launches per launcher (default 3)")
    ap.add_argument("--file", default=str(REPO / "config/experiments/e01_tracking.yaml"),
                    help="experiment file (default E1)")
    ap.add_argument("--duration", type=float, default=0.5, help="simulated seconds per launch (default 0.5)")
    ap.add_argument("--baseline", metavar="REV", help="also time the launcher of this commit, alternately")
    args = ap.parse_args()
    env = dict(os.environ)
    env.setdefault("ROS_DOMAIN_ID", "84")
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    with tempfile.TemporaryDirectory(prefix="ghv_bench_launch_") as tmp:
        tmp = Path(tmp)
        layer = tmp / "duration.yaml"
        layer.write_text(f"plant:\n  ros__parameters:\n    duration_s: {args.duration}\n")
        files = [args.file, str(layer)]
        launchers = {"this": launcher_argv(None)}
        if args.baseline:
            tree = tmp / "baseline"
            subprocess.run(["git", "-C", str(REPO), "worktree", "add", "--detach", "-q", str(tree), args.baseline],
                           check=True)
            launchers["baseline"] = launcher_argv(tree)
        try:
            results: dict[str, list[dict[str, float]]] = {k: [] for k in launchers}
            for r in range(args.rounds):
                order = list(launchers) if r % 2 == 0 else list(reversed(launchers))
                for name in order:
                    record = tmp / f"{name}_{r}.mcap"
                    ph = launch_once(launchers[name], files, record, env)
                    record.unlink(missing_ok=True)
                    results[name].append(ph)
                    print(f"round {r + 1} {name:8s}: " + ", ".join(f"{k} {ph[k]:5.2f} s" for k in PHASES), flush=True)
        finally:
            if args.baseline:
                subprocess.run(["git", "-C", str(REPO), "worktree", "remove", "--force", str(tmp / "baseline")],
                               check=False)
    med = {n: {k: statistics.median(ph[k] for ph in rs) for k in PHASES} for n, rs in results.items()}
    print(f"\nmedian of {args.rounds} launches ({Path(args.file).name}, {args.duration:g} s flown), s:")
    print("| phase | " + " | ".join(med) + " |\n| --- |" + " --- |" * len(med))
    for k in PHASES:
        print(f"| {k} | " + " | ".join(f"{med[n][k]:.2f}" for n in med) + " |")
    if "baseline" in med:
        print("\nratios baseline / this: " + ", ".join(
            f"{k} {med['baseline'][k] / med['this'][k]:.2f}" for k in PHASES if med["this"][k] > 0))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
