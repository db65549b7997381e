"""MCAP writer for runs: ros2msg schemas, CDR messages, rosbag2-style channels and metadata.

ROS-free: it takes already serialised CDR bytes, so the recorder never deserialises a message.
Files are chunked and zstd-compressed. The file is written to its temporary file
``.<name>.partial`` in the output's folder (``ghv_ros.recording.output_path``); ``finish()`` writes
the summary and footer and renames it onto the output path. A writer killed before ``finish()``
leaves the temporary file, with complete chunks up to the last one written; ``ghv recover
<output>`` makes a finished file of it (README, "Recording").
"""

from __future__ import annotations

import errno
import json
import os
from typing import BinaryIO

from mcap.writer import CompressionType, Writer

from ghv_ros.recording.output_path import open_partial, partial_path, publish
from ghv_ros.recording.schema import full_definition


class RunWriter:
    """Write one run to an MCAP file.

    Parameters
    ----------
    path : str
        Output file. It appears there when ``finish()`` has written it completely.
    library : str
        Written into the MCAP header (software name and version).
    chunk_size : int
        Uncompressed bytes per chunk (smaller: less lost on SIGKILL; larger: better compression).
    overwrite : bool
        Replace a file at ``path`` (it stays intact until the new one replaces it) and take over
        a temporary file a killed writer left; without it both are refused (FileExistsError).
    """

    def __init__(self, path: str, library: str = "ghv_ros", chunk_size: int = 256 * 1024,
                 overwrite: bool = False) -> None:
        self.path = str(path)
        self.partial_path = str(partial_path(path))
        self.overwrite = overwrite
        if not overwrite and os.path.lexists(path):
            raise FileExistsError(errno.EEXIST, f"{path} exists (overwrite replaces it)")
        self._file: BinaryIO = open_partial(path, overwrite)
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
        """Write the summary and footer and rename the temporary file onto the output path."""
        if not self._finished:
            self._finished = True
            self._writer.finish()
            publish(self._file, self.partial_path, self.path, self.overwrite)

    def discard(self) -> None:
        """Close and delete the temporary file, for a run that cannot start: the output path
        keeps what it had."""
        if not self._finished:
            self._finished = True
            self._file.close()
            os.unlink(self.partial_path)
