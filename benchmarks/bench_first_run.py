"""The first main job of a fresh clone against its second: bring-up time and real-time factor.

    .venv/bin/python benchmarks/bench_first_run.py [--keep] [--source REPO] [-- SIL-ARGS...]

It clones the repository's committed HEAD (``--source``: another repository or commit-ish
``REPO@REV``) into a new temporary folder, runs the clone's ``tools/bootstrap.sh`` with every
cache cold (``XDG_CACHE_HOME`` a fresh folder of its own: pip's cache, numba's kernel cache,
matplotlib's font list; ``NUMBA_CACHE_DIR`` unset), then the clone's ``tools/sil.sh`` twice
(E4 on the node graph, recorded and analysed), and prints for each run

* **bring-up**: wall seconds from the launcher's ``[ghv] started N nodes`` line to the
  recorder's ``ready after`` line (every recorded stream matched its publisher; the plant's
  first advance follows at once), or the launcher's own ``[ghv] bring-up complete in X s``
  where it prints one;
* **real-time factor**: the plant's ``lockstep: X s simulated in Y s wall ... (Zx real time``;
* the numba cache files each run added (0 when the bootstrap compiled what the nodes load),

and the ratios first / second. Targets: the first run's real-time factor within 20 % of the
second's, and bring-up under 10 s. The DDS environment is the caller's (``ROS_DOMAIN_ID``;
``tools/sil.sh`` keeps discovery on this host). Output lines get a wall-time stamp as they
arrive, so the nodes' output is unbuffered here (``PYTHONUNBUFFERED``,
``RCUTILS_LOGGING_BUFFERED_STREAM=0``). Logs stay in the temporary folder with ``--keep``.
"""

from __future__ import annotations

import argparse
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
STARTED = re.compile(r"\[ghv\] started (\d+) nodes")
READY = re.compile(r"ready after ([\d.]+) s")
BRING_UP = re.compile(r"\[ghv\] bring-up complete in ([\d.]+) s")
LOCKSTEP = re.compile(r"lockstep: ([\d.]+) s simulated in ([\d.]+) s wall.*?\(([\d.]+)x real time")
#: the targets: first run's real-time factor at least this fraction of the second's; bring-up, s
RTF_RATIO_MIN = 0.8
BRING_UP_MAX_S = 10.0


@dataclass
class Run:
    status: int
    wall_s: float
    bring_up_s: float | None
    rtf: float | None
    simulated_s: float | None
    cache_files_added: int
    log: Path


def timed_lines(argv: list[str], cwd: Path, env: dict, log: Path, echo=None):
    """Run ``argv``; returns (status, wall s, [(seconds since start, line)]), the output (stdout
    and stderr together) also written to ``log``. ``echo(line)`` says which lines to print."""
    t0 = time.monotonic()
    lines = []
    with open(log, "w", encoding="utf-8") as out:
        proc = subprocess.Popen(argv, cwd=cwd, env=env, stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
        for raw in proc.stdout:
            t = time.monotonic() - t0
            line = raw.decode(errors="replace").rstrip("\n")
            lines.append((t, line))
            out.write(f"{t:9.3f} {line}\n")
            if echo is not None and echo(line):
                print(f"    {t:7.2f} s  {line[:150]}", flush=True)
        status = proc.wait()
    return status, time.monotonic() - t0, lines


def bring_up_s(lines) -> float | None:
    """The launcher's own bring-up time, else 'started N nodes' to the recorder's 'ready after'."""
    for _, line in lines:
        m = BRING_UP.search(line)
        if m:
            return float(m.group(1))
    started = next((t for t, line in lines if STARTED.search(line)), None)
    ready = next((t for t, line in lines if "recorder" in line and READY.search(line)), None)
    if started is None or ready is None:
        return None
    return ready - started


def real_time_factor(lines) -> tuple[float | None, float | None]:
    """(real-time factor, simulated s) of the plant's lockstep line."""
    for _, line in lines:
        m = LOCKSTEP.search(line)
        if m:
            return float(m.group(3)), float(m.group(1))
    return None, None


def count_files(path: Path) -> int:
    return sum(1 for p in path.rglob("*") if p.is_file()) if path.is_dir() else 0


def numba_folders(cache: Path) -> list[str]:
    """The kernel folders of numba's cache (``<fingerprint>/<dir>_<sha1 of the source dir>``)."""
    root = cache / "ghv_ros_numba"
    if not root.is_dir():
        return []
    return sorted(str(p.relative_to(root)) for p in root.glob("*/*") if p.is_dir())


def _show(line: str) -> bool:
    return bool(STARTED.search(line) or BRING_UP.search(line) or LOCKSTEP.search(line)
                or ("recorder" in line and READY.search(line)) or "error" in line.lower()
                or line.startswith("[bootstrap]") or line.startswith("[warm_cache]"))


def _num(v, fmt="{:.2f}") -> str:
    return "n/a" if v is None else fmt.format(v)


def report(runs: list[Run], boot_s: float, new_folders: list[str]) -> None:
    """The table of the two runs, the ratios first / second and the targets."""
    print("\n| run | exit | bring-up s | real-time factor | simulated s | sil.sh wall s "
          "| numba files added |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for i, r in enumerate(runs, 1):
        print(f"| {i} | {r.status} | {_num(r.bring_up_s)} | {_num(r.rtf)} | "
              f"{_num(r.simulated_s)} | {r.wall_s:.1f} | {r.cache_files_added} |")
    first, second = runs
    ratio_rtf = first.rtf / second.rtf if first.rtf and second.rtf else None
    ratio_up = (first.bring_up_s / second.bring_up_s
                if first.bring_up_s is not None and second.bring_up_s else None)
    print(f"\nfirst / second: real-time factor {_num(ratio_rtf, '{:.3f}')}, bring-up "
          f"{_num(ratio_up)}, sil.sh wall {first.wall_s / second.wall_s:.2f}; "
          f"bootstrap {boot_s:.0f} s")
    print(f"numba kernel folders the runs added to the bootstrap's: {new_folders or 'none'}")
    ok_rtf = ratio_rtf is not None and ratio_rtf >= RTF_RATIO_MIN
    ok_up = all(r.bring_up_s is not None and r.bring_up_s < BRING_UP_MAX_S for r in runs)
    print(f"targets: first run's real-time factor within {100 * (1 - RTF_RATIO_MIN):.0f} % of "
          f"the second's: {'met' if ok_rtf else 'MISSED'}; bring-up under "
          f"{BRING_UP_MAX_S:g} s: {'met' if ok_up else 'MISSED'}")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--source", default=str(REPO),
                    help="repository to clone, optionally REPO@REV (default: this one's HEAD)")
    ap.add_argument("--keep", action="store_true",
                    help="keep the temporary folder (clone, caches, logs)")
    ap.add_argument("sil_args", nargs="*", help="extra arguments of tools/sil.sh (after --)")
    args = ap.parse_args()

    src, _, rev = args.source.partition("@")
    tmp = Path(tempfile.mkdtemp(prefix="ghv_first_run_"))
    clone, cache = tmp / "clone", tmp / "cache"
    cache.mkdir()
    env = {k: v for k, v in os.environ.items()
           if k not in ("NUMBA_CACHE_DIR", "VIRTUAL_ENV", "PYTHONPATH", "AMENT_PREFIX_PATH")}
    # no virtual environment of the caller's on PATH: the clone's bootstrap finds Python itself
    env["PATH"] = os.pathsep.join(
        d for d in env.get("PATH", "").split(os.pathsep)
        if not (Path(d).name == "bin" and (Path(d).parent / "pyvenv.cfg").is_file()))
    env.update(XDG_CACHE_HOME=str(cache), PYTHONUNBUFFERED="1",
               RCUTILS_LOGGING_BUFFERED_STREAM="0")
    try:
        subprocess.run(["git", "clone", "--quiet", src, str(clone)], check=True)
        if rev:
            subprocess.run(["git", "-C", str(clone), "checkout", "--quiet", rev], check=True)
        head = subprocess.run(["git", "-C", str(clone), "log", "-1", "--format=%h %s"],
                              capture_output=True, text=True, check=True).stdout.strip()
        print(f"[bench_first_run] clone of {src} at {head[:80]}\n  in {clone}; "
              f"XDG_CACHE_HOME={cache}; ROS_DOMAIN_ID={env.get('ROS_DOMAIN_ID', '(unset: 0)')}",
              flush=True)
        numba_cache = cache / "ghv_ros_numba"

        print("[bench_first_run] bootstrap (every cache cold)", flush=True)
        boot_log = tmp / "bootstrap.log"
        status, boot_s, _ = timed_lines(
            ["bash", "tools/bootstrap.sh"], clone, env, boot_log,
            echo=lambda s: s.startswith(("[bootstrap]", "[warm_cache]")))
        if status != 0:
            print(f"[bench_first_run] the bootstrap failed (exit {status}); log {boot_log}")
            return 1
        folders_boot = numba_folders(cache)
        print(f"  bootstrap {boot_s:.0f} s; numba cache: {count_files(numba_cache)} files in "
              f"{len(folders_boot)} kernel folders", flush=True)

        runs: list[Run] = []
        for i in (1, 2):
            print(f"[bench_first_run] tools/sil.sh, run {i}", flush=True)
            before = count_files(numba_cache)
            log = tmp / f"sil_{i}.log"
            status, wall, lines = timed_lines(["bash", "tools/sil.sh", *args.sil_args], clone,
                                              env, log, echo=_show)
            rtf, simulated = real_time_factor(lines)
            runs.append(Run(status, wall, bring_up_s(lines), rtf, simulated,
                            count_files(numba_cache) - before, log))
        new_folders = sorted(set(numba_folders(cache)) - set(folders_boot))
        report(runs, boot_s, new_folders)
        if args.keep:
            print(f"logs: {tmp}")
        return 0 if all(r.status == 0 for r in runs) else 1
    finally:
        if not args.keep:
            shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
