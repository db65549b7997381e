"""The `ghv` command line (console script on the venv's PATH)."""

import subprocess

from conftest import REPO


def ghv(*args):
    return subprocess.run(["ghv", *args], capture_output=True, text=True, timeout=300)


def test_trim_ghv_prints_the_trim_and_its_residual():
    r = ghv("trim", "--vehicle", "ghv", "--mach", "6", "--altitude-ft", "80000")
    assert r.returncode == 0, r.stderr
    assert "alpha = theta      = 2.39" in r.stdout
    residual = float(r.stdout.split("max |residual|     =")[1].split()[0])
    assert residual < 1e-6


def test_trim_f16_e10_condition():
    r = ghv("trim", "--vehicle", "f16", "--vt-fps", "750", "--altitude-ft", "20000", "--xcg", "0.25")
    assert r.returncode == 0, r.stderr
    assert "converged" in r.stdout and "throttle = 0.3301" in r.stdout


def test_out_of_range_trim_is_refused_with_the_range():
    r = ghv("trim", "--mach", "9")
    assert r.returncode == 2
    assert "mach" in r.stderr and "5.0 to 8.0" in r.stderr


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


def test_launch_refuses_a_missing_parameter_file(tmp_path):
    r = ghv("launch", "--params", str(tmp_path / "nope.yaml"))
    assert r.returncode == 2 and "nope.yaml" in r.stderr


def test_launch_refuses_an_rt_priority_outside_its_range_before_starting_any_node(tmp_path):
    r = ghv("launch", "--no-record", "--rt-priority", "150")
    assert r.returncode == 2 and "--rt-priority 150" in r.stderr and "1-99" in r.stderr
    assert "started" not in r.stdout


def test_launch_refuses_a_background_nice_outside_its_range_before_starting_any_node():
    for bad in ("20", "-1", "low"):
        r = ghv("launch", "--no-record", "--background-nice", bad)
        assert r.returncode == 2 and "--background-nice" in r.stderr and "0-19" in r.stderr, r.stderr
        assert "started" not in r.stdout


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
    from ghv_ros.components.config_io import node_parameters

    assert node_parameters([str(layer)], "plant")["duration_s"] == 1.0e12
