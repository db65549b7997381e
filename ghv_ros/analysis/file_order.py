"""Reading a recorded MCAP in memory that does not depend on its length: the few summary records
the streaming analysis needs, and the messages in file order.

``mcap``'s indexed reader (log-time order) first loads the whole summary section, whose chunk
indexes grow with the file (~2.4 kB per 256 KiB chunk: ~7 MB for an hour of the graph), and
orders the messages in a heap. The recorder writes each topic's samples in the order they
arrive, which is their stamp (= log time) order, so reading the file front to back gives each
topic's samples in the same order as the indexed reader does; only the interleaving of topics
differs, which the streaming accumulators do not depend on.

* ``summary_records(f)``: the MCAP metadata records and the message count per topic, read
  through the summary offsets (the statistics, channel and metadata-index groups only), or
  (None, None) for a file without them;
* ``messages_in_file_order(f)``: (schema, channel, message) front to back, one chunk in memory;
  raises ``OutOfOrder`` at the first message logged earlier than the one before it on its
  topic (then the file must be read in log-time order to give the loader's arrays).
"""

from __future__ import annotations

import io

from mcap.records import Channel, DataEnd, Footer, Message, Metadata, MetadataIndex, Schema, Statistics, SummaryOffset
from mcap.opcode import Opcode
from mcap.stream_reader import MAGIC_SIZE, StreamReader

#: bytes of the footer record (opcode, length, summary_start, summary_offset_start, crc)
FOOTER_SIZE = 1 + 8 + 8 + 8 + 4


class OutOfOrder(Exception):
    """A topic's log times decrease in file order."""


def _records_at(f, offset: int):
    f.seek(offset)
    return StreamReader(f, skip_magic=True).records


def summary_records(f) -> tuple[dict[str, dict[str, str]] | None, dict[str, int] | None]:
    """(metadata records by name, message count per topic) of the open MCAP ``f``, from its
    summary offsets; (None, None) when the file has none (unfinished, or written without)."""
    try:
        f.seek(-(FOOTER_SIZE + MAGIC_SIZE), io.SEEK_END)
        footer = next(StreamReader(f, skip_magic=True).records)
    except Exception:  # noqa: BLE001 - too short or not ending in a footer: no summary
        return None, None
    if not isinstance(footer, Footer) or footer.summary_offset_start == 0:
        return None, None
    groups: dict[int, SummaryOffset] = {}
    for record in _records_at(f, footer.summary_offset_start):
        if not isinstance(record, SummaryOffset):
            break
        groups[record.group_opcode] = record
    if Opcode.STATISTICS not in groups or Opcode.CHANNEL not in groups:
        return None, None
    stats = next(_records_at(f, groups[Opcode.STATISTICS].group_start))
    channels: dict[int, Channel] = {}
    for record in _records_at(f, groups[Opcode.CHANNEL].group_start):
        if not isinstance(record, Channel):
            break
        channels[record.id] = record
    if not isinstance(stats, Statistics):
        return None, None
    counts: dict[str, int] = {}
    for cid, n in stats.channel_message_counts.items():
        if cid in channels:
            topic = channels[cid].topic
            counts[topic] = counts.get(topic, 0) + n
    indexes = []
    if Opcode.METADATA_INDEX in groups:
        for record in _records_at(f, groups[Opcode.METADATA_INDEX].group_start):
            if not isinstance(record, MetadataIndex):
                break
            indexes.append(record.offset)
    metadata: dict[str, dict[str, str]] = {}
    for offset in indexes:
        record = next(_records_at(f, offset))
        if isinstance(record, Metadata):
            metadata[record.name] = dict(record.metadata)
    return metadata, counts


def messages_in_file_order(f):
    """(schema, channel, message) of the open MCAP ``f`` front to back (see the module
    docstring); ``OutOfOrder`` if a topic's log times decrease."""
    f.seek(0)
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    last: dict[str, int] = {}
    for record in StreamReader(f).records:
        if isinstance(record, Message):
            channel = channels[record.channel_id]
            if record.log_time < last.get(channel.topic, record.log_time):
                raise OutOfOrder(channel.topic)
            last[channel.topic] = record.log_time
            yield schemas.get(channel.schema_id), channel, record
        elif isinstance(record, Schema):
            schemas[record.id] = record
        elif isinstance(record, Channel):
            channels[record.id] = record
        elif isinstance(record, DataEnd):  # the summary section follows
            return
