"""Fast DDS shared-memory files of killed processes: left in /dev/shm, removed by the cleanup.

A DDS participant owns its shared-memory segment and ports: it holds the lock of each one's
``_el`` file (an exclusive ``flock``, listed in /proc/locks with its pid), next to the segment
or port file itself and, for a port, a ``sem.<port>_mutex`` semaphore. A SIGKILLed process
cannot remove them. ``ghv_ros.cli.dds_cleanup.clean_shm`` (``fastdds shm clean``) removes the
files whose lock no live process holds. The tests count only the files of their own processes
(other users' live participants are never touched: their locks are held).
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from conftest import REPO, _next_domain, child_pids, duration_layer, launch_argv, wait_for
from ghv_ros.cli.dds_cleanup import clean_shm, fastdds_tool

SHM = Path("/dev/shm")
#: a bystander participant: a plain rclpy node that spins until killed
BYSTANDER = ("import rclpy; rclpy.init(); node = rclpy.create_node({name!r}); "
             "print('spinning', flush=True); rclpy.spin(node)")

pytestmark = pytest.mark.skipif(not fastdds_tool().is_file() or not SHM.is_dir(),
                                reason="no fastdds tool next to the interpreter or no /dev/shm")


def shm_owners() -> dict[str, int]:
    """{/dev/shm file: pid} of every Fast DDS file whose participant is alive: each lock file
    that a process holds a flock on (/proc/locks), with its segment or port and the port's
    mutex."""
    st = os.stat(SHM)
    dev = (os.major(st.st_dev), os.minor(st.st_dev))
    by_inode = {}
    for p in SHM.iterdir():
        if p.name.startswith("fastdds_"):
            try:
                by_inode[p.stat().st_ino] = p.name
            except OSError:  # removed meanwhile
                pass
    owners = {}
    for line in Path("/proc/locks").read_text().splitlines():
        fields = line.split()
        if "->" in fields or len(fields) < 6 or fields[1] != "FLOCK":
            continue
        major, minor, inode = fields[5].split(":")
        name = by_inode.get(int(inode))
        if (int(major, 16), int(minor, 16)) != dev or name is None:
            continue
        base = name[:-3] if name.endswith(("_el", "_sl")) else name
        for n in (name, base, f"sem.{base}_mutex"):
            if (SHM / n).exists():
                owners[n] = int(fields[4])
    return owners


def owned_shm_files(pid: int) -> set[str]:
    """The /dev/shm files of the participants of process ``pid``."""
    return {n for n, owner in shm_owners().items() if owner == pid}


def is_segment(name: str) -> bool:
    """A participant's segment (``fastdds_<id>``, a random id: never taken over by another
    process, unlike a port number, which a new participant may reuse once it is free)."""
    return not name.startswith(("fastdds_port", "sem.")) and not name.endswith(("_el", "_sl"))


def assert_removed_or_taken_over(files, what: str) -> None:
    """Each of ``files`` is gone, or a port that a live process now owns (any user's
    participant may reuse a port number the dead one freed)."""
    owners = shm_owners()
    left = {n: owners.get(n) for n in existing(files)}
    stray = sorted(n for n, owner in left.items() if owner is None or is_segment(n))
    assert not stray, f"{what}: files of the dead participant left: {stray}"


def existing(names) -> set[str]:
    return {n for n in names if (SHM / n).exists()}


def _bystander(env: dict, name: str, node_processes):
    """A participant on a domain of its own: it never talks to the test's other participants
    (a live peer that sends to a dead one re-creates the dead one's port file, without a lock
    file, until the dead one's lease expires: a leftover that is not the dead process's)."""
    env = dict(env, ROS_DOMAIN_ID=str(_next_domain()))
    proc = node_processes([sys.executable, "-P", "-c", BYSTANDER.format(name=name)], env, name)
    wait_for(lambda: owned_shm_files(proc.proc.pid), 60.0,
             what=f"{name} (pid {proc.proc.pid}) to own Fast DDS shared-memory files "
                  "(is the shared-memory transport off?)")
    return proc


def test_cleanup_removes_the_files_of_a_sigkilled_participant_and_keeps_the_live_ones(
        ros_env, node_processes):
    victim = _bystander(ros_env, "victim", node_processes)
    survivor = _bystander(ros_env, "survivor", node_processes)
    victim_files = owned_shm_files(victim.proc.pid)
    survivor_files = owned_shm_files(survivor.proc.pid)
    assert victim_files and survivor_files and not victim_files & survivor_files, \
        (victim_files, survivor_files)

    victim.proc.send_signal(signal.SIGKILL)
    victim.proc.wait(timeout=10)
    segment = {n for n in victim_files if is_segment(n)}
    assert segment and existing(segment) == segment, \
        f"no segment of the SIGKILLed participant left in /dev/shm: {sorted(victim_files)}"

    result = clean_shm(label="[test]", timeout_s=60.0)
    assert result is not None, "fastdds shm clean did not run (see the warning above)"
    assert_removed_or_taken_over(victim_files, "clean_shm")
    assert existing(survivor_files) == survivor_files, \
        f"the cleanup removed files of a live participant: " \
        f"{sorted(survivor_files - existing(survivor_files))}"
    assert result.zombie_segments >= 1 and result.segments_in_use >= 1, result
    assert survivor.proc.poll() is None, f"the survivor died:\n{survivor.output()}"
    assert owned_shm_files(survivor.proc.pid) == survivor_files


def test_ghv_launch_removes_the_files_of_a_sigkilled_node(ros_env, node_processes, tmp_path):
    """A lockstep graph whose sensors node is SIGKILLed: the launcher stops the others and,
    after they stopped, removes the killed node's files; a live participant outside the graph
    keeps its own."""
    bystander = _bystander(ros_env, "bystander", node_processes)
    bystander_files = owned_shm_files(bystander.proc.pid)
    files = [REPO / "config/experiments/e01_tracking.yaml", duration_layer(tmp_path, 600.0)]
    launcher = subprocess.Popen(launch_argv(files, extra=["--no-record"]), env=ros_env,
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        pid = wait_for(lambda: child_pids(launcher.pid).get("sensors"), 60.0,
                       what="the launcher to start the sensors node")
        wait_for(lambda: owned_shm_files(pid), 120.0,
                 what="the sensors node to own Fast DDS shared-memory files")
        time.sleep(1.0)  # discovery opens more ports: take the set once it has settled
        sensors_files = owned_shm_files(pid)
        os.kill(pid, signal.SIGKILL)
        out, _ = launcher.communicate(timeout=120)
    finally:
        if launcher.poll() is None:
            launcher.kill()
            launcher.wait()
    # killed in the run, or while the graph was still being brought up
    assert ("node 'sensors' died: killed by signal SIGKILL" in out
            or "node sensors exited during the bring-up (killed by signal SIGKILL)" in out), out[-3000:]
    assert "fastdds shm clean: removed" in out, out[-3000:]
    assert_removed_or_taken_over(sensors_files, f"ghv launch\n{out[-2000:]}")
    assert existing(bystander_files) == bystander_files, \
        f"ghv launch removed a live participant's files: " \
        f"{sorted(bystander_files - existing(bystander_files))}"
    assert bystander.proc.poll() is None, f"the bystander died:\n{bystander.output()}"


def test_a_missing_tool_is_one_warning_line_and_no_failure(tmp_path):
    """An interpreter with no ``fastdds`` beside it (a link to this one in an empty folder)."""
    import ghv_ros

    (tmp_path / "bin").mkdir()
    python = tmp_path / "bin" / "python"
    python.symlink_to(sys.executable)
    env = dict(os.environ, PYTHONPATH=str(Path(ghv_ros.__file__).resolve().parents[1]))
    r = subprocess.run([str(python), "-P", "-m", "ghv_ros.cli.dds_cleanup", "--label", "[test]"],
                       env=env, capture_output=True, text=True, timeout=60)
    err = r.stderr.strip().splitlines()
    assert r.returncode == 0, r.stderr
    assert len(err) == 1 and err[0].startswith("[test] warning:") and "not found" in err[0], err


#: a process that maps a /dev/shm file, as a peer that sends to a port does, until killed
MAPPER = ("import mmap, sys, time; f = open(sys.argv[1], 'r+b'); m = mmap.mmap(f.fileno(), 0); "
          "print('mapped', flush=True); time.sleep(600)")


def _free_port_name() -> str:
    names = set(os.listdir(SHM))
    port = next(n for n in range(65535, 60000, -1) if not any(
        name.startswith(f"fastdds_port{n}") or name.startswith(f"sem.fastdds_port{n}_")
        for name in names))
    return f"fastdds_port{port}"


def test_a_port_without_lock_file_is_removed_once_no_live_process_maps_it():
    """A port re-opened by a peer after its listener died has its port and mutex files but no
    lock file, which ``fastdds shm clean`` cannot see; the clean-up removes it when no process
    maps it, and keeps it while one does."""
    from ghv_ros.cli.dds_cleanup import clean_orphan_ports

    port = _free_port_name()
    files = [SHM / port, SHM / f"sem.{port}_mutex"]
    for f in files:
        f.write_bytes(b"\0" * 4096)
    mapper = subprocess.Popen([sys.executable, "-P", "-c", MAPPER, str(files[0])],
                              stdout=subprocess.PIPE, text=True)
    try:
        assert mapper.stdout.readline().strip() == "mapped"
        clean_orphan_ports()
        assert all(f.exists() for f in files), \
            f"{port} was removed while a live process mapped it"
        mapper.kill()
        mapper.wait(timeout=10)
        assert clean_orphan_ports() >= 1
        assert not any(f.exists() for f in files), \
            f"{port}: {[f.name for f in files if f.exists()]} left after the clean-up"
    finally:
        if mapper.poll() is None:
            mapper.kill()
            mapper.wait()
        for f in files:
            f.unlink(missing_ok=True)
