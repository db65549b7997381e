"""Recordings are never lost or overwritten: the output path is checked before any node starts,
the recorder writes a temporary file and renames it onto the output only when it is finished,
a killed recorder's temporary file is finished by `ghv recover`, and `ghv bag` copies."""

from __future__ import annotations

import hashlib
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from mcap.reader import make_reader

from conftest import REPO, child_pids, duration_layer, launch_argv, processes_matching, wait_for
from ghv_ros.recording.mcap_writer import RunWriter
from ghv_ros.recording.output_path import (check_output_path, default_output_path, is_locked,
                                           open_partial, partial_path, publish)
from ghv_ros.recording.recover import recover, recover_run
from ghv_ros.recording.rosbag2 import copy_file, export_bag

E1 = REPO / "config/experiments/e01_tracking.yaml"
TOPIC = "/reference/command"


def ghv(*args, env=None, timeout=120):
    return subprocess.run([sys.executable, "-P", "-m", "ghv_ros.cli.main", *map(str, args)], env=env,
                          capture_output=True, text=True, timeout=timeout)


def digest(path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def summary_of(path):
    """The MCAP summary of a finished file; None for an unfinished or unreadable one."""
    try:
        with open(path, "rb") as f:
            return make_reader(f).get_summary()
    except Exception:  # noqa: BLE001 - an unfinished file may not even parse to the end
        return None


def message_count(path) -> int:
    with open(path, "rb") as f:
        return sum(1 for _ in make_reader(f).iter_messages())


def write_run(path, n: int = 50, overwrite: bool = False) -> Path:
    """A small finished MCAP file of ``n`` reference commands (CDR bytes, as the recorder gets)."""
    from ghv_msgs.msg import ReferenceCommand
    from rclpy.serialization import serialize_message

    w = RunWriter(str(path), chunk_size=2048, overwrite=overwrite)
    w.add_channel(TOPIC, "ghv_msgs/msg/ReferenceCommand")
    for k in range(n):
        msg = ReferenceCommand()
        msg.header.stamp.nanosec = k * 10_000_000
        w.write(TOPIC, serialize_message(msg), k * 10_000_000)
    w.finish()
    return Path(path)


KILLED_WRITER = r"""
import os, signal, sys
from ghv_msgs.msg import ReferenceCommand
from rclpy.serialization import serialize_message
from ghv_ros.recording.mcap_writer import RunWriter
w = RunWriter(sys.argv[1], chunk_size=2048, overwrite=sys.argv[3] == "overwrite")
w.add_channel("/reference/command", "ghv_msgs/msg/ReferenceCommand")
w.add_metadata("ghv_ros", {"version": "test"})
for k in range(int(sys.argv[2])):
    msg = ReferenceCommand()
    msg.header.stamp.nanosec = k * 10_000_000
    msg.alpha = 1e-3 * k
    w.write("/reference/command", serialize_message(msg), k * 10_000_000)
os.kill(os.getpid(), signal.SIGKILL)
"""


def killed_writer(path, n: int = 3000, overwrite: bool = False) -> Path:
    """A real writer process killed (SIGKILL) in the middle of a run of ``n`` messages to
    ``path``; returns the temporary file it leaves."""
    before = Path(path).read_bytes() if Path(path).exists() else None
    r = subprocess.run([sys.executable, "-P", "-c", KILLED_WRITER, str(path), str(n),
                        "overwrite" if overwrite else "-"], timeout=60)
    assert r.returncode == -signal.SIGKILL
    assert (Path(path).read_bytes() if Path(path).exists() else None) == before
    return partial_path(path)



# -- the output path (ROS-free) -------------------------------------------------------------------
def test_an_existing_file_is_refused_unless_overwrite(tmp_path):
    f = tmp_path / "x.mcap"
    f.write_bytes(b"old")
    with pytest.raises(ValueError) as exc:
        check_output_path(f, overwrite=False)
    assert str(exc.value) == f"{f} exists; --overwrite replaces it"
    assert check_output_path(f, overwrite=True) == f
    assert f.read_bytes() == b"old"


def test_paths_that_cannot_be_written_are_refused_with_the_reason(tmp_path, read_only_dir):
    a_file = tmp_path / "notes.txt"
    a_file.write_text("x")
    cases = {
        a_file / "x.mcap": f"{a_file} is a file, not a folder",
        a_file / "deeper" / "x.mcap": f"{a_file} is a file, not a folder",
        tmp_path: f"{tmp_path} is a folder",
        Path("/proc/x/y.mcap"): "cannot create the folder /proc/x",
        read_only_dir / "x.mcap": f"cannot write in the folder {read_only_dir}",
        read_only_dir / "sub" / "x.mcap": f"cannot create the folder {read_only_dir / 'sub'}",
        Path("/dev/null"): "/dev/null exists and is not a regular file",
    }
    for path, reason in cases.items():
        for overwrite in (False, True):
            with pytest.raises(ValueError) as exc:
                check_output_path(path, overwrite)
            text = str(exc.value)
            assert reason in text and str(path) in text and "\n" not in text, (path, text)
    assert not list(read_only_dir.iterdir())


def test_missing_folders_are_created(tmp_path):
    p = tmp_path / "a" / "b" / "run.mcap"
    assert check_output_path(p, overwrite=False) == p
    assert p.parent.is_dir() and not list(p.parent.iterdir())


def test_a_killed_recorders_temporary_file_is_refused_unless_overwrite(tmp_path):
    p = tmp_path / "x.mcap"
    partial_path(p).write_bytes(b"killed run")
    with pytest.raises(ValueError) as exc:
        check_output_path(p, overwrite=False)
    assert f"ghv recover {p}" in str(exc.value) and "--overwrite discards it" in str(exc.value)
    assert check_output_path(p, overwrite=True) == p


def test_a_temporary_file_held_by_a_running_writer_is_refused_even_with_overwrite(tmp_path):
    p = tmp_path / "x.mcap"
    held = open_partial(p, overwrite=False)
    try:
        assert is_locked(partial_path(p))
        for overwrite in (False, True):
            with pytest.raises(ValueError, match="being recorded now by another recorder"):
                check_output_path(p, overwrite)
            with pytest.raises(FileExistsError, match="being recorded now"):
                open_partial(p, overwrite=True)
        r = ghv("recover", p)
        assert r.returncode == 2 and "being recorded now" in r.stderr, r.stderr
        assert not p.exists()
    finally:
        held.close()
    assert not is_locked(partial_path(p))


def test_the_default_path_never_takes_an_existing_name(tmp_path):
    now = time.time()
    first = default_output_path(tmp_path, now)
    assert first.parent == tmp_path and first.name.startswith("run_") and first.suffix == ".mcap"
    first.write_bytes(b"a run")
    second = default_output_path(tmp_path, now)
    assert second.name == first.stem + "_2.mcap"
    partial_path(second).write_bytes(b"a killed run")
    assert default_output_path(tmp_path, now).name == first.stem + "_3.mcap"


# -- the writer: temporary file, rename when finished ---------------------------------------------
def test_the_writer_writes_the_temporary_file_and_renames_it_when_finished(tmp_path):
    p = tmp_path / "run.mcap"
    w = RunWriter(str(p), chunk_size=2048)
    assert Path(w.partial_path) == tmp_path / ".run.mcap.partial" and is_locked(w.partial_path)
    w.add_channel(TOPIC, "ghv_msgs/msg/ReferenceCommand")
    w.write(TOPIC, bytes(40), 0)
    assert not p.exists()
    w.finish()
    assert summary_of(p).statistics.message_count == 1
    assert not partial_path(p).exists()


def test_the_writer_refuses_an_existing_file_and_with_overwrite_keeps_it_until_finished(tmp_path):
    p = write_run(tmp_path / "run.mcap", n=5)
    before = digest(p)
    with pytest.raises(FileExistsError, match="exists"):
        RunWriter(str(p))
    assert digest(p) == before and not partial_path(p).exists()
    w = RunWriter(str(p), chunk_size=2048, overwrite=True)
    w.add_channel(TOPIC, "ghv_msgs/msg/ReferenceCommand")
    for k in range(200):
        w.write(TOPIC, bytes(40), k)
    assert digest(p) == before                        # intact while the new one is written
    w.finish()
    assert summary_of(p).statistics.message_count == 200 and not partial_path(p).exists()


def test_a_file_that_appears_during_the_run_is_not_replaced(tmp_path):
    p = tmp_path / "run.mcap"
    f = open_partial(p, overwrite=False)
    f.write(b"new run")
    p.write_bytes(b"someone else's file")
    with pytest.raises(FileExistsError, match="appeared while it was being written"):
        publish(f, partial_path(p), p, overwrite=False)
    assert p.read_bytes() == b"someone else's file"
    assert partial_path(p).read_bytes() == b"new run"


def test_a_discarded_writer_leaves_nothing(tmp_path):
    p = tmp_path / "run.mcap"
    RunWriter(str(p)).discard()
    assert not list(tmp_path.iterdir())


# -- ghv recover (real killed writer processes) ---------------------------------------------------
def test_recover_of_the_final_path_finishes_the_killed_run_and_takes_its_temporary_file(tmp_path):
    p = tmp_path / "run.mcap"
    temp = killed_writer(p)
    assert temp.stat().st_size > 10_000 and summary_of(temp) is None
    r = ghv("recover", p)
    assert r.returncode == 0, r.stderr
    n = message_count(p)
    assert 1000 < n < 3000, r.stdout                     # all but what was not yet written
    assert summary_of(p).statistics.message_count == n
    assert not temp.exists()
    with open(p, "rb") as f:
        stamps = [m.log_time for _, _, m in make_reader(f).iter_messages()]
        f.seek(0)
        assert [rec.name for rec in make_reader(f).iter_metadata()] == ["ghv_ros"]
    assert stamps == [k * 10_000_000 for k in range(n)]


def test_recover_with_two_paths_keeps_working_and_leaves_its_source(tmp_path):
    temp = killed_writer(tmp_path / "run.mcap")
    fixed = tmp_path / "fixed.mcap"
    r = ghv("recover", tmp_path / "run.mcap", fixed)     # the final path: its temporary file
    assert r.returncode == 0, r.stderr
    assert message_count(fixed) > 1000 and temp.exists()
    again = tmp_path / "again.mcap"
    r = ghv("recover", temp, again)                      # the temporary file named directly
    assert r.returncode == 0, r.stderr
    assert message_count(again) == message_count(fixed)
    finished = tmp_path / "copy.mcap"
    r = ghv("recover", fixed, finished)                  # a finished file: copied whole, once
    assert r.returncode == 0 and "damaged" not in r.stdout, r.stdout + r.stderr
    assert summary_of(finished).statistics.message_count == message_count(fixed)
    assert len(summary_of(finished).channels) == 1


def test_recover_refuses_an_existing_output_unless_overwrite(tmp_path):
    p = write_run(tmp_path / "run.mcap", n=5)            # the finished run before the killed one
    before = digest(p)
    killed_writer(p, overwrite=True)
    assert digest(p) == before and partial_path(p).exists()
    r = ghv("recover", p)
    assert r.returncode == 2 and f"{p} exists; --overwrite replaces it" in r.stderr, r.stderr
    assert digest(p) == before and partial_path(p).exists()
    other = write_run(tmp_path / "other.mcap", n=3)
    r = ghv("recover", p, other)
    assert r.returncode == 2 and f"{other} exists; --overwrite replaces it" in r.stderr, r.stderr
    assert message_count(other) == 3
    r = ghv("recover", p, "--overwrite")
    assert r.returncode == 0, r.stderr
    assert message_count(p) > 1000 and not partial_path(p).exists()


@pytest.mark.parametrize("content", [None, b"", os.urandom(4096), b"\x89MCAP0\r\n"])
def test_recover_of_nothing_fails_in_one_line_and_leaves_no_output(tmp_path, content):
    broken = tmp_path / "broken.mcap"
    if content is not None:
        broken.write_bytes(content)
    fixed = tmp_path / "fixed.mcap"
    for args in ((broken, fixed), (broken,)):
        r = ghv("recover", *args)
        assert r.returncode == 2, r.stdout + r.stderr
        lines = r.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("ghv recover: "), r.stderr
        assert str(broken) in lines[0], r.stderr
        assert "Traceback" not in r.stderr
    left = sorted(p.name for p in tmp_path.iterdir())
    assert left == ([] if content is None else ["broken.mcap"])
    with pytest.raises(ValueError):
        recover(broken, fixed)
    with pytest.raises(ValueError):
        recover_run(fixed)


# -- ghv bag: a copy ------------------------------------------------------------------------------
def test_a_bag_is_a_copy_that_a_later_recording_to_its_source_does_not_change(tmp_path):
    run = write_run(tmp_path / "run.mcap", n=100)
    bag = export_bag(str(run), str(tmp_path / "bag"))
    copy = bag / "run_0.mcap"
    assert digest(copy) == digest(run)
    assert os.stat(copy).st_ino != os.stat(run).st_ino
    before = digest(copy)
    write_run(run, n=7, overwrite=True)
    assert message_count(run) == 7 and digest(copy) == before
    with open(run, "rb") as src, open(tmp_path / "plain", "xb") as dst:
        how = copy_file(src, dst)
    assert how in ("reflink", "copy") and digest(tmp_path / "plain") == digest(run)


def test_a_bag_of_a_missing_or_unreadable_source_leaves_no_folder(tmp_path):
    (tmp_path / "random.mcap").write_bytes(os.urandom(2048))
    (tmp_path / "empty.mcap").write_bytes(b"")
    killed_writer(tmp_path / "killed.mcap")
    sources = [tmp_path / "missing.mcap", tmp_path / "random.mcap", tmp_path / "empty.mcap",
               partial_path(tmp_path / "killed.mcap"), tmp_path]
    for src in sources:
        out = tmp_path / "bags" / src.name
        r = ghv("bag", src, out)
        assert r.returncode == 2 and str(src) in r.stderr and "Traceback" not in r.stderr, r.stderr
        assert len(r.stderr.strip().splitlines()) == 1, r.stderr
        assert not (tmp_path / "bags").exists()
    run = write_run(tmp_path / "run.mcap", n=3)
    for out, reason in ((tmp_path / "random.mcap" / "bag", "a parent of it is a file"),
                        (Path("/proc/x/bag"), "cannot write in /proc/x")):
        r = ghv("bag", run, out)
        assert r.returncode == 2 and reason in r.stderr and "Traceback" not in r.stderr, r.stderr
    assert not list(tmp_path.rglob(".bag.*"))                    # no half-built bag either


# -- ghv launch (real processes) ------------------------------------------------------------------
def assert_refused_before_any_node(r, marker: str, *words: str) -> None:
    assert r.returncode == 2, r.stdout[-2000:] + r.stderr[-2000:]
    assert all(w in r.stderr for w in words), r.stderr
    assert "Traceback" not in r.stderr and "started" not in r.stdout, r.stdout + r.stderr
    assert len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert not processes_matching(marker)


def test_launch_onto_an_existing_file_is_refused_before_any_node_starts(ros_env, tmp_path):
    existing = tmp_path / "old.mcap"
    existing.write_bytes(os.urandom(10_000))
    before = digest(existing)
    r = subprocess.run(launch_argv([E1, duration_layer(tmp_path, 1.0)], existing), env=ros_env,
                       capture_output=True, text=True, timeout=120)
    assert_refused_before_any_node(r, str(tmp_path), str(existing), "--overwrite replaces it")
    assert digest(existing) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["duration.yaml", "old.mcap"]



def test_the_recorder_node_refuses_an_existing_output_unless_overwrite(ros_env, tmp_path):
    existing = tmp_path / "old.mcap"
    existing.write_bytes(b"old run")
    r = subprocess.run(["recorder", "--ros-args", "-p", f"output:={existing}"], env=ros_env,
                       capture_output=True, text=True, timeout=60)
    out = r.stdout + r.stderr
    assert r.returncode == 2, out
    assert f"{existing} exists; parameter overwrite:=true replaces it" in out, out
    assert "Traceback" not in out
    assert existing.read_bytes() == b"old run" and not partial_path(existing).exists()


#: Longest wall time of one short `ghv launch` of E1: on this shared 2-core machine the nodes
#: took up to ~170 s to match and 45 s per simulated second at load average 12.
LAUNCH_TIMEOUT_S = 600.0


class Launch:
    """`ghv launch` of E1 (``seconds`` simulated) in the background, its output in a log file
    (never a pipe that could close under the nodes). ``stop()`` ends it and every node it
    started: SIGINT to the launcher, then SIGKILL to whatever is left."""

    def __init__(self, ros_env, tmp_path, record, seconds=1.0, extra=(), name="launch"):
        self.log = tmp_path / f"{name}.log"
        argv = launch_argv([E1, duration_layer(tmp_path, seconds)], record, list(extra))
        with open(self.log, "w") as out:
            self.proc = subprocess.Popen(argv, env=ros_env, stdout=out, stderr=subprocess.STDOUT,
                                         stdin=subprocess.DEVNULL)

    def output(self) -> str:
        return self.log.read_text(errors="replace")

    def wait(self, timeout: float = LAUNCH_TIMEOUT_S) -> int:
        try:
            return self.proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.stop()
            raise AssertionError(f"ghv launch did not end within {timeout} s:\n"
                                 f"{self.output()[-3000:]}") from None

    def stop(self) -> None:
        if self.proc.poll() is not None:
            return
        nodes = child_pids(self.proc.pid)
        self.proc.send_signal(signal.SIGINT)
        try:
            self.proc.wait(timeout=60)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        for pid in nodes.values():
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass


def test_overwrite_replaces_the_file_at_the_end_and_a_bag_copy_stays_unchanged(ros_env, tmp_path):
    run = tmp_path / "run.mcap"
    first_run = Launch(ros_env, tmp_path, run, name="first")
    assert first_run.wait() == 0, first_run.output()[-3000:]
    first = digest(run)
    assert summary_of(run).statistics.channel_message_counts
    assert not partial_path(run).exists()          # a clean run leaves no temporary file
    r = ghv("bag", run, tmp_path / "bag")
    assert r.returncode == 0, r.stderr
    bag_file = tmp_path / "bag" / "run_0.mcap"
    assert digest(bag_file) == first

    refused = subprocess.run(launch_argv([E1, duration_layer(tmp_path, 1.0)], run), env=ros_env,
                             capture_output=True, text=True, timeout=120)
    assert_refused_before_any_node(refused, str(tmp_path), str(run), "--overwrite")
    assert digest(run) == first

    second = Launch(ros_env, tmp_path, run, extra=["--overwrite"], name="second")
    try:
        # While the new run is recorded, the old file is intact beside its temporary file.
        wait_for(lambda: partial_path(run).exists() or second.proc.poll() is not None,
                 LAUNCH_TIMEOUT_S, what="the recorder's temporary file")
        assert second.proc.poll() is None and digest(run) == first, second.output()[-3000:]
        assert second.wait() == 0, second.output()[-3000:]
    finally:
        second.stop()
    assert digest(run) != first and summary_of(run) is not None   # the new, finished run
    assert not partial_path(run).exists()
    with open(run, "rb") as f:
        truth = [m.log_time for _, c, m in make_reader(f).iter_messages(topics=["/truth/state"])]
    assert truth == [k * 10_000_000 for k in range(101)]          # 1 s at 100 Hz, every instant
    assert digest(bag_file) == first                             # the bag is its own copy


def test_a_killed_recorder_leaves_its_temporary_file_and_recover_finishes_it(ros_env, tmp_path):
    chunks = tmp_path / "chunks.yaml"
    chunks.write_text("recorder:\n  ros__parameters:\n    chunk_size_kib: 16\n")
    run = tmp_path / "run.mcap"
    temp = partial_path(run)
    launch = Launch(ros_env, tmp_path, run, seconds=30.0, extra=["--params", str(chunks)])
    try:
        # several 16 KiB chunks written (the plant runs once the recorder is ready)
        wait_for(lambda: (temp.exists() and temp.stat().st_size > 100_000)
                 or launch.proc.poll() is not None, LAUNCH_TIMEOUT_S,
                 what=f"{temp} to grow past 100 kB")
        assert launch.proc.poll() is None, launch.output()[-3000:]
        os.kill(child_pids(launch.proc.pid)["recorder"], signal.SIGKILL)
        status = launch.wait(timeout=120)
    finally:
        launch.stop()
    out = launch.output()
    assert status not in (0, None), out[-3000:]
    assert "node 'recorder' died: killed by signal SIGKILL" in out, out[-3000:]
    wait_for(lambda: not processes_matching(str(tmp_path)), 10.0, what="no node left")
    assert temp.exists() and summary_of(temp) is None and not run.exists()
    r = ghv("recover", run)
    assert r.returncode == 0, r.stderr
    summary = summary_of(run)
    assert summary is not None and not temp.exists()
    with open(run, "rb") as f:
        truth = [m.log_time for _, c, m in make_reader(f).iter_messages(topics=["/truth/state"])]
    assert len(truth) > 50 and truth == [k * 10_000_000 for k in range(len(truth))]
    from ghv_ros.analysis.load import load_run

    assert len(load_run(str(run))["truth/state"]) == len(truth)     # readable by the analysis
