"""Recorder node: subscribes to every topic of the graph, serialised, and writes one MCAP file.

Messages are taken raw (``raw=True``: CDR bytes, never deserialised). Each is logged at its
sample's stamp (simulated time) with the recorder's receive time as publish time. On SIGINT/SIGTERM the file is finished (summary, footer).

Parameters:
  output   path of the MCAP file (default run.mcap)
  topics   topics to record (default: every topic of ghv_ros.topics)
"""

from __future__ import annotations

import json
import struct

import yaml
from rcl_interfaces.msg import ParameterDescriptor

from ghv_ros import __version__
from ghv_ros.nodes.base import GhvNode
from ghv_ros.nodes.runtime import ConfigurationError, message_class, qos_for, run
from ghv_ros.recording.mcap_writer import RunWriter
from ghv_ros.topics import BY_NAME, TOPICS


def _qos_yaml(profile) -> str:
    """rosbag2's offered_qos_profiles metadata (one profile, integer enum form)."""
    return (
        f"- history: {int(profile.history)}\n  depth: {int(profile.depth)}\n"
        f"  reliability: {int(profile.reliability)}\n  durability: {int(profile.durability)}\n"
        "  deadline:\n    sec: 0\n    nsec: 0\n  lifespan:\n    sec: 0\n    nsec: 0\n"
        f"  liveliness: {int(profile.liveliness)}\n"
        "  liveliness_lease_duration:\n    sec: 0\n    nsec: 0\n"
        "  avoid_ros_namespace_conventions: false\n"
    )


def sample_stamp_ns(cdr: bytes, default: int) -> int:
    """builtin_interfaces/Time at the start of a CDR message (after the 4-byte encapsulation)."""
    if len(cdr) >= 12 and cdr[1] in (0, 1):  # CDR_BE = 0x0000, CDR_LE = 0x0001
        sec, nsec = struct.unpack("<iI" if cdr[1] == 1 else ">iI", cdr[4:12])
        if sec >= 0 and nsec < 1_000_000_000:
            return sec * 1_000_000_000 + nsec
    return default


def _merge(base: dict, top: dict) -> dict:
    out = dict(base)
    for k, v in top.items():
        out[k] = _merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def run_parameters(files: list[str]) -> dict:
    """The run's parameter files (text) and their resolution (later files win), and its seed."""
    texts, resolved = {}, {}
    for path in files:
        try:
            with open(path, encoding="utf-8") as f:
                texts[path] = f.read()
        except OSError as exc:
            raise ConfigurationError(f"parameter 'run_parameter_files' of node 'recorder': {exc}") from None
        resolved = _merge(resolved, yaml.safe_load(texts[path]) or {})
    seed = ((resolved.get("sensors") or {}).get("ros__parameters") or {}).get("seed", 0)
    return {"files": texts, "resolved": resolved, "seed": seed}


class RecorderNode(GhvNode):
    def __init__(self) -> None:
        super().__init__("recorder")
        output = self.declare_parameter(
            "output", "run.mcap", ParameterDescriptor(description="MCAP file to write")).value
        topics = self.declare_parameter(
            "topics", [t.name for t in TOPICS],
            ParameterDescriptor(description="topics to record")).value
        unknown = [t for t in topics if t not in BY_NAME]
        if unknown:
            raise ConfigurationError(
                f"parameter 'topics' of node 'recorder' names unknown topics {unknown}; "
                f"allowed: {sorted(BY_NAME)}")
        files = self.declare_list("run_parameter_files", [""],
                                  "parameter YAML files of the run, stored in the MCAP file")
        chunk_kib = self.declare_int("chunk_size_kib", 256, "uncompressed MCAP chunk size, KiB (what a SIGKILL "
                                     "can lose at most)", 1, 65536)
        self.writer = RunWriter(output, library=f"ghv_ros {__version__}", chunk_size=chunk_kib * 1024)
        params = run_parameters([f for f in files if f])
        self.writer.add_metadata("ghv_ros", {"version": __version__, "seed": str(params["seed"])})
        self.writer.add_metadata("ghv_ros.parameters", {
            "files": json.dumps(params["files"]), "resolved": json.dumps(params["resolved"])})
        for name in topics:
            topic = BY_NAME[name]
            cls = message_class(topic.msg_type)
            qos = qos_for(name, self.clock_mode)
            resolved = self.resolve_topic_name(name)
            self.writer.add_channel(resolved, topic.msg_type, _qos_yaml(qos))
            self.create_subscription(cls, name, lambda data, n=resolved: self._on_message(n, data),
                                     qos, raw=True)
        self.get_logger().info(f"recording {len(topics)} topics to {output}")

    def _on_message(self, topic: str, data: bytes) -> None:
        # log_time: the sample's own stamp (every graph message starts with a Header or, for
        # /clock, a Time: CDR bytes 4-12), so the file's time axis is the simulated time of the
        # samples whatever the delivery order; publish_time: when the recorder received it.
        received = self.get_clock().now().nanoseconds
        self.writer.write(topic, data, sample_stamp_ns(data, received), received)

    def close(self) -> None:
        self.writer.finish()
        total = sum(self.writer.counts.values())
        print(f"[recorder] wrote {total} messages to {self.writer.path}: {self.writer.counts}", flush=True)


def main(args=None) -> int:
    return run(RecorderNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
