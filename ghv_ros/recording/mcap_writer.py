"""MCAP writer for runs: ros2msg schemas, CDR messages, rosbag2-style channels and metadata.

ROS-free: it takes already serialised CDR bytes, so the recorder never deserialises a message.
Files are chunked and zstd-compressed; ``finish()`` writes the summary and footer. A file whose
writer was killed before ``finish()`` has complete chunks up to the last one written; it can be
recovered with ``mcap recover`` (README, "Recording").
"""

from __future__ import annotations

import json
from typing import BinaryIO

from mcap.writer import CompressionType, Writer

from ghv_ros.recording.schema import full_definition


class RunWriter:
    """Write one run to an MCAP file.

    Parameters
    ----------
    path : str
        Output file; overwritten.
    library : str
        Written into the MCAP header (software name and version).
    chunk_size : int
        Uncompressed bytes per chunk (smaller: less lost on SIGKILL; larger: better compression).
    """

    def __init__(self, path: str, library: str = "ghv_ros", chunk_size: int = 256 * 1024) -> None:
        self.path = path
        self._file: BinaryIO = open(path, "wb")
        self._writer = Writer(self._file, chunk_size=chunk_size, compression=CompressionType.ZSTD)
        self._writer.start(profile="ros2", library=library)
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, int] = {}
        self.counts: dict[str, int] = {}
        self._finished = False

    def add_channel(self, topic: str, msg_type: str, offered_qos_yaml: str = "") -> int:
        """Register a topic of type 'pkg/msg/Type'; returns its channel id (idempotent)."""
        if topic in self._channels:
            return self._channels[topic]
        if msg_type not in self._schemas:
            self._schemas[msg_type] = self._writer.register_schema(
                name=msg_type, encoding="ros2msg", data=full_definition(msg_type).encode()
            )
        cid = self._writer.register_channel(
            topic=topic,
            message_encoding="cdr",
            schema_id=self._schemas[msg_type],
            metadata={"offered_qos_profiles": offered_qos_yaml},
        )
        self._channels[topic] = cid
        self.counts[topic] = 0
        return cid

    def write(self, topic: str, data: bytes, log_time_ns: int, publish_time_ns: int | None = None) -> None:
        """Append one serialised message of a registered topic."""
        cid = self._channels[topic]
        self._writer.add_message(
            channel_id=cid,
            log_time=log_time_ns,
            data=data,
            publish_time=log_time_ns if publish_time_ns is None else publish_time_ns,
            sequence=self.counts[topic],
        )
        self.counts[topic] += 1

    def add_metadata(self, name: str, values: dict) -> None:
        """A metadata record; non-string values are stored as JSON."""
        self._writer.add_metadata(
            name, {k: v if isinstance(v, str) else json.dumps(v) for k, v in values.items()}
        )

    def finish(self) -> None:
        if not self._finished:
            self._finished = True
            self._writer.finish()
            self._file.close()
