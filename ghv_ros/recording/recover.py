"""Recover an MCAP file whose writer was killed (SIGKILL, power loss) before it finished.

Such a file has a valid header and every chunk that was completely written, then a truncated
record and no summary. ``recover`` streams the records in order (CRCs checked), keeps every schema,
channel, metadata record and message up to the first damaged record, and writes them to a new,
finished file (summary, index, footer). Messages of the chunk being filled at the moment of the
kill are lost; the recorder's chunk size bounds how many (README, "Recording").
"""

from __future__ import annotations

from mcap.records import Channel, Message, Metadata, Schema
from mcap.stream_reader import StreamReader
from mcap.writer import CompressionType, Writer


def recover(broken: str, fixed: str) -> dict:
    """Copy what is intact from ``broken`` into a finished file ``fixed``; return counts."""
    counts = {"schemas": 0, "channels": 0, "messages": 0, "metadata": 0}
    damaged = ""
    with open(broken, "rb") as src, open(fixed, "wb") as dst:
        writer = Writer(dst, compression=CompressionType.ZSTD)
        writer.start(profile="ros2", library="ghv_ros recover")
        schema_ids: dict[int, int] = {}
        channel_ids: dict[int, int] = {}
        try:
            for record in StreamReader(src, validate_crcs=True).records:
                if isinstance(record, Schema):
                    schema_ids[record.id] = writer.register_schema(record.name, record.encoding, record.data)
                    counts["schemas"] += 1
                elif isinstance(record, Channel):
                    channel_ids[record.id] = writer.register_channel(
                        record.topic, record.message_encoding, schema_ids.get(record.schema_id, 0),
                        dict(record.metadata))
                    counts["channels"] += 1
                elif isinstance(record, Message):
                    writer.add_message(channel_ids[record.channel_id], record.log_time, record.data,
                                       record.publish_time, record.sequence)
                    counts["messages"] += 1
                elif isinstance(record, Metadata):
                    writer.add_metadata(record.name, dict(record.metadata))
                    counts["metadata"] += 1
        except Exception as exc:  # noqa: BLE001 - the damaged tail ends the copy; it is reported
            damaged = f"{type(exc).__name__}: {exc}"
        writer.finish()
    counts["damaged_tail"] = damaged
    return counts
