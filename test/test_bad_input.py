"""Every bad input, through the real command line: one or two lines naming the culprit (file,
parameter, path, value) and what would be accepted, a documented exit status (2 for bad input, 1
for a trim outside the model, 3 for a run that was not flown), no Python traceback, no process
and no file left behind.

The cases: recordings that are not finished MCAP files, for every verb that reads one; the other
options of those verbs (replay window, compare labels, number options); parameter files (unknown
sections and keys, stage rates the schedule cannot represent, values with one meaning for
`ghv sim` and the nodes); trims outside the model and options of the other vehicle; output paths
the launcher cannot write; a missing input file and a malformed number for every verb; a bad
value for every node started on its own; a node's configuration error on the graph (the others
stop quietly) and SIGINT to the whole process group during the start-up. The parser itself is
tested against rcl in test_param_yaml.py."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from conftest import REPO, duration_layer, launch_argv, processes_matching, wait_for
from ghv_ros.recording.mcap_writer import RunWriter
from ghv_ros.recording.output_path import partial_path

E1 = REPO / "config/experiments/e01_tracking.yaml"


def ghv(*args, **kw):
    return subprocess.run(["ghv", *map(str, args)], capture_output=True, text=True, timeout=300, **kw)


def files_under(folder: Path) -> set[Path]:
    return {p for p in folder.rglob("*")}


def assert_clean_refusal(r, rc: int, words, marker: str | None = None, max_lines: int = 2) -> None:
    """Exit status ``rc``, every word of ``words`` in stderr, at most ``max_lines`` lines there, no
    traceback anywhere, and (with ``marker``, a path in every command line) no process left."""
    text = r.stdout + r.stderr
    assert r.returncode == rc, text[-3000:]
    assert "Traceback" not in text, text[-3000:]
    assert all(w in r.stderr for w in words), (words, r.stderr)
    assert len(r.stderr.strip().splitlines()) <= max_lines, r.stderr
    if marker is not None:
        wait_for(lambda: not processes_matching(marker), 10.0, what=f"no process with {marker} left")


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


# -- trims, parameter files, rates ------------------------------------------------------------------
def test_f16_trim_outside_the_model_is_refused_naming_each_limit():
    """A converged solution with inputs or angles outside the model is not a trim: exit 1, each
    limit named (throttle 0..1, alpha -10..45 deg of the tables, engine power 0..100 %)."""
    r = ghv("trim", "--vehicle", "f16", "--vt-fps", "100")
    assert r.returncode == 1, r.stdout + r.stderr
    assert "OUTSIDE the model's limits" in r.stdout
    for words in ("throttle 1.437 above its limit 1", "alpha_deg 77.72 above its limit 45",
                  "power_pct 195 above its limit 100"):
        assert words in r.stderr, r.stderr
    r = ghv("trim", "--vehicle", "f16", "--kind", "coordinated_turn", "--rate-dps", "20")
    assert r.returncode == 1 and "throttle 2.05 above its limit 1" in r.stderr, r.stdout + r.stderr


def test_trim_options_of_the_other_vehicle_are_refused():
    r = ghv("trim", "--vehicle", "f16", "--mach", "6")
    assert r.returncode == 2 and "--mach does not apply to --vehicle f16" in r.stderr, r.stderr
    r = ghv("trim", "--vehicle", "ghv", "--vt-fps", "700", "--kind", "pull_up")
    assert r.returncode == 2 and "--vt-fps, --kind do not apply to --vehicle ghv" in r.stderr, r.stderr
    r = ghv("trim", "--vehicle", "f16", "--rate-dps", "5")
    assert r.returncode == 2 and "not wings_level" in r.stderr, r.stderr
    r = ghv("trim", "--vehicle", "f16", "--vt-fps", "inf")
    assert r.returncode == 2 and "argument --vt-fps" in r.stderr and "Traceback" not in r.stderr


def test_a_typo_in_a_section_name_or_in_the_global_section_is_refused(tmp_path):
    """Every node ignores /** keys it does not declare, so the launcher checks them against the
    graph's global parameters, and the section names against the graph's nodes (exit 2, the
    file, the key and what is allowed)."""
    bad_key = tmp_path / "bad_key.yaml"
    bad_key.write_text("/**:\n  ros__parameters:\n    graph.velocity_ndi_rate_hzz: 2.5\n")
    bad_node = tmp_path / "bad_node.yaml"
    bad_node.write_text("velocity_nd:\n  ros__parameters:\n    law: tracking\n")
    for path, words in ((bad_key, ("graph.velocity_ndi_rate_hzz", "allowed there", "graph.velocity_ndi_rate_hz")),
                        (bad_node, ("velocity_nd", "names no node of the graph", "velocity_ndi"))):
        for verb in ("launch", "sim"):
            args = ("launch", "--params", str(path), "--no-record") if verb == "launch" else ("sim", str(path))
            r = ghv(*args)
            assert r.returncode == 2, (verb, r.stdout, r.stderr)
            assert str(path) in r.stderr and all(w in r.stderr for w in words), r.stderr
            assert "started" not in r.stdout


def test_a_stage_rate_without_a_whole_microsecond_period_is_refused_with_the_nearest_rates(tmp_path):
    """33 Hz has a period of 30303.03 µs, which the schedule (integer µs) cannot represent: `ghv
    sim` and `ghv launch` (before any node starts) refuse it naming file, key and the nearest
    rates that work; so does a node started on its own with the rate on its command line."""
    layer = tmp_path / "rate33.yaml"
    layer.write_text("/**:\n  ros__parameters:\n    graph.sensors_rate_hz: 33.0\n")
    words = (str(layer), "graph.sensors_rate_hz", "rate 33 Hz", "32 Hz and 40 Hz")
    for argv in (["sim", "config/experiments/e01_tracking.yaml", str(layer)],
                 ["launch", "--no-record", "--params", str(layer)]):
        r = subprocess.run(["ghv", *argv], capture_output=True, text=True, timeout=300, cwd=REPO)
        assert r.returncode == 2, r.stdout + r.stderr
        assert all(w in r.stderr for w in words) and "Traceback" not in r.stderr, r.stderr
        assert "started" not in r.stdout
    r = subprocess.run(["sensors", "--ros-args", "-p", "graph.sensors_rate_hz:=33.0"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2, r.stdout + r.stderr
    assert "graph.sensors_rate_hz" in r.stderr and "32 Hz and 40 Hz" in r.stderr and "Traceback" not in r.stderr


def test_one_meaning_for_a_value_in_ghv_sim_and_on_the_graph(tmp_path):
    """rcl types `3` as an integer and `.inf` as a double: the plant node refuses both for its
    double `duration_s` (an integer is not a double; inf is outside its range), and so does
    `ghv sim`, each naming the parameter; `1.0e12` is a double for both (YAML 1.1 would make it
    a string)."""
    for text, words in (("3", "write 3.0"), (".inf", "inf")):
        layer = tmp_path / f"duration_{text.strip('.')}.yaml"
        layer.write_text(f"plant:\n  ros__parameters:\n    duration_s: {text}\n")
        r = subprocess.run(["ghv", "sim", "config/experiments/e01_tracking.yaml", str(layer)],
                           capture_output=True, text=True, timeout=300, cwd=REPO)
        assert r.returncode == 2 and "duration_s" in r.stderr and words in r.stderr, r.stdout + r.stderr
        assert "Traceback" not in r.stderr
        r = subprocess.run(["plant", "--ros-args", "--params-file", str(layer)],
                           capture_output=True, text=True, timeout=120)
        assert r.returncode == 2 and "duration_s" in r.stderr and "Traceback" not in r.stderr, r.stdout + r.stderr
    layer = tmp_path / "big.yaml"
    layer.write_text("plant:\n  ros__parameters:\n    duration_s: 1.0e12\n")
    from ghv_ros.runtime.config_io import node_parameters

    assert node_parameters([str(layer)], "plant")["duration_s"] == 1.0e12



def test_a_chapter_7_law_on_the_other_vehicle_is_refused_before_any_node_starts(tmp_path):
    """The velocity node's ``sampled_data.vehicle`` and the plant's ``vehicle`` must agree (the law
    would read the other vehicle's state as its own): `ghv launch` refuses the mismatch before any
    node starts, `ghv sim` likewise, both naming the two parameters."""
    layer = tmp_path / "ghv_law.yaml"
    layer.write_text("velocity_ndi:\n  ros__parameters:\n    sampled_data.vehicle: ghv\n")
    e10 = str(REPO / "config/experiments/e10_f16_sampled_data_T0p4.yaml")
    for argv in (["launch", "--no-record", "--params", e10, "--params", str(layer)], ["sim", e10, str(layer)]):
        r = ghv(*argv)
        assert_clean_refusal(r, 2, ("'sampled_data.vehicle' of node 'velocity_ndi' = 'ghv'",
                                    "plant's 'vehicle' = 'ghv6dof'", "got 'f16'"))
        assert "started" not in r.stdout


# -- recover: nothing to recover is a failure ----------------------------------------------------
@pytest.mark.parametrize("content", [None, b"", b"\x89MCAP0\r\n"], ids=["missing", "empty", "magic only"])
def test_recover_of_nothing_recoverable_fails_and_writes_nothing(tmp_path, content):
    broken = tmp_path / "broken.mcap"
    if content is not None:
        broken.write_bytes(content)
    before = files_under(tmp_path)
    r = ghv("recover", broken, tmp_path / "fixed.mcap")
    assert_clean_refusal(r, 2, (str(broken),), max_lines=1)
    assert files_under(tmp_path) == before


def test_recover_of_random_bytes_fails_and_writes_nothing(tmp_path):
    broken = tmp_path / "random.mcap"
    broken.write_bytes(os.urandom(4096))
    r = ghv("recover", broken, tmp_path / "fixed.mcap")
    assert_clean_refusal(r, 2, (str(broken),), max_lines=1)
    assert files_under(tmp_path) == {broken}


# -- every verb: a missing input, an output it cannot write, a malformed number --------------------
def _verb_cases(tmp_path):
    """(argv after `ghv`, words the message must hold) of inputs every verb must refuse."""
    nope = tmp_path / "nope"
    return [
        (["sim", f"{nope}.yaml"], (f"{nope}.yaml", "does not exist")),
        (["sim", E1, "--save", "/proc/x/a.npz"], ("--save", "/proc/x/a.npz", "cannot create the folder /proc/x")),
        (["sim", E1, "--tuning-from", f"{nope}.mcap"], (f"{nope}.mcap", "does not exist")),
        (["launch", "--params", f"{nope}.yaml", "--no-record"], (f"{nope}.yaml", "does not exist")),
        (["launch", "--duration", "nan", "--no-record"], ("argument --duration", "allowed a finite number of seconds > 0")),
        (["launch", "--max-late-fraction", "2", "--no-record"], ("argument --max-late-fraction", "[0, 1]")),
        (["launch", "--netns", "plant", "--no-record"], ("--netns 'plant'", "NODE=NAMESPACE")),
        (["launch", "--analyze", "--no-record"], ("--analyze", "--no-record")),
        (["launch", "--rt-priority", "150", "--no-record"], ("--rt-priority 150", "1-99")),
        (["launch", "--background-nice", "20", "--no-record"], ("--background-nice", "0-19")),
        (["launch", "--background-nice", "low", "--no-record"], ("--background-nice", "0-19")),
        (["montecarlo", "e6", "--episodes", "0"], ("argument --episodes", ">= 1")),
        (["montecarlo", "e6", "--workers", "0"], ("argument --workers", ">= 1")),
        (["montecarlo", "e6", "--tf", "-1"], ("argument --tf", "> 0")),
        (["montecarlo", "e6", "--rows", "a,b"], ("argument --rows", "'a'")),
        (["montecarlo", "e6", "--out", "/proc/x/a.csv"], ("--out", "cannot create the folder /proc/x")),
        (["montecarlo", "e6", "--tables-only", "--out", f"{nope}.csv"], (f"{nope}.csv", "does not exist")),
        (["trim", "--altitude-ft", "x"], ("argument --altitude-ft", "allowed a finite number")),
        (["trim", "--mach", "9"], ("mach", "5.0 to 8.0")),
        (["analyze", f"{nope}.mcap"], (f"{nope}.mcap", "does not exist")),
        (["bag", f"{nope}.mcap", tmp_path / "bag"], (f"{nope}.mcap", "does not exist")),
        (["replay", f"{nope}.mcap"], (f"{nope}.mcap", "does not exist")),
    ]


def test_every_verb_refuses_a_missing_input_an_unwritable_output_and_a_malformed_number(tmp_path):
    cases = _verb_cases(tmp_path)
    assert {c[0][0] for c in cases} >= {"sim", "launch", "montecarlo", "trim", "analyze", "bag", "replay"}
    for argv, words in cases:
        before = files_under(tmp_path)
        r = ghv(*argv, cwd=REPO)
        assert_clean_refusal(r, 2, words, marker=str(tmp_path), max_lines=3)  # argparse: usage + error
        assert "started" not in r.stdout, (argv, r.stdout)
        assert files_under(tmp_path) == before, (argv, "a file was left behind")


def test_launch_without_the_node_executables_on_path_says_where_they_are(tmp_path):
    import shutil

    env = dict(os.environ, PATH="/usr/bin:/bin")
    r = subprocess.run([shutil.which("ghv"), "launch", "--no-record", "--duration", "0.1"], env=env,
                       capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert_clean_refusal(r, 2, ("not on PATH", "plant", "source .venv/setup.bash"))
    assert not list(tmp_path.iterdir())


# -- every node on its own: a bad value is refused by name ----------------------------------------
NODE_EXECUTABLES = ("plant", "sensors", "estimator", "position_ndi", "velocity_ndi", "unstart_monitor",
                    "reference", "recorder")


def test_every_node_refuses_a_bad_value_naming_the_parameter(tmp_path):
    """The classes of input the launcher checks in files, given to each node on its command line
    (one class per node, in turn): a choice outside its set, a number outside its range, a value
    of the wrong type."""
    bad = [("graph.clock_mode:=sometimes", ("graph.clock_mode", "lockstep", "realtime")),
           ("graph.sensors_rate_hz:=0.0", ("graph.sensors_rate_hz", "0.1")),
           ("graph.reference_rate_hz:=fast", ("graph.reference_rate_hz",))]
    for k, node in enumerate(NODE_EXECUTABLES):
        arg, words = bad[k % len(bad)]
        r = subprocess.run([node, "--ros-args", "-p", arg], capture_output=True, text=True, timeout=120,
                           cwd=tmp_path)
        text = r.stdout + r.stderr
        assert r.returncode == 2, (node, arg, text[-2000:])
        assert "Traceback" not in text and all(w in text for w in words), (node, arg, text[-2000:])
    assert not list(tmp_path.iterdir())


# -- the launcher's output paths --------------------------------------------------------------------
def test_launch_refuses_every_output_path_it_cannot_write_before_any_node_starts(tmp_path, read_only_dir):
    a_file = tmp_path / "README.md"
    a_file.write_text("not a folder")
    partial_path(tmp_path / "killed.mcap").write_bytes(b"left by a killed recorder")
    existing = tmp_path / "old.mcap"
    existing.write_bytes(b"an earlier run")
    short = duration_layer(tmp_path, 1.0)  # (every command line then names tmp_path)
    cases = [
        (a_file / "x.mcap", (f"{a_file} is a file, not a folder",)),
        (Path("/proc/x/y.mcap"), ("/proc/x/y.mcap", "cannot create the folder /proc/x")),
        (read_only_dir / "y.mcap", (f"cannot write in the folder {read_only_dir}",)),
        (read_only_dir / "sub" / "x.mcap", (f"cannot create the folder {read_only_dir / 'sub'}",)),
        (tmp_path, (f"{tmp_path} is a folder",)),
        (existing, ("--overwrite replaces it",)),
        (tmp_path / "killed.mcap", (f"ghv recover {tmp_path / 'killed.mcap'}", "--overwrite discards it")),
    ]
    before = files_under(tmp_path)
    for path, words in cases:
        r = subprocess.run(launch_argv([E1, short], path), capture_output=True, text=True, timeout=120)
        assert_clean_refusal(r, 2, (str(path), *words), marker=str(tmp_path), max_lines=1)
        assert "started" not in r.stdout, r.stdout
    assert files_under(tmp_path) == before and existing.read_bytes() == b"an earlier run"


# -- on the graph -------------------------------------------------------------------------------------
def test_a_node_refusing_its_configuration_stops_the_graph_quietly(ros_env, tmp_path):
    """A value only the node can check (the plant's disturbance pulses): that node's one line,
    the others stop without a traceback, exit status 2, no process and no recording left."""
    layer = tmp_path / "bad_pulse.yaml"
    layer.write_text('plant:\n  ros__parameters:\n    disturbance_pulses: "q force 1.0 1.0 1.0"\n')
    mcap = tmp_path / "run.mcap"
    r = subprocess.run(launch_argv([E1, layer], mcap), env=ros_env, capture_output=True, text=True, timeout=240)
    text = r.stdout + r.stderr
    assert r.returncode == 2, text[-3000:]
    assert "Traceback" not in text and "KeyboardInterrupt" not in text, text[-5000:]
    assert "parameter 'disturbance_pulses' of node 'plant'" in text and str(layer) in text, text[-3000:]
    assert "configuration error in node(s) plant" in r.stderr, r.stderr
    wait_for(lambda: not processes_matching(str(tmp_path)), 10.0, what="no node of the refused run left")
    assert not mcap.exists() and not partial_path(mcap).exists()


def test_sigint_during_pythons_own_start_up_is_held_until_the_node_can_stop_quietly(ros_env):
    """A node process as the launcher starts it (cli/launcher._child_setup) gets SIGINT before
    its interpreter has run any code of ours (Popen returns right after exec): the signal is held
    back and ends the node once its entry module has the handler, with one line and status 0."""
    from ghv_ros.cli.launcher import _child_setup

    exe = Path(sys.prefix) / "bin" / "sensors"
    proc = subprocess.Popen([str(exe)], env=ros_env, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, preexec_fn=_child_setup(None))
    try:
        proc.send_signal(signal.SIGINT)
        out, _ = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 0, out
    assert out.strip() == "[sensors] stopped by SIGINT while starting", out


def test_sigint_to_the_process_group_during_start_up_stops_every_node_quietly(ros_env, tmp_path):
    """Ctrl-C in a terminal signals the launcher and every node at once, here while the nodes
    are still importing: exit status 3 (the run was not flown), no traceback, nothing left."""
    mcap = tmp_path / "run.mcap"
    proc = subprocess.Popen(launch_argv([E1, duration_layer(tmp_path, 1.0)], mcap), env=ros_env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, start_new_session=True)
    try:
        deadline = time.monotonic() + 60.0
        while len(processes_matching(str(tmp_path))) < 9 and time.monotonic() < deadline:
            time.sleep(0.05)   # the launcher and its eight nodes exist
        time.sleep(0.5)
        os.killpg(proc.pid, signal.SIGINT)
        out, _ = proc.communicate(timeout=90)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    assert proc.returncode == 3, out[-3000:]
    assert "Traceback" not in out and "KeyboardInterrupt" not in out, out[-5000:]
    assert "verdict: INCOMPLETE" in out, out[-3000:]
    wait_for(lambda: not processes_matching(str(tmp_path)), 10.0, what="no node of the interrupted run left")
    assert not mcap.exists() and not partial_path(mcap).exists()
