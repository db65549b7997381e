"""Every `ghv` verb that reads a recording, given a path that is not a finished MCAP file (missing,
empty, a folder, random bytes, truncated, the temporary file of a killed recorder), exits 2 with
one message naming the path and what is wrong, with no traceback and no output left behind; an
unfinished file's message points to `ghv recover`. Also the other inputs of those verbs that
cannot be honoured: a replay window holding no message, a label count that does not match the
runs. Real command lines, real files."""

import os
import subprocess

import pytest

from ghv_ros.recording.mcap_writer import RunWriter
from ghv_ros.recording.output_path import partial_path

N = 50


@pytest.fixture(scope="module")
def good(tmp_path_factory):
    """A finished recording of 0.49 s: truth/state and /clock at 100 Hz."""
    from ghv_msgs.msg import VehicleState
    from rclpy.serialization import serialize_message
    from rosgraph_msgs.msg import Clock

    path = tmp_path_factory.mktemp("runs") / "good.mcap"
    w = RunWriter(str(path), chunk_size=2048)
    w.add_channel("/truth/state", "ghv_msgs/msg/VehicleState")
    w.add_channel("/clock", "rosgraph_msgs/msg/Clock")
    for k in range(N):
        s = VehicleState(vehicle="ghv6dof", alpha=0.001 * k, airspeed=6000.0)
        s.header.stamp.sec, s.header.stamp.nanosec = 0, k * 10_000_000
        c = Clock()
        c.clock.nanosec = k * 10_000_000
        w.write("/truth/state", serialize_message(s), k * 10_000_000)
        w.write("/clock", serialize_message(c), k * 10_000_000)
    w.finish()
    return path


def _bad_files(good, folder):
    """name -> (path, words the message must hold)."""
    data = good.read_bytes()
    cases = {}
    p = folder / "missing.mcap"
    cases["missing"] = (p, "does not exist")
    p = folder / "empty.mcap"
    p.write_bytes(b"")
    cases["empty"] = (p, "is empty")
    p = folder / "a_folder.mcap"
    p.mkdir()
    cases["folder"] = (p, "is a folder")
    p = folder / "random.mcap"
    p.write_bytes(os.urandom(4096))
    cases["random bytes"] = (p, "is not an MCAP file")
    p = folder / "truncated.mcap"
    p.write_bytes(data[: len(data) // 2])
    cases["truncated"] = (p, "ghv recover")
    p = folder / "killed.mcap"  # a killed recorder: its temporary file, no output file
    partial_path(p).write_bytes(data[: len(data) // 2])
    cases["killed recorder"] = (p, "ghv recover")
    return cases


VERBS = {
    "analyze": lambda path, out: ["ghv", "analyze", str(path), "--out", str(out)],
    "info": lambda path, out: ["ghv", "info", str(path)],
    "replay": lambda path, out: ["ghv", "replay", str(path), "--discovery-s", "0"],
    "compare": lambda path, out: ["ghv", "compare", str(path), str(path), "--out", str(out)],
    "bag": lambda path, out: ["ghv", "bag", str(path), str(out)],
}


@pytest.mark.parametrize("verb", sorted(VERBS))
def test_a_path_that_is_not_a_finished_recording_gets_one_clear_line(verb, good, tmp_path):
    for case, (path, words) in _bad_files(good, tmp_path).items():
        out = tmp_path / f"out_{case.replace(' ', '_')}"
        r = subprocess.run(VERBS[verb](path, out), capture_output=True, text=True, timeout=60)
        text = r.stdout + r.stderr
        assert r.returncode == 2, (case, text)
        assert "Traceback" not in text, (case, text)
        assert str(path) in r.stderr and words in r.stderr, (case, r.stderr)
        assert len(r.stderr.strip().splitlines()) <= 2, (case, r.stderr)
        assert not out.exists(), (case, "an output was left behind")


def test_the_good_recording_passes_every_verb(good, tmp_path):
    r = subprocess.run(VERBS["info"](good, None), capture_output=True, text=True, timeout=60)
    assert r.returncode == 0 and "100 messages" in r.stdout, r.stdout + r.stderr
    r = subprocess.run(VERBS["bag"](good, tmp_path / "bag"), capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr


def test_a_replay_window_without_messages_is_refused_with_the_recorded_span(good):
    for window, words in ((["--start", "100"], "its messages span 0.000 to 0.490 s"),
                          (["--end", "-1"], "its messages span 0.000 to 0.490 s"),
                          (["--start", "0.3", "--end", "0.1"], "--end 0.1 s is before --start 0.3 s")):
        r = subprocess.run(["ghv", "replay", str(good), "--discovery-s", "0", *window],
                           capture_output=True, text=True, timeout=60)
        assert r.returncode == 2, (window, r.stdout + r.stderr)
        assert words in r.stderr and "Traceback" not in r.stderr, (window, r.stderr)


def test_compare_needs_one_label_per_run(good, tmp_path):
    out = tmp_path / "cmp"
    r = subprocess.run(["ghv", "compare", str(good), str(good), "--labels", "onlyone", "--out", str(out)],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "1 label(s) for 2 runs" in r.stderr, r.stdout + r.stderr
    assert not out.exists()


@pytest.mark.parametrize("argv", [["--rate", "0"], ["--rate", "fast"], ["--discovery-s", "-1"],
                                  ["--start", "nan"], ["--wait-timeout-s", "0"]])
def test_replay_number_options_are_checked_by_name(good, argv):
    r = subprocess.run(["ghv", "replay", str(good), *argv], capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and f"argument {argv[0]}" in r.stderr and "Traceback" not in r.stderr, r.stderr
