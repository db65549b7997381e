"""Remove the Fast DDS shared-memory files that killed processes leave in /dev/shm.

Every DDS participant with the shared-memory transport (the Fast DDS default, see
docs/design/dds_transport.md) creates a segment ``/dev/shm/fastdds_<id>`` and ports
``fastdds_port<N>`` with their lock files (``_el``, ``_sl``) and mutex (``sem.*_mutex``); a
process that exits removes its own, a process killed with SIGKILL cannot, and its files stay
until the next reboot. Fast DDS's ``fastdds shm clean`` removes the files whose lock no live
process holds and keeps the others (every live participant's, any user's).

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
_COUNT = re.compile(r"(\d+) (ports in use|segments in use|zombie ports cleaned|"
                    r"zombie segments cleaned)")


@dataclass(frozen=True)
class ShmClean:
    """What one ``fastdds shm clean`` reported."""

    zombie_segments: int = 0
    zombie_ports: int = 0
    segments_in_use: int = 0
    ports_in_use: int = 0

    def line(self, label: str) -> str:
        return (f"{label} fastdds shm clean: removed {self.zombie_segments} segments and "
                f"{self.zombie_ports} ports of dead processes from /dev/shm (in use: "
                f"{self.segments_in_use} segments, {self.ports_in_use} ports)")


def fastdds_tool() -> Path:
    """The ``fastdds`` tool next to this interpreter (it may not exist)."""
    return Path(sys.executable).parent / "fastdds"


def clean_shm(label: str = "[ghv]", timeout_s: float = TIMEOUT_S, quiet: bool = True,
              stream=None) -> ShmClean | None:
    """Run ``fastdds shm clean``; returns its counts, or None when it could not run.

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
                      ports_in_use=counts["ports in use"])
    if not quiet or result.zombie_segments or result.zombie_ports:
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
