"""What a SIGKILLed graph leaves in /dev/shm under each Fast DDS builtin transport.

    source .venv/setup.bash; ROS_DOMAIN_ID=N python benchmarks/dds_leftovers.py \
        [--transports DEFAULT UDPv4 SHM] [--experiment e03_bfsc_beta6]

For each value of ``FASTDDS_BUILTIN_TRANSPORTS`` it starts the recorded lockstep graph
(``ghv launch``, eight node processes), waits until the recorder is ready and the run has flown
for a few seconds, stops the launcher (SIGSTOP, so that it neither stops the nodes nor cleans
up), SIGKILLs every node, then the launcher, and counts the Fast DDS files of /dev/shm that
the nodes had open or mapped (``/proc/<pid>/maps`` and ``fd``: their own segments and ports and
the ports of their peers) which are still there: number and bytes allocated. Then it runs
``ghv_ros.cli.dds_cleanup.clean_shm`` (``fastdds shm clean``) and counts what is still left.
Use a domain id no other graph uses: only the graph's own files are counted.
"""

from __future__ import annotations

import argparse
import os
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
    tmp = Path(tempfile.mkdtemp(prefix="dds_leftovers_"))
    layer = tmp / "duration.yaml"
    layer.write_text("plant:\n  ros__parameters:\n    duration_s: 600.0\n")
    env = dict(os.environ, FASTDDS_BUILTIN_TRANSPORTS=transport, PYTHONUNBUFFERED="1",
               RCUTILS_LOGGING_BUFFERED_STREAM="0")
    env.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    cmd = [sys.executable, "-m", "ghv_ros.cli.main", "launch", "--record", str(tmp / "run.mcap"),
           "--params", str(REPO / "config/experiments" / f"{experiment}.yaml"),
           "--params", str(layer)]
    launcher = subprocess.Popen(cmd, env=env, cwd=REPO, stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, text=True)
    ready = threading.Event()

    def drain() -> None:  # read all output, so that no node blocks on a full pipe
        for line in launcher.stdout:
            if "ready after" in line:
                ready.set()

    threading.Thread(target=drain, daemon=True).start()
    if not ready.wait(180.0):
        launcher.kill()
        raise SystemExit(f"{transport}: the recorder was not ready within 180 s")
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
    clean_shm(label=f"[{transport}]", quiet=False, stream=sys.stdout)
    after_clean = allocated(files)
    return {"nodes": len(nodes), "files": len(files), "left": left, "after_clean": after_clean}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--transports", nargs="+", default=["DEFAULT", "UDPv4", "SHM"])
    ap.add_argument("--experiment", default="e03_bfsc_beta6")
    ap.add_argument("--fly-s", type=float, default=3.0, help="wall s of flight before the kill")
    args = ap.parse_args()
    rows = [(t, killed_run(t, args.experiment, args.fly_s)) for t in args.transports]
    print(f"\nSIGKILLed recorded graph ({args.experiment}), ROS_DOMAIN_ID="
          f"{os.environ.get('ROS_DOMAIN_ID', '0')}:")
    print("| FASTDDS_BUILTIN_TRANSPORTS | nodes | Fast DDS files in use | left after SIGKILL "
          "| left after fastdds shm clean |")
    print("| --- | --- | --- | --- | --- |")
    for t, r in rows:
        (n1, b1), (n2, b2) = r["left"], r["after_clean"]
        print(f"| {t} | {r['nodes']} | {r['files']} | {n1} files, {b1 / 2**20:.1f} MiB | "
              f"{n2} files, {b2 / 2**20:.2f} MiB |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
