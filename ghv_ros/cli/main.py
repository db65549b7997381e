"""The `ghv` command: verbs in the manner of `ros2` (see README, "Command line")."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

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


def cmd_launch(args: argparse.Namespace) -> int:
    from ghv_ros.cli.launcher import Launcher, NodeSpec

    params = args.params or [_default_params()]
    for f in params:
        if not Path(f).is_file():
            print(f"ghv launch: parameter file {f} does not exist", file=sys.stderr)
            return 2
    specs = [NodeSpec(n) for n in NODES]
    record = None
    if not args.no_record:
        record = Path(args.record or f"runs/run_{time.strftime('%Y%m%d_%H%M%S')}.mcap")
        record.parent.mkdir(parents=True, exist_ok=True)
        specs.append(NodeSpec("recorder", ["-p", f"output:={record}"]))
    launcher = Launcher(specs, params)
    launcher.start()
    status = launcher.wait(args.duration)
    if record is not None and record.is_file():
        from ghv_ros.recording.summary import summarize

        print(summarize(str(record)))
    return status


def cmd_info(args: argparse.Namespace) -> int:
    from ghv_ros.recording.summary import summarize

    print(summarize(args.run))
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="ghv", description="ghv_ros: SIL runs of NDI adaptive flight control")
    sub = parser.add_subparsers(dest="verb", required=True)

    p = sub.add_parser("launch", help="start the node graph, each node its own process, and record it")
    p.add_argument("--params", action="append",
                   help="ROS-format parameter YAML; repeat to layer files, later ones win "
                        "(default: config/default.yaml)")
    p.add_argument("--duration", type=float, default=None,
                   help="wall-clock limit, s (default: until the plant reaches its duration_s)")
    p.add_argument("--record", help="MCAP file to write (default runs/run_<time>.mcap)")
    p.add_argument("--no-record", action="store_true", help="do not start the recorder")
    p.set_defaults(func=cmd_launch)

    p = sub.add_parser("info", help="summary of a recorded run (topics, counts, rates)")
    p.add_argument("run", help="MCAP file")
    p.set_defaults(func=cmd_info)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    raise SystemExit(main())
