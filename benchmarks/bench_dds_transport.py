"""The Fast DDS transport of the graph: speed and what a SIGKILLed run leaves, per transport.

    source .venv/setup.bash; ROS_DOMAIN_ID=N python benchmarks/bench_dds_transport.py \
        [--seconds 22] [--rounds 2] [--transports DEFAULT UDPv4 SHM]

The three transports, as environments of every node (docs/design/dds_transport.md):

* ``DEFAULT``: what ``ghv launch`` gives, ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``: shared
  memory and UDPv4, discovery by unicast to 127.0.0.1 (rmw_fastrtps sets the transports itself
  here, so ``FASTDDS_BUILTIN_TRANSPORTS`` has no effect);
* ``UDPv4``: UDPv4 on the loopback interface only, no shared memory
  (``ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET`` with the profile ``fastdds_udp_loopback.xml``);
* ``SHM``: shared memory only, no socket at all (``SUBNET`` with
  ``FASTDDS_BUILTIN_TRANSPORTS=SHM``).

First a check of each: one participant's shared-memory files and the addresses of its UDP
sockets (``ss``). Then ``--rounds`` rounds, the transports interleaved in each, of
``benchmarks/bench_graph_floor.py --seconds S`` (the real-time factors of the middleware floor
and of the real recorded E3 graph). Last, per transport, a recorded graph that is SIGKILLed
after a few seconds of flight: the launcher is stopped first (SIGSTOP: it neither stops the
nodes nor cleans up), every node SIGKILLed, and the Fast DDS files of /dev/shm the nodes had
open or mapped and which are still there are counted, before and after ``fastdds shm clean``
(``ghv_ros.cli.dds_cleanup``). Use a domain id no other graph uses.
"""

from __future__ import annotations

import argparse
import os
import re
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SHM = Path("/dev/shm")
sys.path.insert(0, str(REPO))  # ghv_ros of this tree (dds_cleanup has no ROS import)

from ghv_ros.cli.dds_cleanup import clean_shm  # noqa: E402

_UNSET = ("FASTDDS_BUILTIN_TRANSPORTS", "FASTDDS_DEFAULT_PROFILES_FILE",
          "FASTRTPS_DEFAULT_PROFILES_FILE", "ROS_STATIC_PEERS")
TRANSPORTS: dict[str, dict[str, str]] = {
    "DEFAULT": {"ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST"},
    "UDPv4": {"ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET",
              "FASTDDS_DEFAULT_PROFILES_FILE": str(REPO / "benchmarks/fastdds_udp_loopback.xml")},
    "SHM": {"ROS_AUTOMATIC_DISCOVERY_RANGE": "SUBNET", "FASTDDS_BUILTIN_TRANSPORTS": "SHM"},
}
FLOOR = re.compile(r"floor graph .*?:\s+([\d.]+)x real time.*? ([\d.]+) ms CPU per instant")
GRAPH = re.compile(r"real graph .*?:\s+([\d.]+)x real time.*?; ([\d.]+) s CPU in all")


def environment(transport: str) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k not in _UNSET}
    env.update(TRANSPORTS[transport], PYTHONUNBUFFERED="1", RCUTILS_LOGGING_BUFFERED_STREAM="0")
    return env


def shm_files_of(pid: int) -> set[str]:
    """Fast DDS files of /dev/shm that process ``pid`` maps or has open."""
    names = set()
    try:
        for line in Path(f"/proc/{pid}/maps").read_text().splitlines():
            if "/dev/shm/" in line:
                names.add(line.split("/dev/shm/", 1)[1].split()[0])
        for fd in Path(f"/proc/{pid}/fd").iterdir():
            try:
                target = os.readlink(fd)
            except OSError:
                continue
            if target.startswith("/dev/shm/"):
                names.add(target[len("/dev/shm/"):])
    except OSError:
        pass
    return {n for n in names if "fast" in n}


def check(transport: str) -> str:
    """One participant under ``transport``: its shared-memory files and UDP socket addresses."""
    code = ("import rclpy; rclpy.init(); node = rclpy.create_node('transport_check'); "
            "rclpy.spin(node)")
    proc = subprocess.Popen([sys.executable, "-c", code], env=environment(transport),
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        time.sleep(4.0)
        files = shm_files_of(proc.pid)
        ss = subprocess.run(["ss", "-uanp"], capture_output=True, text=True).stdout
        udp = sorted({line.split()[3].rsplit(":", 1)[0] for line in ss.splitlines()
                      if f"pid={proc.pid}," in line})
    finally:
        proc.kill()
        proc.wait()
    return f"{len(files)} shared-memory files, UDP sockets on {udp or 'none'}"


def floor_and_graph(transport: str, seconds: float,
                    floor_only: bool = False) -> tuple[tuple | None, tuple | None, str]:
    """((floor real-time factor, its CPU ms per instant), (graph real-time factor, its CPU s,
    start-up included), the output if it failed)."""
    cmd = [sys.executable, str(REPO / "benchmarks/bench_graph_floor.py"),
           "--seconds", str(seconds)] + (["--skip-graph"] if floor_only else [])
    r = subprocess.run(cmd, env=environment(transport), cwd=REPO, capture_output=True, text=True,
                       timeout=3600)
    out = r.stdout + r.stderr
    floor, graph = FLOOR.search(out), GRAPH.search(out)
    return (tuple(map(float, floor.groups())) if floor else None,
            tuple(map(float, graph.groups())) if graph else None,
            out if r.returncode or not (floor and (graph or floor_only)) else "")


def child_pids(parent: int) -> list[int]:
    out = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                stat = (d / "stat").read_text()
            except OSError:
                continue
            if int(stat.rsplit(")", 1)[1].split()[1]) == parent:
                out.append(int(d.name))
    return out


def allocated(names) -> tuple[int, int]:
    """(files, bytes allocated) of those of ``names`` that exist."""
    n = size = 0
    for name in names:
        try:
            st = (SHM / name).stat()
        except OSError:
            continue
        n += 1
        size += st.st_blocks * 512
    return n, size


def killed_run(transport: str, experiment: str, fly_s: float) -> dict:
    """A recorded graph SIGKILLed after ``fly_s`` s of flight: its Fast DDS files left."""
    tmp = Path(tempfile.mkdtemp(prefix="bench_dds_transport_"))
    layer = tmp / "duration.yaml"
    layer.write_text("plant:\n  ros__parameters:\n    duration_s: 600.0\n")
    cmd = [sys.executable, "-m", "ghv_ros.cli.main", "launch", "--record", str(tmp / "run.mcap"),
           "--params", str(REPO / "config/experiments" / f"{experiment}.yaml"),
           "--params", str(layer)]
    launcher = subprocess.Popen(cmd, env=environment(transport), cwd=REPO,
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    ready = threading.Event()

    def drain() -> None:  # read all output, so that no node blocks on a full pipe
        for line in launcher.stdout:
            if "ready after" in line:
                ready.set()

    threading.Thread(target=drain, daemon=True).start()
    if not ready.wait(300.0):
        launcher.kill()
        raise SystemExit(f"{transport}: the recorder was not ready within 300 s")
    time.sleep(fly_s)
    launcher.send_signal(signal.SIGSTOP)
    nodes = child_pids(launcher.pid)
    files = set().union(*(shm_files_of(p) for p in nodes))
    for p in nodes:
        os.kill(p, signal.SIGKILL)
    time.sleep(1.0)
    launcher.kill()
    launcher.wait()
    left = allocated(files)
    clean_shm(label=f"  [{transport}]", quiet=False, stream=sys.stdout)
    return {"nodes": len(nodes), "files": len(files), "left": left,
            "after_clean": allocated(files)}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seconds", type=float, default=22.0, help="simulated s per run (default 22)")
    ap.add_argument("--rounds", type=int, default=2, help="rounds of the three (default 2)")
    ap.add_argument("--transports", nargs="+", choices=list(TRANSPORTS), default=list(TRANSPORTS))
    ap.add_argument("--experiment", default="e03_bfsc_beta6", help="of the SIGKILLed run")
    ap.add_argument("--skip-speed", action="store_true", help="only the checks and the leftovers")
    ap.add_argument("--floor-only", action="store_true",
                    help="bench_graph_floor.py --skip-graph: the middleware floor alone")
    ap.add_argument("--skip-leftovers", action="store_true", help="no SIGKILLed runs")
    args = ap.parse_args()
    print(f"ROS_DOMAIN_ID={os.environ.get('ROS_DOMAIN_ID', '0')}, load average "
          f"{os.getloadavg()[0]:.1f}", flush=True)
    for t in args.transports:
        print(f"  {t:8s} {check(t)}", flush=True)
    speed: dict[str, list[tuple]] = {t: [] for t in args.transports}
    for i in range(args.rounds if not args.skip_speed else 0):
        for t in args.transports:
            load = os.getloadavg()[0]
            floor, graph, failure = floor_and_graph(t, args.seconds, args.floor_only)
            speed[t].append((floor, graph, load))
            print(f"  round {i + 1} {t:8s} floor (x real time, CPU ms per instant) {floor}, "
                  f"graph (x real time, CPU s) {graph}; load average {load:.1f}", flush=True)
            if failure:
                print(failure[-3000:], flush=True)
    leftovers = {} if args.skip_leftovers else {
        t: killed_run(t, args.experiment, 3.0) for t in args.transports}

    def fmt(v, i):
        return "n/a" if v is None else f"{v[i]:.2f}"

    if not args.skip_speed:
        print(f"\n`bench_graph_floor.py --seconds {args.seconds:g}` per round (load average at "
              "its start):")
        print("| transport | floor, x real time | floor CPU, ms per instant "
              "| real graph (E3, recorded), x real time | real graph CPU, s | load average |")
        print("| --- | --- | --- | --- | --- | --- |")
        for t, rows in speed.items():
            cols = [", ".join(fmt(r[k], i) for r in rows) for k, i in ((0, 0), (0, 1), (1, 0),
                                                                        (1, 1))]
            print(f"| {t} | {' | '.join(cols)} | {', '.join(f'{r[2]:.1f}' for r in rows)} |")
    if not leftovers:
        return 0
    print(f"\nSIGKILLed recorded graph ({args.experiment}), the nodes' Fast DDS files in "
          "/dev/shm:")
    print("| transport | nodes | files in use | left after SIGKILL "
          "| left after fastdds shm clean |")
    print("| --- | --- | --- | --- | --- |")
    for t, r in leftovers.items():
        (n1, b1), (n2, b2) = r["left"], r["after_clean"]
        print(f"| {t} | {r['nodes']} | {r['files']} | {n1} files, {b1 / 2**20:.1f} MiB | "
              f"{n2} files, {b2 / 2**20:.2f} MiB |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
