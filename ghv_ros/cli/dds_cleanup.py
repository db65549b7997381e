"""Remove the Fast DDS shared-memory files that killed processes leave in /dev/shm.

Every DDS participant with the shared-memory transport (the Fast DDS default, see
docs/design/dds_transport.md) creates a segment ``/dev/shm/fastdds_<id>`` and ports
``fastdds_port<N>`` with their lock files (``_el``, ``_sl``) and mutex (``sem.*_mutex``); a
process that exits removes its own, a process killed with SIGKILL cannot, and its files stay
until the next reboot. Fast DDS's ``fastdds shm clean`` removes the files whose lock no live
process holds and keeps the others (every live participant's, any user's).

That tool finds a port by its lock file, and a port can lose its lock file but not the port: a
live peer that sends to a dead participant's port re-opens it, port and mutex, with no lock
file (only the port's listener holds one). :func:`clean_orphan_ports` removes such a port of
this user when no live process maps it or its mutex (/proc/<pid>/maps).

:func:`clean_shm` runs that tool, found next to this Python interpreter (the wheels install it
in the virtual environment's ``bin/``), bounded by a timeout, and never fails the caller: a
missing tool, a timeout or an error is one warning line. ``ghv launch`` calls it before it
starts the nodes and after they stopped, tools/test.sh before and after its test phases; by
hand: ``python -m ghv_ros.cli.dds_cleanup``. No ROS import.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

#: longest wait for the tool, s (it lists /dev/shm and tries one lock per file: well under 1 s)
TIMEOUT_S = 15.0
SHM = Path("/dev/shm")
_PORT = re.compile(r"fastdds_port\d{1,5}")
_COUNT = re.compile(r"(\d+) (ports in use|segments in use|zombie ports cleaned|"
                    r"zombie segments cleaned)")


@dataclass(frozen=True)
class ShmClean:
    """What one ``fastdds shm clean`` reported."""

    zombie_segments: int = 0
    zombie_ports: int = 0
    segments_in_use: int = 0
    ports_in_use: int = 0
    #: ports without a lock file that no live process mapped (:func:`clean_orphan_ports`)
    orphan_ports: int = 0

    def line(self, label: str) -> str:
        orphans = f" and {self.orphan_ports} without a lock file" if self.orphan_ports else ""
        return (f"{label} fastdds shm clean: removed {self.zombie_segments} segments and "
                f"{self.zombie_ports} ports{orphans} of dead processes from /dev/shm (in use: "
                f"{self.segments_in_use} segments, {self.ports_in_use} ports)")


def mapped_inodes(folder: Path = SHM) -> set[tuple[int, int]] | None:
    """(device, inode) of every file in ``folder`` that a readable process maps
    (/proc/<pid>/maps); None when /proc has no maps to read (not Linux)."""
    found: set[tuple[int, int]] = set()
    read_any = False
    for proc in Path("/proc").iterdir():
        if not proc.name.isdigit():
            continue
        try:
            text = (proc / "maps").read_text()
        except OSError:  # gone meanwhile, or another user's
            continue
        read_any = True
        for line in text.splitlines():
            fields = line.split(maxsplit=5)
            if len(fields) == 6 and fields[4] != "0" and fields[5].startswith(f"{folder}/"):
                major, minor = fields[3].split(":")
                found.add((os.makedev(int(major, 16), int(minor, 16)), int(fields[4])))
    return found if read_any else None


def clean_orphan_ports(shm: Path = SHM) -> int:
    """Remove each ``fastdds_port<N>`` of this user that has no lock file (``_el``, ``_sl``)
    and that no live process maps, with its ``sem.fastdds_port<N>_mutex`` unless that is
    mapped; returns how many ports it removed. Never raises."""
    try:
        names = set(os.listdir(shm))
    except OSError:
        return 0
    ports = [n for n in names if _PORT.fullmatch(n)
             and f"{n}_el" not in names and f"{n}_sl" not in names]
    if not ports:
        return 0
    mapped = mapped_inodes(shm)
    if mapped is None:
        return 0
    removed = 0
    for name in ports:
        files = [shm / name, shm / f"sem.{name}_mutex"]
        try:
            stats = [os.stat(f) for f in files if f.exists()]
        except OSError:
            continue
        if any(st.st_uid != os.getuid() or (st.st_dev, st.st_ino) in mapped for st in stats):
            continue
        if (shm / f"{name}_el").exists() or (shm / f"{name}_sl").exists():
            continue  # a listener opened it meanwhile
        try:
            for f in files:
                f.unlink(missing_ok=True)
        except OSError:
            continue
        removed += 1
    return removed


def fastdds_tool() -> Path:
    """The ``fastdds`` tool next to this interpreter (it may not exist)."""
    return Path(sys.executable).parent / "fastdds"


def clean_shm(label: str = "[ghv]", timeout_s: float = TIMEOUT_S, quiet: bool = True,
              stream=None) -> ShmClean | None:
    """Run ``fastdds shm clean`` and :func:`clean_orphan_ports`; returns the counts, or None
    when the tool could not run.

    Prints one line on ``stream`` (default stderr) when it removed something (always unless
    ``quiet``), or one warning line when the tool is missing, timed out or failed; never raises.
    """
    out = sys.stderr if stream is None else stream
    tool = fastdds_tool()
    if not tool.is_file():
        print(f"{label} warning: {tool} not found; Fast DDS shared-memory files of killed "
              "processes are not cleaned", file=out, flush=True)
        return None
    env = dict(os.environ)
    # the tool is a shell script that runs `python3`: this interpreter's
    env["PATH"] = os.pathsep.join([str(tool.parent), env.get("PATH", "")])
    try:
        proc = subprocess.run([str(tool), "shm", "clean"], env=env, stdin=subprocess.DEVNULL,
                              capture_output=True, text=True, timeout=timeout_s)
    except subprocess.TimeoutExpired:
        print(f"{label} warning: `fastdds shm clean` did not finish within {timeout_s:g} s; "
              "skipped", file=out, flush=True)
        return None
    except OSError as exc:
        print(f"{label} warning: `fastdds shm clean` could not run: {exc}", file=out, flush=True)
        return None
    counts = {kind: int(n) for n, kind in _COUNT.findall(proc.stdout)}
    if proc.returncode != 0 or len(counts) < 4:
        tail = (proc.stderr.strip() or proc.stdout.strip()).splitlines()[-1:] or ["no output"]
        print(f"{label} warning: `fastdds shm clean` failed (exit {proc.returncode}): {tail[0]}",
              file=out, flush=True)
        return None
    result = ShmClean(zombie_segments=counts["zombie segments cleaned"],
                      zombie_ports=counts["zombie ports cleaned"],
                      segments_in_use=counts["segments in use"],
                      ports_in_use=counts["ports in use"],
                      orphan_ports=clean_orphan_ports())
    if not quiet or result.zombie_segments or result.zombie_ports or result.orphan_ports:
        print(result.line(label), file=out, flush=True)
    return result


def main(argv: list[str] | None = None) -> int:
    import argparse

    parser = argparse.ArgumentParser(prog="python -m ghv_ros.cli.dds_cleanup",
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--label", default="[ghv]", help="prefix of the printed line")
    args = parser.parse_args(argv)
    clean_shm(args.label, quiet=False)
    return 0  # never fails its caller


if __name__ == "__main__":
    raise SystemExit(main())
