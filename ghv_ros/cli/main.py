"""The `ghv` command: verbs in the manner of `ros2` (see README, "Command line")."""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from pathlib import Path

from ghv_ros.models.ghv.state import ALPHA, BETA, P, Q, R, VT
from ghv_ros.recording.output_path import check_output_path, default_output_path

NODES = ["plant", "sensors", "estimator", "position_ndi", "velocity_ndi", "unstart_monitor", "reference"]


def _default_params() -> str:
    """config/default.yaml: from the installed share directory, else from the source tree."""
    from ghv_ros.ament import ensure_ament_prefix_path

    ensure_ament_prefix_path()
    try:
        from ament_index_python.packages import get_package_share_directory

        path = Path(get_package_share_directory("ghv_ros")) / "config" / "default.yaml"
        if path.is_file():
            return str(path)
    except Exception:  # noqa: BLE001 - fall back to the source tree below
        pass
    return str(Path(__file__).resolve().parents[2] / "config" / "default.yaml")


def _yaml_sections(path: str) -> list[str]:
    from ghv_ros.runtime import param_yaml

    doc = param_yaml.load(path) or {}
    return list(doc) if isinstance(doc, dict) else []


#: ``ghv launch --background-nice`` default in lockstep: nodes nobody waits for (``graph.background_nodes``:
#: the recorder, with its ~1,100 wake-ups per simulated second, and the sensors when no stage reads
#: them) compete with the loop's chain on two cores; at a lower priority they run in the chain's idle
#: time. The plant keeps simulated time within recorder_lag_max_s of what the recorder has written of
#: every stream, so they lose nothing by running behind.
BACKGROUND_NICE_LOCKSTEP = 10


class _Parser(argparse.ArgumentParser):
    """argparse with a one-line error: what is wrong and where the usage is (the full usage of
    ``ghv launch`` is seven lines, which bury the one that matters)."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message} (usage: {self.prog} --help)\n")


def _number_option(convert, accepted, allowed: str):
    """An argparse type: ``convert(text)`` when ``accepted`` by it, else an error saying what is
    ``allowed``."""
    def parse(text: str):
        try:
            value = convert(text)
        except ValueError:
            value = None
        if value is None or not accepted(value):
            raise argparse.ArgumentTypeError(f"{text!r}: allowed {allowed}")
        return value
    return parse


_niceness = _number_option(int, lambda v: 0 <= v <= 19, "0-19 (niceness; higher runs later)")
_positive_seconds = _number_option(float, lambda v: 0 < v < float("inf"), "a finite number of seconds > 0")
_fraction = _number_option(float, lambda v: 0.0 <= v <= 1.0, "a fraction in [0, 1]")
_finite_seconds = _number_option(float, math.isfinite, "a finite number of seconds")
_nonnegative_seconds = _number_option(float, lambda v: 0 <= v < float("inf"), "a finite number of seconds >= 0")
_rate = _number_option(float, lambda v: v > 0, "a rate factor > 0 (inf: unpaced)")
_finite = _number_option(float, math.isfinite, "a finite number")
_positive_int = _number_option(int, lambda v: v >= 1, "a whole number >= 1")


def _finite_list(text: str) -> tuple[float, ...]:
    """An argparse type: comma-separated finite numbers."""
    values = tuple(_finite(v.strip()) for v in text.split(",") if v.strip())
    if not values:
        raise argparse.ArgumentTypeError(f"{text!r}: allowed finite numbers, comma-separated")
    return values


def _duration_layer(seconds: float) -> str:
    """A parameter file (in a temporary folder) setting the plant's duration_s, layered last."""
    import tempfile

    import atexit
    import shutil

    folder = Path(tempfile.mkdtemp(prefix="ghv_launch_"))
    atexit.register(shutil.rmtree, folder, True)  # the recorder stores the file's text in the run
    path = folder / "duration.yaml"
    path.write_text(f"# ghv launch --duration {seconds:g}\nplant:\n  ros__parameters:\n    duration_s: {float(seconds)!r}\n")
    return str(path)


def _background_nice(args: argparse.Namespace, plant_params: dict) -> int:
    """The background nodes' niceness: --background-nice, else BACKGROUND_NICE_LOCKSTEP in lockstep
    and 0 in realtime (paced: a node behind could only lose samples, nothing waits for it)."""
    if args.background_nice is not None:
        return args.background_nice
    mode = plant_params.get("graph.clock_mode", "lockstep")
    return BACKGROUND_NICE_LOCKSTEP if mode == "lockstep" else 0


def cmd_launch(args: argparse.Namespace) -> int:
    from ghv_ros.cli.launcher import Launcher, NodeSpec

    if args.analyze and args.no_record:
        print("ghv launch: --analyze analyses the recording; it cannot go with --no-record", file=sys.stderr)
        return 2
    # Experiment files are layered on the graph's base parameters (config/default.yaml).
    params = [_default_params()] + [f for f in (args.params or []) if Path(f).resolve() != Path(_default_params()).resolve()]
    for f in params:
        if not Path(f).is_file():
            print(f"ghv launch: parameter file {f} does not exist", file=sys.stderr)
            return 2
    if args.duration is not None:
        params.append(_duration_layer(args.duration))
    from ghv_ros.runtime.config_io import check_parameter_files, node_parameters

    try:
        # Before any process starts: structure, value types and /** keys of every file (each
        # node checks its own keys and ranges when it starts, and the launcher then stops the
        # others).
        check_parameter_files(params, NODES + ["recorder", "launcher"])
        launcher_params = node_parameters(params, "launcher", wildcard=False)
    except ValueError as exc:
        print(f"ghv launch: {exc}", file=sys.stderr)
        return 2
    where = ", ".join(f for f in params if "launcher" in _yaml_sections(f)) or "?"
    extra = sorted(set(launcher_params) - {"nodes"})
    if extra:
        print(f"ghv launch: the 'launcher' section (in {where}) has no parameter(s) {extra}; its only "
              "parameter is 'nodes'", file=sys.stderr)
        return 2
    chosen = launcher_params.get("nodes", NODES)
    unknown = [n for n in chosen if n not in NODES] if isinstance(chosen, list) else chosen
    if unknown or "plant" not in chosen:
        print(f"ghv launch: 'launcher: nodes' (in {where}) must name the plant and only "
              f"nodes of {NODES}; got {chosen}" + (f" (unknown: {unknown})" if isinstance(unknown, list) else ""),
              file=sys.stderr)
        return 2
    from ghv_ros.graph import TRUTH_SUBSCRIBERS

    try:
        netns = _netns_map(args.netns or [], chosen + ([] if args.no_record else ["recorder"]))
    except ValueError as exc:
        print(f"ghv launch: {exc}", file=sys.stderr)
        return 2
    if netns and os.environ.get("ROS_AUTOMATIC_DISCOVERY_RANGE", "") in ("", "LOCALHOST", "OFF"):
        # Nodes in other network namespaces are other hosts to DDS.
        os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "SUBNET"
        print("[ghv] --netns: ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET for the nodes", flush=True)
    # A local run stays on this host unless the environment says otherwise (README, "Isolation").
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    if args.print_env:
        for k in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE", "ROS_STATIC_PEERS", "RMW_IMPLEMENTATION"):
            print(f"{k}={os.environ.get(k, '')}")
    specs = [NodeSpec(n, netns=netns.get(n)) for n in NODES if n in chosen]
    record = None
    if not args.no_record:
        try:  # before any node starts: a path that cannot be written, or is taken, is refused
            record = check_output_path(args.record or default_output_path(), args.overwrite)
        except ValueError as exc:
            print(f"ghv launch: --record: {exc}", file=sys.stderr)
            return 2
        files = "[" + ",".join(str(Path(f).resolve()) for f in params) + "]"
        # The recorder waits (bounded) for the end-of-run publish counts of every launched node.
        expected = "[" + ",".join(s.executable for s in specs) + "]"
        specs.append(NodeSpec("recorder", ["-p", f"output:={record}", "-p", f"run_parameter_files:={files}",
                                           "-p", f"expected_publishers:={expected}",
                                           "-p", f"max_late_fraction:={args.max_late_fraction!r}",
                                           "-p", f"overwrite:={str(args.overwrite).lower()}"],
                              netns=netns.get("recorder")))
    from ghv_ros.runtime.config_io import node_parameters
    from ghv_ros.graph import background_nodes

    resolved = {n: node_parameters(params, n) for n in NODES}
    try:
        _check_across_nodes(resolved, chosen)
    except ValueError as exc:
        print(f"ghv launch: {exc}", file=sys.stderr)
        return 2
    background = background_nodes(resolved, [s.executable for s in specs])
    nice = _background_nice(args, resolved["plant"])
    for s in specs:
        if s.executable in background:
            s.nice = nice
    if nice and background:
        print(f"[ghv] background nodes (no stage waits for them) at nice {nice}: {', '.join(background)}", flush=True)
    # Lockstep or realtime, t = 0 waits until every launched truth subscriber (the recorder
    # included) has matched, so that no node misses the start of the run.
    n_truth = sum(1 for s in specs if s.executable in TRUTH_SUBSCRIBERS)
    specs[0].args += ["-p", f"start_when_subscribed:={n_truth}"]
    if record is not None:
        # ... and until the recorder has matched every stream of the launched nodes.
        specs[0].args += ["-p", "start_when_recorder_ready:=true"]
    # Realtime: instant 0 also waits until every launched stage's inputs have matched (their
    # streams are volatile: a sample of instant 0 sent before the match would be lost to it).
    stages = [s.executable for s in specs if s.executable not in ("plant", "recorder")]
    if stages and specs[0].executable == "plant":
        specs[0].args += ["-p", f"start_when_inputs_ready:={','.join(stages)}"]
    if args.rt_priority is not None:
        from ghv_ros.cli.launcher import check_rt_priority

        try:
            check_rt_priority(args.rt_priority)
        except ValueError as exc:
            print(f"[ghv] {exc}", file=sys.stderr)
            return 2
        for s in specs:  # the loop's nodes; the recorder is not in it and keeps the default
            if s.executable != "recorder":
                s.rt_priority = args.rt_priority
    import shutil

    missing = [s.executable for s in specs if shutil.which(s.executable) is None]
    if missing:
        print(f"ghv launch: node executable(s) {', '.join(missing)} not on PATH; the venv's bin folder "
              "holds them (bash tools/bootstrap.sh, then source .venv/setup.bash)", file=sys.stderr)
        return 2
    from ghv_ros.cli.dds_cleanup import clean_shm  # /dev/shm files of killed DDS participants

    clean_shm()
    try:
        return _fly(args, specs, params, record, resolved)
    finally:
        clean_shm()


def _domain_for_run() -> str | None:
    """ROS_DOMAIN_ID of the run: the environment's, else the first free one from 0 (set in the
    environment for the nodes); None (and a message) when none is free."""
    from ghv_ros.cli.bringup import BringupError, free_domain

    if os.environ.get("ROS_DOMAIN_ID", "") != "":
        return os.environ["ROS_DOMAIN_ID"]
    try:
        domain = free_domain(0)
    except BringupError as exc:
        print(f"ghv launch: {exc}", file=sys.stderr)
        return None
    os.environ["ROS_DOMAIN_ID"] = str(domain)
    print(f"[ghv] ROS_DOMAIN_ID is unset: the run uses the free domain {domain}; to watch it from another "
          f"shell: export ROS_DOMAIN_ID={domain}", flush=True)
    return str(domain)


def _recorded(record: Path | None, module):
    """The record of ``module`` (``recording.loss`` or ``recording.verdict``: its METADATA_NAME and
    from_metadata) stored in a finished recording; None when there is none."""
    if record is None or not record.is_file():
        return None
    from mcap.reader import make_reader

    try:
        with open(record, "rb") as f:
            for meta in make_reader(f).iter_metadata():
                if meta.name == module.METADATA_NAME:
                    return module.from_metadata(dict(meta.metadata))
    except Exception:  # noqa: BLE001 - an unreadable file: the verdict says the recorder's part is missing
        return None
    return None


def _fly(args: argparse.Namespace, specs: list, params: list[str], record: Path | None, resolved: dict) -> int:
    """Bring the graph up (bounded), fly it, stop it, give the verdict; returns the exit status."""
    from ghv_ros.cli.bringup import BringupError, ForeignGraphError, Manager, new_run_id
    from ghv_ros.cli.launcher import Launcher
    from ghv_ros.recording import verdict

    domain = _domain_for_run()
    if domain is None:
        return verdict.EXIT_INCOMPLETE
    run_id = new_run_id()
    # Nodes in other network namespaces are on networks the launcher is not on: they bring
    # themselves up (autostart), gated by the plant's start rules, and the recorder's verdict
    # stands for the run.
    managed = not any(s.netns for s in specs)
    for s in specs:
        s.args += ["-p", f"autostart:={str(not managed).lower()}", "-p", f"run_id:={run_id}"]
    names = [s.executable for s in specs]
    manager = Manager(run_id, names, domain) if managed else None
    launcher = Launcher(specs, params)
    try:
        launcher.start()
        if manager is None:
            print("[ghv] --netns: the nodes bring themselves up (autostart); the verdict is the recorder's",
                  flush=True)
            launcher.wait(args.wall_limit)
            return _unmanaged_verdict(args, launcher, record)

        def alive() -> None:
            if launcher.stop_requested:
                raise BringupError("stopped by a signal to the launcher during the bring-up")
            gone = launcher.exited()
            if gone:
                raise BringupError("; ".join(f"node {n} exited during the bring-up ({_exit_words(rc)})"
                                             for n, rc in gone.items()))
        try:
            took = manager.bring_up(args.bringup_timeout, args.startup_timeout, alive)
        except BringupError as exc:
            if isinstance(exc, ForeignGraphError):
                kind = "refused"
            elif "configure transition did not complete" in str(exc):
                kind = f"did not complete: the nodes were not all up within --startup-timeout {args.startup_timeout:g} s"
            elif "not matched" in str(exc) or "did not complete" in str(exc):
                kind = f"did not complete within {args.bringup_timeout:g} s"
            else:
                kind = "failed"
            print(f"[ghv] bring-up {kind}: {exc}", file=sys.stderr, flush=True)
            launcher.stop(timeout=5.0, quiet=True)
            if any(rc == verdict.EXIT_BAD_INPUT for rc in launcher.exited().values()):
                bad = [n for n, rc in launcher.exited().items() if rc == verdict.EXIT_BAD_INPUT]
                print(f"[ghv] configuration error in node(s) {', '.join(bad)} (see the message above); "
                      "every node stopped", file=sys.stderr, flush=True)
                return verdict.EXIT_BAD_INPUT
            print("[ghv] every node stopped; verdict: INCOMPLETE (the graph was not brought up)",
                  file=sys.stderr, flush=True)
            return verdict.EXIT_INCOMPLETE
        print(f"[ghv] bring-up complete in {took:.2f} s: every endpoint matched, {len(names)} nodes active "
              f"(configured at {manager.phases['configured']:.2f} s, matched at {manager.phases['matched']:.2f} s)",
              flush=True)
        launcher.lower_background_priority()
        launcher.wait(args.wall_limit)
    finally:
        if launcher.procs and not all(p.poll() is not None for p in launcher.procs.values()):
            launcher.stop()
        if manager is not None:
            manager.close()
    exits = launcher.exited()
    if any(rc == verdict.EXIT_BAD_INPUT for rc in exits.values()):
        return verdict.EXIT_BAD_INPUT
    from ghv_ros.recording import loss

    reporting = [n for n in names if n != "recorder"]
    v = verdict.decide(manager.reports, reporting, _recorded(record, loss), exits, args.max_late_fraction,
                       verdict.faults_requested(resolved), manager.foreign_reports)
    return _finish(args, v, record)


def _unmanaged_verdict(args: argparse.Namespace, launcher, record: Path | None) -> int:
    """The verdict of a run without the launcher's reports: the recorder's, and the exit statuses."""
    from ghv_ros.recording import verdict

    exits = launcher.exited()
    if any(rc == verdict.EXIT_BAD_INPUT for rc in exits.values()):
        return verdict.EXIT_BAD_INPUT
    v = _recorded(record, verdict) or verdict.Verdict(verdict.INCOMPLETE, ["no verdict: the run was not recorded"])
    for n, rc in sorted(exits.items()):
        if rc != 0:
            v.reasons.append(f"node {n} ended with {_exit_words(rc)}")
            v.status = verdict.INCOMPLETE
    return _finish(args, v, record)


def _finish(args: argparse.Namespace, v, record: Path | None) -> int:
    """Summary and analysis of the recording, the verdict line, the exit status."""
    from ghv_ros.recording import verdict

    if record is not None and record.is_file():
        from ghv_ros.recording.summary import summarize

        print(summarize(str(record)))
        if args.analyze:
            from ghv_ros.analysis.report import analyze

            report = analyze(str(record), str(record.with_suffix("")) + "_report")
            print(f"[ghv] analysis report: {report}")
    elif record is not None:
        v.reasons.append(f"the recording {record} was not finished (the recorder was stopped early); "
                         f"`ghv recover {record}` takes what it wrote")
        v.status = verdict.INCOMPLETE
    status = v.exit_status(args.allow_degraded)
    why = ""
    if v.status == verdict.DEGRADED and status == 0:
        why = " (faults were requested)" if v.faults else " (--allow-degraded)"
    print(f"[ghv] {v.format()}\n[ghv] exit status {status}{why}", flush=True)
    return status


def _exit_words(rc: int) -> str:
    from ghv_ros.cli.launcher import _describe

    return _describe(rc) + (" (configuration error)" if rc == 2 else "")


def _netns_map(items: list[str], nodes: list[str]) -> dict[str, str]:
    """``NODE=NAMESPACE`` options -> {node: namespace}; the node must be launched and the
    namespace exist (``ip netns add``)."""
    out = {}
    for item in items:
        node, sep, ns = item.partition("=")
        if not sep or not node or not ns:
            raise ValueError(f"--netns {item!r} must be NODE=NAMESPACE")
        if node not in nodes:
            raise ValueError(f"--netns {item!r}: node {node!r} is not launched; launched: {nodes}")
        if not Path("/run/netns", ns).exists():
            raise ValueError(f"--netns {item!r}: network namespace {ns!r} does not exist "
                             f"(create it with `ip netns add {ns}`)")
        out[node] = ns
    return out


def cmd_replay(args: argparse.Namespace) -> int:
    from ghv_ros.nodes.replay import ReplayTimeout, replay
    from ghv_ros.recording.check import reading

    try:
        with reading(args.run):
            replay(args.run, rate=args.rate, topics=args.topics, start=args.start, end=args.end,
                   clock_mode=args.clock_mode, discovery_s=args.discovery_s, wait_for=args.wait_for,
                   wait_timeout_s=args.wait_timeout_s, wait_recorder=args.wait_recorder)
    except ReplayTimeout as exc:
        print(f"ghv replay: {exc}", file=sys.stderr)
        return 1
    except (ValueError, OSError) as exc:
        print(f"ghv replay: {exc}", file=sys.stderr)
        return 2
    return 0


def cmd_recover(args: argparse.Namespace) -> int:
    from ghv_ros.recording.recover import recover, recover_run, source_of

    try:
        if args.fixed is None:  # the output path of a killed run: its temporary file
            counts, fixed = recover_run(args.broken, args.overwrite), args.broken
        else:
            counts, fixed = recover(source_of(args.broken), args.fixed, args.overwrite), args.fixed
    except ValueError as exc:
        print(f"ghv recover: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:
        print(f"ghv recover: {exc.strerror}" + (f": {exc.filename}" if exc.filename else ""),
              file=sys.stderr)
        return 2
    tail = counts.pop("damaged_tail")
    print(f"ghv recover: {fixed}: {counts}"
          + (f"; stopped at the damaged tail ({tail})" if tail else "")
          + ("; its temporary file is deleted" if args.fixed is None else ""))
    return 0


def cmd_bag(args: argparse.Namespace) -> int:
    from ghv_ros.recording.rosbag2 import export_bag

    try:
        print(f"ghv bag: {export_bag(args.run, args.folder)}")
    except (ValueError, OSError) as exc:
        print(f"ghv bag: {exc}", file=sys.stderr)
        return 2
    return 0


def cmd_analyze(args: argparse.Namespace) -> int:
    from ghv_ros.analysis.report import analyze

    out = args.out or str(Path(args.run).with_suffix("")) + "_report"
    print(analyze(args.run, out))
    return 0


def cmd_compare(args: argparse.Namespace) -> int:
    from ghv_ros.analysis.report import compare

    if args.labels is not None and len(args.labels) != len(args.runs):
        print(f"ghv compare: {len(args.labels)} label(s) for {len(args.runs)} runs: give one label per run "
              "(--labels A B ...) or none (the file names)", file=sys.stderr)
        return 2
    print(compare(args.runs, args.out, args.labels))
    return 0


def _check_across_nodes(resolved: dict, chosen: list) -> None:
    """The settings that must agree between two nodes, checked before any starts (each node
    checks its own when it starts); ValueError naming the parameter."""
    from ghv_ros.runtime.parameters import value_of
    from ghv_ros.stages.plant_parameters import PLANT_MODEL_PARAMETERS
    from ghv_ros.stages.velocity_law import VELOCITY_LAW

    if "velocity_ndi" in chosen and value_of(resolved["velocity_ndi"], VELOCITY_LAW, "velocity_ndi") in (
            "sampled_data", "continuous_zoh"):
        from ghv_ros.stages.sampled_data_velocity_ndi import SAMPLED_DATA_PARAMETERS, check_plant_vehicle

        check_plant_vehicle(value_of(resolved["velocity_ndi"], SAMPLED_DATA_PARAMETERS[0], "velocity_ndi"),
                            value_of(resolved["plant"], PLANT_MODEL_PARAMETERS[0], "plant"))


def cmd_sim(args: argparse.Namespace) -> int:
    """The experiment in one process (the graph's oracle); prints the run's key numbers."""
    import numpy as np

    from ghv_ros.sim.runner import run

    files = [_default_params()] + list(args.params)
    for f in files:
        if not Path(f).is_file():
            print(f"ghv sim: parameter file {f} does not exist", file=sys.stderr)
            return 2
    if args.save:
        from ghv_ros.recording.output_path import check_output_path

        try:  # before the run: a path that cannot be written is found now, not after it
            check_output_path(args.save, overwrite=True)
        except ValueError as exc:
            print(f"ghv sim: --save: {exc}", file=sys.stderr)
            return 2
    tuning = None
    if args.tuning_from:
        from ghv_ros.analysis.load import parameter_changes
        from ghv_ros.recording.check import check_recording, reading

        with reading(check_recording(args.tuning_from)):
            tuning = parameter_changes(args.tuning_from)
        print(f"[ghv sim] {len(tuning)} parameter change(s) from {args.tuning_from}"
              + "".join(f"\n  t = {t:.3f} s {node}: " + ", ".join(f"{k} = {v}" for k, v in gains.items())
                        for t, node, gains in tuning), flush=True)
    from ghv_ros.sim.divergence import DivergedError

    t0 = time.monotonic()
    diverged = None
    try:
        from ghv_ros.runtime.config_io import check_parameter_files

        check_parameter_files(files)
        res = run(files, tuning=tuning,
                  progress=(lambda t, T: print(f"\r[ghv sim] t = {t:6.1f} / {T:.1f} s", end="",
                                               file=sys.stderr, flush=True)))
    except ValueError as exc:
        print(f"\nghv sim: {exc}", file=sys.stderr)
        return 2
    except DivergedError as exc:  # a result, as on the graph: the run up to there is reported and saved
        if exc.result is None or not exc.result.streams.get("truth/state"):
            print(f"\nghv sim: DIVERGED: {exc}", file=sys.stderr)
            return 1
        diverged, res = exc, exc.result
    wall = time.monotonic() - t0
    x = res.streams["truth/state"]["x"]
    t = res.streams["truth/state"]["t"]
    d = 180.0 / math.pi
    print(f"\n[ghv sim] {t[-1]:.2f} s simulated in {wall:.2f} s wall ({t[-1] / wall:.1f}x real time)")
    print(f"  alpha {np.min(x[:, ALPHA]) * d:+.3f} .. {np.max(x[:, ALPHA]) * d:+.3f} deg, "
          f"beta {np.min(x[:, BETA]) * d:+.3f} .. {np.max(x[:, BETA]) * d:+.3f} deg, "
          f"VT {np.min(x[:, VT]):.1f} .. {np.max(x[:, VT]):.1f} ft/s")
    if "p" in res.streams.get("reference/command", {}):  # the chapter-7 rate-tracking files
        print("  body rates, deg/s: " + ", ".join(
            f"{n} {np.min(x[:, i]) * d:+.2f} .. {np.max(x[:, i]) * d:+.2f}" for n, i in (("p", P), ("q", Q), ("r", R))))
    est = res.streams.get("estimate/state")
    e = (est["x"][:, ALPHA] - x[:, ALPHA]) * d if est is not None else np.zeros(1)
    if np.any(e != 0.0):  # an estimator other than truth (observer-based experiments)
        print(f"  alpha_hat - alpha: max |.| {np.max(np.abs(e)):.3f} deg, RMS over the last quarter "
              f"{np.sqrt(np.mean(e[3 * e.size // 4:] ** 2)):.3f} deg")
    if args.save:
        np.savez_compressed(args.save, **{f"{s}/{k}": v for s, st in res.streams.items() for k, v in st.items()})
        print(f"  arrays written to {args.save}")
    if diverged is not None:
        print(f"\nghv sim: DIVERGED: {diverged}; the run ended there (exit status 1)", file=sys.stderr)
        return 1
    return 0


def cmd_montecarlo(args: argparse.Namespace) -> int:
    """Run (or resume) a Monte Carlo study and print its tables (sections 4.7, 5.7)."""
    from ghv_ros.sim.montecarlo import format_tables, run_study, write_table_csvs
    from ghv_ros.sim.montecarlo_studies import study

    try:
        st = study(args.study, episodes=args.episodes, tf_s=args.tf,
                   rows=args.rows, cols=args.cols, estimator=args.estimator)
        out = Path(args.out or f"runs/montecarlo_{st.name}.csv")
        if not args.tables_only:
            from ghv_ros.recording.output_path import check_output_path

            try:  # an existing CSV is resumed, so it may exist; its folder must be writable
                check_output_path(out, overwrite=True)
            except ValueError as exc:
                print(f"ghv montecarlo: --out: {exc}", file=sys.stderr)
                return 2
            print(f"[montecarlo] {st.name}: {st.n_episodes} episodes of {st.tf_s:g} s "
                  f"({len(st.rows.values)}x{len(st.cols.values)} cells x {st.episodes_per_cell}), "
                  f"engine {args.engine}, {args.workers} worker(s), results in {out}", file=sys.stderr)
            run_study(st, out, seed=args.seed, workers=args.workers, engine=args.engine,
                      scheduler=args.scheduler, progress=not args.quiet)
        elif not out.is_file():
            print(f"ghv montecarlo: {out} does not exist", file=sys.stderr)
            return 2
    except ValueError as exc:
        print(f"ghv montecarlo: {exc}", file=sys.stderr)
        return 2
    print(format_tables(st, out))
    for p in write_table_csvs(st, out):
        print(f"[montecarlo] table written: {p}")
    return 0


def cmd_info(args: argparse.Namespace) -> int:
    from ghv_ros.recording.summary import summarize

    print(summarize(args.run))
    return 0


#: ``ghv trim`` options of one vehicle only, with their defaults.
TRIM_OPTIONS = {"ghv": {"mach": 6.0}, "f16": {"vt_fps": 750.0, "xcg": 0.25, "kind": "wings_level", "rate_dps": 0.0}}


def _trim_options(args: argparse.Namespace) -> str:
    """Fill in the chosen vehicle's defaults; the options that do not apply to it, as an error
    (empty when all apply)."""
    other = "f16" if args.vehicle == "ghv" else "ghv"
    given = [f"--{k.replace('_', '-')}" for k in TRIM_OPTIONS[other] if getattr(args, k) is not None]
    if given:
        verb = "does" if len(given) == 1 else "do"
        return (f"{', '.join(given)} {verb} not apply to --vehicle {args.vehicle} (options of --vehicle "
                f"{other}); {args.vehicle} takes "
                + ", ".join(f"--{k.replace('_', '-')}" for k in TRIM_OPTIONS[args.vehicle]) + " and --altitude-ft")
    for k, v in TRIM_OPTIONS[args.vehicle].items():
        if getattr(args, k) is None:
            setattr(args, k, v)
    if args.vehicle == "f16" and args.kind == "wings_level" and args.rate_dps != 0.0:
        return "--rate-dps applies to --kind coordinated_turn and pull_up, not wings_level"
    if args.altitude_ft is None:
        args.altitude_ft = 80_000.0 if args.vehicle == "ghv" else 20_000.0
    return ""


def cmd_trim(args: argparse.Namespace) -> int:
    """Print a trim point of the GHV (level flight) or the F-16 (level, turn or pull-up); exit 1
    when there is none (not converged, or an input, angle or flight condition outside the model's
    limits: each one named)."""
    refused = _trim_options(args)
    if refused:
        print(f"ghv trim: {refused}", file=sys.stderr)
        return 2
    try:
        if args.vehicle == "ghv":
            from ghv_ros.models.ghv.trim import trim_report

            print(trim_report(args.mach, args.altitude_ft))
            return 0
        from ghv_ros.models.f16 import F16Model
        from ghv_ros.models.f16.trim import trim

        model = F16Model(xcg=args.xcg)
        kw = {"turn_rate": math.radians(args.rate_dps)} if args.kind == "coordinated_turn" else (
            {"pitch_rate": math.radians(args.rate_dps)} if args.kind == "pull_up" else {})
        res = trim(model, args.vt_fps, args.altitude_ft, args.kind, **kw)
    except ValueError as exc:
        print(f"ghv trim: {exc}", file=sys.stderr)
        return 2
    names = ("VT ft/s", "alpha rad", "beta rad", "phi rad", "theta rad", "psi rad", "P rad/s", "Q rad/s",
             "R rad/s", "north ft", "east ft", "h ft", "power %")
    state = "NOT converged" if not res.success else ("converged, OUTSIDE the model's limits" if res.violations
                                                     else "converged, within the model's limits")
    print(f"F-16 {args.kind} trim at VT = {args.vt_fps} ft/s, h = {args.altitude_ft} ft, xcg = {args.xcg} cbar"
          f" ({state})")
    for n, v in zip(names, res.x):
        print(f"  {n:10s} = {v:+.6g}")
    print(f"  throttle = {res.u[0]:.6f}, elevator = {math.degrees(res.u[1]):+.5f} deg, "
          f"aileron = {math.degrees(res.u[2]):+.5f} deg, rudder = {math.degrees(res.u[3]):+.5f} deg")
    print(f"  max |residual| = {max(abs(r) for r in res.residual):.2e}")
    if not res.success:
        print(f"ghv trim: no trim: the solver did not converge (max |residual| {res.max_abs_residual:.2e} "
              "above 1e-9)", file=sys.stderr)
        return 1
    if res.violations:
        print("ghv trim: no trim within the model's limits: " + "; ".join(res.violations)
              + " (the values above are not a trim of this model)", file=sys.stderr)
        return 1
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="ghv", description="ghv_ros: SIL runs of NDI adaptive flight control")
    sub = parser.add_subparsers(dest="verb", required=True)

    p = sub.add_parser("launch", aliases=["run"],
                       help="start the node graph, each node its own process, and record it (alias: run)")
    p.add_argument("--params", action="append",
                   help="ROS-format parameter YAML layered on config/default.yaml; repeat to layer "
                        "more files, later ones win (e.g. config/experiments/e01_tracking.yaml)")
    p.add_argument("--duration", type=_positive_seconds, metavar="S",
                   help="simulated duration of the run, s (the plant's duration_s; default: the files')")
    p.add_argument("--wall-limit", type=_positive_seconds, metavar="S",
                   help="stop the run after S s of wall time (the run is then incomplete)")
    p.add_argument("--bringup-timeout", type=_positive_seconds, default=30.0, metavar="S",
                   help="longest wait, once every node is up, for every endpoint to match and every node to be "
                        "activated, wall s; past it every node stops and the unmatched endpoints are named "
                        "(default 30)")
    p.add_argument("--startup-timeout", type=_positive_seconds, default=120.0, metavar="S",
                   help="longest wait for every node process to start and be configured, wall s (default 120)")
    p.add_argument("--allow-degraded", action="store_true",
                   help="exit status 0 for a degraded run (stale instants, rejected commands, late instants)")
    p.add_argument("--max-late-fraction", type=_fraction, default=0.001, metavar="F",
                   help="late instants (realtime) a node may have, as a fraction of its instants, before the "
                        "run is degraded (default 0.001)")
    p.add_argument("--record", help="MCAP file to write (default runs/run_<time>.mcap)")
    p.add_argument("--overwrite", action="store_true",
                   help="replace an existing --record file (when the new one is finished)")
    p.add_argument("--no-record", action="store_true", help="do not start the recorder")
    p.add_argument("--analyze", action="store_true", help="write the analysis report of the recorded run")
    p.add_argument("--print-env", action="store_true",
                   help="print the DDS environment the nodes get (domain, discovery range) first")
    p.add_argument("--netns", action="append", metavar="NODE=NAMESPACE",
                   help="start NODE in network namespace NAMESPACE (ip netns; root), e.g. to put the plant "
                        "and the controllers on different hosts of one machine; repeat per node")
    p.add_argument("--rt-priority", type=int, metavar="N",
                   help="run every node but the recorder under SCHED_RR at priority N (1-99; root or "
                        "CAP_SYS_NICE), so that other work on the machine cannot delay the realtime loop")
    p.add_argument("--background-nice", type=_niceness, metavar="N",
                   help="run the nodes no stage waits for (the recorder; the sensors when no stage reads them) at "
                        f"niceness N (0-19; default {BACKGROUND_NICE_LOCKSTEP} in lockstep, where the plant keeps within "
                        "recorder_lag_max_s of what the recorder has written, 0 in realtime)")
    p.set_defaults(func=cmd_launch)

    p = sub.add_parser("replay", help="publish a recorded run back onto its topics, with /clock")
    p.add_argument("run", help="MCAP file")
    p.add_argument("--rate", type=_rate, default=1.0,
                   help="recorded seconds per wall second (default 1; inf: no wall-clock pacing)")
    p.add_argument("--topics", nargs="+", help="topics to publish (default: all; /clock always)")
    p.add_argument("--start", type=_finite_seconds, help="start of the window, recorded s")
    p.add_argument("--end", type=_finite_seconds, help="end of the window, recorded s")
    p.add_argument("--clock-mode", choices=("realtime", "lockstep"), default="realtime",
                   help="QoS of the graph it feeds (default realtime)")
    p.add_argument("--discovery-s", type=_nonnegative_seconds, default=2.0, help="wait before publishing, s")
    p.add_argument("--wait-for", metavar="TOPIC",
                   help="pace on a consumer: after each recorded instant, wait for its sample of that instant "
                        "on TOPIC (e.g. estimate/state), so that no input is lost (use with --clock-mode lockstep)")
    p.add_argument("--wait-timeout-s", type=_positive_seconds, default=10.0,
                   help="longest wait per instant (--wait-for) or for the recorder (--wait-recorder), wall s "
                        "(default 10); then exit 1")
    p.add_argument("--wait-recorder", action="store_true",
                   help="publish nothing before a recorder announces on /ghv/recorder_ready that its streams "
                        "matched their publishers (run it with expected_publishers:=[<consumer node>])")
    p.set_defaults(func=cmd_replay)

    p = sub.add_parser("recover", help="rewrite what is intact of an unfinished (killed) MCAP file")
    p.add_argument("broken", help="MCAP file whose writer was killed, or the output path of a "
                                  "killed recorder (its temporary file .<name>.partial is read)")
    p.add_argument("fixed", nargs="?", help="new, finished MCAP file (default: BROKEN itself, "
                                            "for the output path of a killed recorder)")
    p.add_argument("--overwrite", action="store_true", help="replace an existing FIXED")
    p.set_defaults(func=cmd_recover)

    p = sub.add_parser("bag", help="a rosbag2 bag folder (MCAP + metadata.yaml) of a recorded run")
    p.add_argument("run", help="MCAP file")
    p.add_argument("folder", help="new bag folder")
    p.set_defaults(func=cmd_bag)

    p = sub.add_parser("analyze", help="metrics, figures (PNG) and a Markdown report of a recorded run")
    p.add_argument("run", help="MCAP file")
    p.add_argument("--out", help="output folder (default: <run>_report)")
    p.set_defaults(func=cmd_analyze)

    p = sub.add_parser("compare", help="recorded runs overlaid: figures and a metrics table")
    p.add_argument("runs", nargs="+", help="MCAP files")
    p.add_argument("--out", default="compare_report", help="output folder")
    p.add_argument("--labels", nargs="+", help="one label per run (default: file names)")
    p.set_defaults(func=cmd_compare)

    p = sub.add_parser("sim", help="the experiment in one process, with the graph's semantics (its oracle)")
    p.add_argument("params", nargs="+", help="experiment parameter YAML file(s), layered on config/default.yaml")
    p.add_argument("--save", help="write every stream's arrays to this .npz file")
    p.add_argument("--tuning-from", metavar="RUN.mcap",
                   help="install the parameter changes made in flight in this recorded run at the instants "
                        "they took effect there (its /ghv/parameter_changes), so that the tuned run repeats")
    p.set_defaults(func=cmd_sim)

    p = sub.add_parser("trim", help="a trim point of the GHV or the F-16")
    p.add_argument("--vehicle", choices=("ghv", "f16"), default="ghv")
    # Vehicle-specific options default to None: one given for the other vehicle is refused.
    p.add_argument("--mach", type=_finite, help="GHV: Mach number (5-8; default 6)")
    p.add_argument("--altitude-ft", type=_finite, default=None,
                   help="altitude, ft (GHV default 80,000, 70,000-100,000; F-16 default 20,000)")
    p.add_argument("--vt-fps", type=_finite, help="F-16: true airspeed, ft/s (default 750)")
    p.add_argument("--xcg", type=_finite, help="F-16: c.g. position, fraction of the mean chord (default 0.25)")
    p.add_argument("--kind", choices=("wings_level", "coordinated_turn", "pull_up"),
                   help="F-16 trim kind (default wings_level)")
    p.add_argument("--rate-dps", type=_finite,
                   help="F-16 coordinated_turn / pull_up: turn or pitch rate, deg/s (default 0)")
    p.set_defaults(func=cmd_trim)

    p = sub.add_parser("montecarlo", help="a Monte Carlo robustness study (E6: Tables 4.2-4.4, E8: 5.2-5.9)")
    p.add_argument("study", choices=("e6", "e8"), help="e6 (longitudinal) or e8 (6-DOF)")
    p.add_argument("--out", help="result CSV, one row per episode; resumed when it exists "
                                 "(default runs/montecarlo_<study>.csv)")
    p.add_argument("--workers", type=_positive_int, default=os.cpu_count() or 1,
                   help="processes (local) or local Dask workers (default: every core)")
    p.add_argument("--engine", choices=("local", "dask"), default="local",
                   help="local process pool, or Dask distributed (default local)")
    p.add_argument("--scheduler", help="dask: address of a running scheduler, e.g. tcp://host:8786 "
                                       "(default: start a LocalCluster)")
    p.add_argument("--seed", type=int, default=1, help="base seed of the study (default 1)")
    p.add_argument("--episodes", type=_positive_int, help="episodes per cell (default: the dissertation's 30 / 60)")
    p.add_argument("--tf", type=_positive_seconds, help="simulated seconds per episode (default 40)")
    p.add_argument("--rows", type=_finite_list, help="row values, comma-separated, e.g. --rows=-0.25,0.25 (default -0.25,-0.125,0,0.125,0.25)")
    p.add_argument("--cols", type=_finite_list, help="column values (Delta L1), comma-separated")
    p.add_argument("--estimator", choices=("observer", "enkf", "truth"),
                   help="estimator in the loop (default: the nonlinear observer)")
    p.add_argument("--tables-only", action="store_true", help="print the tables of an existing CSV")
    p.add_argument("--quiet", action="store_true", help="no progress line")
    p.set_defaults(func=cmd_montecarlo)

    p = sub.add_parser("info", help="summary of a recorded run (topics, counts, rates)")
    p.add_argument("run", help="MCAP file")
    p.set_defaults(func=cmd_info)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    from ghv_ros.recording.check import RecordingError

    try:
        return args.func(args)
    except RecordingError as exc:  # a path that is not a finished recording: one line, no traceback
        print(f"ghv {args.verb}: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
