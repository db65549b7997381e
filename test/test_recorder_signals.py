"""Recorder under signals: SIGTERM finishes a valid file; after SIGKILL the temporary file stays
and `ghv recover` restores it."""

import math
import signal
import subprocess

from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from conftest import wait_for
from ghv_ros.recording.output_path import partial_path


def decoded(path):
    with open(path, "rb") as f:
        return list(make_reader(f, decoder_factories=[DecoderFactory()]).iter_decoded_messages())


def _record(ros_env, node_processes, tmp_path, name):
    out = tmp_path / f"{name}.mcap"
    rec = node_processes(["recorder", "--ros-args", "-p", f"output:={out}", "-p", "topics:=[reference/command]", "-p", "chunk_size_kib:=16",
                          "-p", "graph.clock_mode:=realtime"], ros_env, f"rec_{name}")
    ref = node_processes(["reference", "--ros-args", "-p", "alpha.shape:=sinusoid", "-p", "alpha.amplitude_deg:=2.0",
                          "-p", "graph.reference_rate_hz:=500.0", "-p", "graph.clock_mode:=realtime"],
                         ros_env, f"ref_{name}")
    # Enough messages for several 16 KiB chunks (~250 B per message): wait on the size of the
    # file being written (the temporary file until the output is finished).
    temp = partial_path(out)
    wait_for(lambda: temp.exists() and temp.stat().st_size > 40_000, 120.0, what="recorder output")
    assert not out.exists()
    return out, rec, ref


def test_sigterm_gives_a_finished_file(ros_env, node_processes, tmp_path):
    out, rec, ref = _record(ros_env, node_processes, tmp_path, "term")
    rec.proc.send_signal(signal.SIGTERM)
    assert rec.proc.wait(timeout=30) == 0, rec.output()
    ref.interrupt()
    assert not partial_path(out).exists()
    with open(out, "rb") as f:
        summary = make_reader(f).get_summary()
    assert summary is not None and summary.statistics.message_count > 300
    msgs = decoded(out)
    assert len(msgs) == summary.statistics.message_count
    assert all(abs(m[3].alpha) <= math.radians(2.0) + 1e-12 for m in msgs)


def test_sigkill_file_is_recovered(ros_env, node_processes, tmp_path):
    out, rec, ref = _record(ros_env, node_processes, tmp_path, "kill")
    rec.proc.send_signal(signal.SIGKILL)
    rec.proc.wait(timeout=10)
    ref.interrupt()
    assert not out.exists()
    with open(partial_path(out), "rb") as f:  # unfinished: no readable summary
        try:
            summary = make_reader(f).get_summary()
        except Exception:  # noqa: BLE001 - a torn tail may not even parse
            summary = None
    assert summary is None
    fixed = tmp_path / "fixed.mcap"
    r = subprocess.run(["ghv", "recover", str(out), str(fixed)], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    msgs = decoded(fixed)
    assert len(msgs) > 300, r.stdout
    assert {m[1].topic for m in msgs} == {"/reference/command"}
    stamps = [m[2].log_time for m in msgs]
    assert stamps == sorted(stamps)
