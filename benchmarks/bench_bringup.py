"""Bring-up of the lockstep graph launched many times in a row: how often it hangs, and how long.

    .venv/bin/python benchmarks/bench_bringup.py [--runs 200] [--kill-every 20] [--timeout 120]
        [--no-load] [--domain 81] [--duration 1.0] [--probe] [--keep DIR] [--env NAME=VALUE]

What it answers: does the managed bring-up of ``ghv launch`` ever hang, or fail, when many
launches follow each other on a busy machine with crashed runs between them, and how long does
it take. Each launch is `ghv launch` of
config/experiments/e03_bfsc_beta6.yaml with a layer setting the plant's duration_s (default 1 s),
recorded to a temporary folder, on one ROS_DOMAIN_ID (default: the environment's, else 81) with
ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST unless the environment sets another range. Meanwhile:

* a CPU hog it starts and stops itself keeps every core busy (one spinning process per core;
  ``--no-load``: none);
* every ``--kill-every`` K launches (default 20; 0: never) one launch is SIGKILLed like a crash:
  its whole process group (the launcher and every node) at a random time in ``--kill-window``
  (default 2-8 s after the launch, seeded by ``--seed``), which leaves Fast DDS's shared-memory
  files behind in /dev/shm;
* a launch still running after ``--timeout`` s of wall time (default 120) is *hung*: its output
  is kept, with ``--probe`` the evidence of the moment is collected (a fresh rclpy participant on
  the same domain lists the publishers and subscribers it discovers per topic; ``ss -ulpn`` of
  the domain's ports; the /dev/shm files each node process has mapped), then it is stopped
  (SIGINT to the launcher, SIGKILL to its group 20 s later).

Measured: per launch its outcome (completed: exit status 0; failed: any other status; hung;
killed) and its bring-up time, from the launch to the launcher's line ``[ghv] bring-up complete
in X s`` when it prints one (X), otherwise to the first of the recorder's ``ready after X s``
line and the plant's ``recorder ready`` line (the plant advances past t = 0 right after it), by
the ROS log stamp of that line (wall clock), else by when the line was read. One line per launch
as it goes; at the end the counts, the key lines of every failure and hang, p50/p99/max of the
bring-up time, and the number of /dev/shm/fastdds_* files at the start and the end. Outputs of
failed and hung launches (and of any launch with a recorder "no publisher matched" warning or a
node that ignored SIGINT at the end, both counted) are kept under ``--keep`` (default: a
temporary folder, printed). Exit status 1 when any launch hung or failed. SIGINT or SIGTERM
stops the benchmark cleanly (the current launch, the CPU hog) and prints the summary so far.

Run it with ``nice -n 5`` on a shared machine; ``--stop-after-hangs N`` ends it at the N-th
hang. A loaded launch takes tens of seconds here, so the default 200 launches take hours;
docs/design/bringup.md gives measured counts with the command that made them.
"""

from __future__ import annotations

import argparse
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
EXPERIMENT = REPO / "config" / "experiments" / "e03_bfsc_beta6.yaml"
NODES = ("plant", "sensors", "estimator", "position_ndi", "velocity_ndi", "unstart_monitor",
         "reference", "recorder")
TOPICS = ("/clock", "/truth/state", "/truth/actuators", "/sensors/measurement",
          "/estimate/state", "/reference/command", "/control/body_rate_command",
          "/control/surface_command", "/control/position_diagnostics",
          "/control/velocity_diagnostics", "/inlet/status", "/ghv/publish_counts",
          "/ghv/recorder_ready", "/ghv/recorder_progress")

BRINGUP_RE = re.compile(r"\[ghv\] bring-up complete in ([0-9.]+) s")
READY_RE = re.compile(r"\[recorder\]: ready after ([0-9.]+) s|\[plant\]: recorder ready")
STAMP_RE = re.compile(r"^\[(?:INFO|WARN|ERROR|DEBUG|FATAL)\] \[(\d+\.\d+)\]")
#: Signs worth counting in any launch: the recorder's start-up warning, a node stuck at its exit.
FLAGS = {"no-publisher warning": re.compile(r"no publisher matched after"),
         "node ignored SIGINT": re.compile(r"ignored SIGINT")}
KEY_RE = re.compile(r"WARN|ERROR|Error|error|died|no publisher|waited|Traceback|ignored SIG|"
                    r"stopped at|bring-up|ready after|recorder ready|run complete|killed")

#: The probe run on a hung launch: what a fresh participant on the domain discovers.
PROBE = r"""
import sys, time, rclpy
topics = sys.argv[1].split(",")
rclpy.init()
node = rclpy.create_node("bench_bringup_probe")
time.sleep(float(sys.argv[2]))
nodes = sorted(f"{ns.rstrip('/')}/{n}" for n, ns in node.get_node_names_and_namespaces())
print("probe: nodes", nodes)
for t in topics:
    pubs = sorted(i.node_name for i in node.get_publishers_info_by_topic(t))
    subs = sorted(i.node_name for i in node.get_subscriptions_info_by_topic(t))
    print(f"probe: {t:32s} publishers {pubs} subscribers {subs}")
node.destroy_node()
rclpy.shutdown()
"""


def shm_count() -> int:
    try:
        return sum(1 for n in os.listdir("/dev/shm") if n.startswith("fastdds_"))
    except OSError:
        return -1


def percentile(values: list[float], q: float) -> float:
    """Nearest-rank percentile (q in [0, 100]) of a non-empty list."""
    ordered = sorted(values)
    rank = max(1, -(-len(ordered) * q // 100))  # ceil
    return ordered[int(min(rank, len(ordered))) - 1]


@dataclass
class Outcome:
    index: int
    status: str  # completed | failed | hung | killed
    rc: int | None
    wall_s: float
    bringup_s: float | None = None
    bringup_how: str = ""
    lines: list[str] = field(default_factory=list)
    note: str = ""

    def flags(self) -> list[str]:
        return [name for name, rx in FLAGS.items() if any(rx.search(ln) for ln in self.lines)]


class Launch:
    """One `ghv launch` in its own process group, its output read line by line (with times)."""

    def __init__(self, argv: list[str], env: dict, log_path: Path) -> None:
        self.log_path = log_path
        self.lines: list[tuple[float, str]] = []
        self.t0_mono = time.monotonic()
        self.t0_wall = time.time()
        self.proc = subprocess.Popen(argv, env=env, stdin=subprocess.DEVNULL,
                                     stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                     start_new_session=True, cwd=REPO)
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        with open(self.log_path, "w", encoding="utf-8", errors="replace") as log:
            for raw in self.proc.stdout:
                line = raw.decode("utf-8", "replace").rstrip("\n")
                self.lines.append((time.monotonic() - self.t0_mono, line))
                log.write(line + "\n")
                log.flush()

    def elapsed(self) -> float:
        return time.monotonic() - self.t0_mono

    def bringup(self) -> tuple[float | None, str]:
        """Bring-up time from the launch (s) and which line gave it (module docstring)."""
        for _, line in list(self.lines):
            m = BRINGUP_RE.search(line)
            if m:
                return float(m.group(1)), "bring-up line"
        for seen, line in list(self.lines):
            if READY_RE.search(line):
                m = STAMP_RE.match(line)
                if m:
                    return float(m.group(1)) - self.t0_wall, "ready line (log stamp)"
                return seen, "ready line (read time)"
        return None, ""

    def pids(self) -> dict[str, int]:
        """{node: pid} of the launcher's node processes (children of the launcher)."""
        out = {}
        try:
            children = Path(f"/proc/{self.proc.pid}/task/{self.proc.pid}/children").read_text()
        except OSError:
            return out
        for pid in children.split():
            try:
                argv = Path(f"/proc/{pid}/cmdline").read_bytes().split(b"\0")
            except OSError:
                continue
            for arg in argv[:2]:
                name = os.path.basename(arg.decode(errors="replace"))
                if name in NODES:
                    out[name] = int(pid)
        return out

    def kill_group(self, sig: int) -> None:
        try:
            os.killpg(self.proc.pid, sig)
        except ProcessLookupError:
            pass

    def stop(self, grace: float = 20.0) -> None:
        """SIGINT to the launcher (it stops its nodes), SIGKILL to the group after ``grace``."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
            try:
                self.proc.wait(timeout=grace)
            except subprocess.TimeoutExpired:
                pass
        self.kill_group(signal.SIGKILL)
        self.proc.wait()
        self._reader.join(timeout=5.0)


def domain_ports(domain: int) -> tuple[int, int]:
    """UDP port range of a domain's participants (RTPS 9.6.1.1 defaults, 64 participants)."""
    base = 7400 + 250 * domain
    return base, base + 10 + 2 * 64


def collect_evidence(launch: Launch, env: dict, domain: int, out: Path) -> list[str]:
    """While a launch hangs: what a fresh participant discovers, the domain's UDP ports, the
    /dev/shm files each node has mapped. Written to ``out``; the probe's lines returned."""
    text = []
    try:
        r = subprocess.run([sys.executable, "-c", PROBE, ",".join(TOPICS), "5"], env=env,
                           capture_output=True, text=True, timeout=60)
        text += (r.stdout + r.stderr).splitlines()
    except subprocess.TimeoutExpired:
        text.append("probe: timed out after 60 s")
    probe_lines = list(text)
    lo, hi = domain_ports(domain)
    try:
        ss = subprocess.run(["ss", "-ulpn"], capture_output=True, text=True, timeout=20).stdout
    except (OSError, subprocess.TimeoutExpired) as exc:
        ss = f"ss failed: {exc}"
    text.append(f"ss -ulpn, ports {lo}-{hi}:")
    for line in ss.splitlines():
        m = re.search(r":(\d+)\s", line)
        if m and lo <= int(m.group(1)) <= hi:
            text.append("  " + " ".join(line.split()))
    for name, pid in sorted(launch.pids().items()):
        try:
            maps = Path(f"/proc/{pid}/maps").read_text()
        except OSError:
            continue
        shm = sorted({ln.split()[-1] for ln in maps.splitlines() if "/dev/shm/" in ln})
        text.append(f"{name} (pid {pid}) maps {len(shm)} /dev/shm files: {shm}")
    shm_names = sorted(n for n in os.listdir("/dev/shm") if "fastdds" in n)
    text.append(f"/dev/shm: {len(shm_names)} fastdds files")
    out.write_text("\n".join(text) + "\n")
    return probe_lines


class Hog:
    """One spinning process per core, started and stopped by the benchmark."""

    def __init__(self, n: int) -> None:
        self.procs = [subprocess.Popen([sys.executable, "-c", "while True: pass"],
                                       stdin=subprocess.DEVNULL) for _ in range(n)]

    def stop(self) -> None:
        for p in self.procs:
            p.kill()
        for p in self.procs:
            p.wait()


def key_lines(lines: list[str], limit: int = 25) -> list[str]:
    keys = [ln for ln in lines if KEY_RE.search(ln)]
    return (keys[:limit - 5] + keys[-5:]) if len(keys) > limit else keys


def _interrupt(_signum, _frame) -> None:
    raise KeyboardInterrupt


def main() -> int:
    # SIGINT and SIGTERM stop the benchmark cleanly (current launch, CPU hog), also when it was
    # started in the background, where the shell leaves SIGINT ignored.
    signal.signal(signal.SIGINT, _interrupt)
    signal.signal(signal.SIGTERM, _interrupt)
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=200, help="launches (default 200)")
    ap.add_argument("--kill-every", type=int, default=20, metavar="K",
                    help="SIGKILL every K-th launch (default 20; 0: never)")
    ap.add_argument("--kill-window", type=float, nargs=2, default=(2.0, 8.0),
                    metavar=("MIN", "MAX"),
                    help="wall s after the launch at which a killed launch is SIGKILLed")
    ap.add_argument("--timeout", type=float, default=120.0, help="wall s after which it is hung")
    ap.add_argument("--no-load", action="store_true", help="no CPU hog")
    ap.add_argument("--domain", type=int, default=int(os.environ.get("ROS_DOMAIN_ID", "81")))
    ap.add_argument("--duration", type=float, default=1.0, help="plant duration_s, simulated s")
    ap.add_argument("--probe", action="store_true", help="collect evidence from a hung launch")
    ap.add_argument("--stop-after-hangs", type=int, default=0, metavar="N",
                    help="stop after N hangs (default 0: never)")
    ap.add_argument("--keep", type=Path, help="folder for the outputs (default: a temp folder)")
    ap.add_argument("--env", action="append", default=[], metavar="NAME=VALUE",
                    help="extra environment of the launches, e.g. "
                         "FASTDDS_BUILTIN_TRANSPORTS=UDPv4")
    ap.add_argument("--seed", type=int, default=1, help="seed of the kill times")
    args = ap.parse_args()

    keep = args.keep or Path(tempfile.mkdtemp(prefix="bench_bringup_"))
    keep.mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(prefix="bench_bringup_runs_"))
    layer = work / "duration.yaml"
    layer.write_text(f"plant:\n  ros__parameters:\n    duration_s: {args.duration}\n")
    env = dict(os.environ)
    env["ROS_DOMAIN_ID"] = str(args.domain)
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    env.setdefault("AMENT_PREFIX_PATH", sys.prefix)
    env.update(PYTHONUNBUFFERED="1", RCUTILS_LOGGING_BUFFERED_STREAM="0")
    for item in args.env:
        name, _, value = item.partition("=")
        env[name] = value
    rng = random.Random(args.seed)
    shm_start = shm_count()
    extra = " ".join(args.env) or "-"
    print(f"bench_bringup: {args.runs} launches of {EXPERIMENT.name} (duration_s {args.duration}),"
          f" domain {args.domain}, {env['ROS_AUTOMATIC_DISCOVERY_RANGE']}, extra env {extra}",
          flush=True)
    print(f"  load: {'none' if args.no_load else f'{os.cpu_count()} spinning processes'}; "
          f"SIGKILL every {args.kill_every or 'never'}; timeout {args.timeout:g} s; "
          f"outputs in {keep}", flush=True)
    print(f"  /dev/shm fastdds_* files at the start: {shm_start}", flush=True)
    hog = None if args.no_load else Hog(os.cpu_count() or 2)
    outcomes: list[Outcome] = []
    current: Launch | None = None
    t_bench = time.monotonic()
    try:
        for i in range(1, args.runs + 1):
            kill_at = None
            if args.kill_every and i % args.kill_every == 0:
                kill_at = rng.uniform(*args.kill_window)
            mcap = work / f"run_{i:04d}.mcap"
            log = keep / f"run_{i:04d}.log"
            argv = [sys.executable, "-m", "ghv_ros.cli.main", "launch",
                    "--params", str(EXPERIMENT), "--params", str(layer), "--record", str(mcap)]
            current = Launch(argv, env, log)
            status, note = None, ""
            while status is None:
                rc = current.proc.poll()
                t = current.elapsed()
                if rc is not None:
                    status = "completed" if rc == 0 else "failed"
                elif kill_at is not None and t >= kill_at:
                    current.kill_group(signal.SIGKILL)
                    current.proc.wait()
                    status, note = "killed", f"SIGKILLed (group) at {t:.1f} s"
                elif t >= args.timeout:
                    status = "hung"
                    if args.probe:
                        ev = keep / f"run_{i:04d}.evidence.txt"
                        collect_evidence(current, env, args.domain, ev)
                        note = f"evidence in {ev}"
                    current.stop()
                else:
                    time.sleep(0.05)
            current._reader.join(timeout=5.0)
            wall = current.elapsed()
            lines = [ln for _, ln in current.lines]
            bringup, how = current.bringup()
            out = Outcome(i, status, current.proc.returncode, wall, bringup, how, lines, note)
            outcomes.append(out)
            current = None
            if status in ("completed", "killed") and not out.flags():
                log.unlink(missing_ok=True)
            for f in work.glob(f"run_{i:04d}*"):
                if status in ("completed", "killed") or f.suffix == ".mcap":
                    shutil.rmtree(f, ignore_errors=True) if f.is_dir() else f.unlink()
            b = f"bring-up {bringup:6.2f} s ({how})" if bringup is not None else "no bring-up line"
            flags = "".join(f"  [{f}]" for f in out.flags())
            print(f"[{i:4d}/{args.runs}] {status:9s} rc {str(out.rc):>4s}  wall {wall:6.1f} s  {b}"
                  f"  shm {shm_count()}{flags}" + (f"  {note}" if note else ""), flush=True)
            if status == "hung" and args.stop_after_hangs and \
                    sum(o.status == "hung" for o in outcomes) >= args.stop_after_hangs:
                print(f"stopping after {args.stop_after_hangs} hang(s)", flush=True)
                break
    except KeyboardInterrupt:
        print("interrupted", flush=True)
    finally:
        if current is not None:
            current.stop(grace=5.0)
        if hog is not None:
            hog.stop()
        shutil.rmtree(work, ignore_errors=True)

    done = [o for o in outcomes if o.status == "completed"]
    print(f"\n{len(outcomes)} launches in {(time.monotonic() - t_bench) / 60:.1f} min: "
          f"{len(done)} completed, {sum(o.status == 'hung' for o in outcomes)} hung, "
          f"{sum(o.status == 'failed' for o in outcomes)} failed, "
          f"{sum(o.status == 'killed' for o in outcomes)} SIGKILLed on purpose")
    for o in outcomes:
        if o.status in ("hung", "failed"):
            print(f"--- launch {o.index}: {o.status} (rc {o.rc}, {o.wall_s:.1f} s) {o.note}")
            for ln in key_lines(o.lines):
                print("    " + ln[:300])
    for name in FLAGS:
        hit = [o.index for o in outcomes if name in o.flags()]
        print(f"launches with a {name!r} line: {len(hit)} {hit if hit else ''}")
    times = [o.bringup_s for o in done if o.bringup_s is not None]
    if times:
        print(f"bring-up of the completed launches ({len(times)}): "
              f"p50 {percentile(times, 50):.2f} s, p99 {percentile(times, 99):.2f} s, "
              f"max {max(times):.2f} s")
    print(f"/dev/shm fastdds_* files: {shm_start} at the start, {shm_count()} at the end")
    return 1 if any(o.status in ("hung", "failed") for o in outcomes) else 0


if __name__ == "__main__":
    raise SystemExit(main())
