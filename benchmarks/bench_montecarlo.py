"""Wall time of a full Monte Carlo campaign, E6 (Tables 4.2-4.4) or E8 (Tables 5.2-5.9), on
this machine (issue 9).

Usage:
    python benchmarks/bench_montecarlo.py [--study e6|e8] [--workers 2] [--episodes N]
                                          [--seed 1] [--keep DIR]

Runs ``ghv montecarlo <study>`` itself (``python -m ghv_ros.cli.main montecarlo e6 --workers
2``: the study of ``ghv_ros.sim.montecarlo_studies.E6``, 5 × 5 cells × 30 episodes of 40 s =
750 episodes; ``--study e8``: ``E8``, 5 × 5 cells × 60 episodes = 1500 episodes; on the local
process pool) in a subprocess that writes its CSV to a temporary directory, and prints:

* the total wall time of the command against the target of issue 9 (E6: 5 minutes; E8:
  30 minutes);
* seconds per episode per core (wall time × workers / episodes) and the mean of the episodes'
  own ``wall_s`` (the compute time of one episode in a worker);
* the CPU time of the command and its workers (``getrusage(RUSAGE_CHILDREN)``, user +
  system) per episode: what an episode costs whatever else runs on the machine;
* the peak resident memory (``VmHWM`` of ``/proc/<pid>/status``, read every 0.2 s while the
  processes live) of the CLI process and of each worker process, and ``ru_maxrss`` of the
  largest finished descendant (``getrusage(RUSAGE_CHILDREN)``) as a check;
* the load average before and after (other jobs on the machine slow the campaign down);
* the tables as the command prints them.

Episodes keep summaries only: an E6 episode flies the compiled loop of
``ghv_ros.sim.observer_loop_kernel``, which records 4 error signals (4 × 4,000 floats) and
returns the ISE metrics (E8: ``ghv_ros.sim.observer_loop_kernel_6dof``, 11 × 4,000 floats);
the engine appends each episode's row to the CSV at once.

Before the command starts, one 0.1 s episode in this process loads (or, after an edit of the
kernels, compiles) the numba cache, so that the workers load compiled code instead of
compiling it twice at once; the time it took is printed. ``--episodes`` (per cell) makes a
smaller campaign for a quick try; the targets are for the studies' default sizes.
"""

from __future__ import annotations

import argparse
import csv
import os
import pathlib
import resource
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

TARGET_S = {"e6": 300.0, "e8": 1800.0}


def _status_kb(pid: int) -> dict[str, int]:
    """VmHWM and VmRSS (kB) of a live process, {} if it is gone."""
    out = {}
    try:
        with open(f"/proc/{pid}/status") as fh:
            for line in fh:
                if line.startswith(("VmHWM:", "VmRSS:")):
                    key, val = line.split(":", 1)
                    out[key] = int(val.split()[0])
    except (FileNotFoundError, ProcessLookupError, PermissionError):
        return {}
    return out


def _children(pid: int) -> list[int]:
    """Direct children of a live process (from /proc/<pid>/task/*/children)."""
    kids = []
    try:
        for task in os.listdir(f"/proc/{pid}/task"):
            with open(f"/proc/{pid}/task/{task}/children") as fh:
                kids.extend(int(v) for v in fh.read().split())
    except (FileNotFoundError, ProcessLookupError, PermissionError):
        pass
    return kids


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--study", choices=sorted(TARGET_S), default="e6",
                    help="the campaign: e6 (default) or e8")
    ap.add_argument("--workers", type=int, default=2, help="worker processes (default 2)")
    ap.add_argument("--episodes", type=int, default=None,
                    help="episodes per cell (default: the study's 30 (E6) or 60 (E8))")
    ap.add_argument("--seed", type=int, default=1,
                    help="study seed (default 1, as ghv montecarlo)")
    ap.add_argument("--keep", help="write the CSV here instead of a temporary directory")
    args = ap.parse_args()

    from ghv_ros.sim.montecarlo_episodes import run_e6_episode, run_e8_episode
    from ghv_ros.sim.montecarlo_studies import study

    name = args.study
    target = TARGET_S[name]
    st = study(name, episodes=args.episodes)
    t0 = time.perf_counter()
    if name == "e6":
        run_e6_episode({"seed": 0, "tf_s": 0.1})
    else:
        run_e8_episode({"seed": 0, "axis": "phi", "tf_s": 0.1})
    warm = time.perf_counter() - t0

    out_dir = pathlib.Path(args.keep or tempfile.mkdtemp(prefix="bench_mc_"))
    out_dir.mkdir(parents=True, exist_ok=True)
    out_csv = out_dir / f"{name}.csv"
    if out_csv.exists():
        print(f"{out_csv} exists: a resumed run would not time the campaign; "
              "choose another --keep", file=sys.stderr)
        return 2
    cmd = [sys.executable, "-m", "ghv_ros.cli.main", "montecarlo", name, "--workers",
           str(args.workers), "--seed", str(args.seed), "--out", str(out_csv)]
    if args.episodes is not None:
        cmd += ["--episodes", str(args.episodes)]
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(ROOT)] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]))

    load0 = os.getloadavg()
    print(f"{name.upper()} campaign: {st.n_episodes} episodes of {st.tf_s:g} s, "
          f"{args.workers} workers, "
          f"{os.cpu_count()} cores; numba cache warm-up {warm:.1f} s; load average "
          f"{load0[0]:.2f} {load0[1]:.2f} {load0[2]:.2f}", flush=True)
    print("$ " + " ".join(cmd), flush=True)
    stdout_path = out_dir / "stdout.txt"
    peaks: dict[int, int] = {}
    roles: dict[int, str] = {}
    with open(stdout_path, "w") as fout:
        t0 = time.perf_counter()
        proc = subprocess.Popen(cmd, stdout=fout, env=env)
        roles[proc.pid] = "cli"
        while proc.poll() is None:
            for pid in [proc.pid] + _children(proc.pid):
                roles.setdefault(pid, "worker")
                hwm = _status_kb(pid).get("VmHWM")
                if hwm is not None:
                    peaks[pid] = max(peaks.get(pid, 0), hwm)
            time.sleep(0.2)
        wall = time.perf_counter() - t0
    load1 = os.getloadavg()
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    child_maxrss_kb, cpu_s = usage.ru_maxrss, usage.ru_utime + usage.ru_stime
    text = stdout_path.read_text()
    if proc.returncode != 0:
        print(text)
        print(f"ghv montecarlo failed with exit code {proc.returncode}", file=sys.stderr)
        return 1

    rows = list(csv.DictReader(open(out_csv)))
    status = {}
    for r in rows:
        status[r["status"]] = status.get(r["status"], 0) + 1
    ep_wall = [float(r["wall_s"]) for r in rows]
    n = len(rows)
    print()
    print(text.rstrip())
    print()
    verdict = "within" if wall < target else "OVER"
    print(f"total wall time: {wall:.1f} s = {wall / 60:.2f} min for {n} episodes "
          f"({verdict} the {target / 60:.0f}-minute target)")
    print(f"seconds per episode per core: {wall * args.workers / max(n, 1):.3f} "
          f"(wall x {args.workers} workers / {n}); mean episode compute time "
          f"{sum(ep_wall) / max(n, 1):.3f} s (max {max(ep_wall, default=0.0):.3f} s, "
          f"the episodes' wall_s)")
    print(f"CPU time of the command and its workers: {cpu_s:.1f} s = {cpu_s / max(n, 1):.3f} s "
          "per episode (start-up and tables included)")
    print(f"episode status: {status}")
    for pid in sorted(peaks):
        print(f"peak resident memory, {roles[pid]} pid {pid}: {peaks[pid] / 1024:.1f} MiB (VmHWM)")
    print(f"largest finished descendant (getrusage RUSAGE_CHILDREN ru_maxrss): "
          f"{child_maxrss_kb / 1024:.1f} MiB")
    print(f"load average after: {load1[0]:.2f} {load1[1]:.2f} {load1[2]:.2f}")
    print(f"results: {out_csv}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
