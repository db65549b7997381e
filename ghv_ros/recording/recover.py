"""Recover an MCAP file whose writer was killed (SIGKILL, power loss) before it finished.

Such a file has a valid header and every chunk that was completely written, then a truncated
record and no summary. ``recover`` streams the records in order (CRCs checked), keeps every schema,
channel, metadata record and message up to the first damaged record, and writes them to a new,
finished file (summary, index, footer). Messages of the chunk being filled at the moment of the
kill are lost; the recorder's chunk size bounds how many (README, "Recording").

A killed recorder leaves its temporary file (``output_path.partial_path``) beside the output it
did not finish; ``recover_run(output)`` makes the finished ``output`` of it. The finished file is
written under a temporary name and renamed into place only when at least one message was
recovered, so a failed recovery leaves no output file.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from mcap.records import Channel, DataEnd, Message, Metadata, Schema
from mcap.stream_reader import StreamReader
from mcap.writer import CompressionType, Writer

from ghv_ros.recording.check import check_mcap_start
from ghv_ros.recording.output_path import (check_writable_path, is_locked, partial_path, publish,
                                           umasked)


def source_of(broken: str | os.PathLike) -> Path:
    """The file to read for ``broken``: the file itself, or, where there is none, the temporary
    file a killed recorder left for that output path."""
    p = Path(broken)
    if not os.path.lexists(p) and os.path.lexists(partial_path(p)):
        return partial_path(p)
    return p


def _check_source(src: Path) -> None:
    if is_locked(src):
        raise ValueError(f"{src} is being written now by a running recorder")
    check_mcap_start(src)  # exists, is a file, not empty, begins as MCAP does


def recover(broken: str | os.PathLike, fixed: str | os.PathLike, overwrite: bool = False) -> dict:
    """Copy what is intact from ``broken`` into a finished file ``fixed``; return counts (and
    ``damaged_tail``: what ended the copy, empty for a complete file). ValueError, with one line,
    when nothing can be recovered or ``fixed`` cannot be written (an existing ``fixed`` only with
    ``overwrite``); ``fixed`` is then left as it was."""
    src = Path(broken)
    _check_source(src)
    out = check_writable_path(fixed, overwrite)
    counts = {"schemas": 0, "channels": 0, "messages": 0, "metadata": 0}
    damaged = ""
    fd, temp = tempfile.mkstemp(dir=out.parent, prefix=f".{out.name}.", suffix=".recovering")
    os.fchmod(fd, umasked(0o666))
    dst = os.fdopen(fd, "wb")
    try:
        with open(src, "rb") as f:
            writer = Writer(dst, compression=CompressionType.ZSTD)
            writer.start(profile="ros2", library="ghv_ros recover")
            schema_ids: dict[int, int] = {}
            channel_ids: dict[int, int] = {}
            try:
                for record in StreamReader(f, validate_crcs=True).records:
                    if isinstance(record, Schema) and record.id not in schema_ids:
                        schema_ids[record.id] = writer.register_schema(
                            record.name, record.encoding, record.data)
                        counts["schemas"] += 1
                    elif isinstance(record, Channel) and record.id not in channel_ids:
                        channel_ids[record.id] = writer.register_channel(
                            record.topic, record.message_encoding,
                            schema_ids.get(record.schema_id, 0), dict(record.metadata))
                        counts["channels"] += 1
                    elif isinstance(record, Message):
                        writer.add_message(channel_ids[record.channel_id], record.log_time,
                                           record.data, record.publish_time, record.sequence)
                        counts["messages"] += 1
                    elif isinstance(record, Metadata):
                        writer.add_metadata(record.name, dict(record.metadata))
                        counts["metadata"] += 1
                    elif isinstance(record, DataEnd):
                        break  # a finished file: the summary section that follows repeats it
            except Exception as exc:  # noqa: BLE001 - the damaged tail ends the copy (reported)
                damaged = f"{type(exc).__name__}: {exc}"
            writer.finish()
        if counts["messages"] == 0:
            why = f" (stopped at {damaged})" if damaged else ""
            raise ValueError(f"{src}: no complete message to recover{why}")
        publish(dst, temp, out, overwrite)
    except BaseException:
        dst.close()
        if os.path.lexists(temp):
            os.unlink(temp)
        raise
    counts["damaged_tail"] = damaged
    return counts


def recover_run(output: str | os.PathLike, overwrite: bool = False) -> dict:
    """Finish the run a killed recorder was writing to ``output``: recover its temporary file
    into ``output`` (an existing ``output`` only with ``overwrite``), then delete the temporary
    file. Returns the counts of ``recover``."""
    out = Path(output)
    temp = partial_path(out)
    if not os.path.lexists(temp):
        if os.path.lexists(out):
            raise ValueError(f"{out} has no temporary file of a killed recorder ({temp}); to "
                             f"recover {out} itself, name the new file: ghv recover {out} FIXED")
        raise ValueError(f"neither {out} nor its temporary file {temp} exists")
    if is_locked(temp):
        raise ValueError(f"{out} is being recorded now (a running recorder holds {temp})")
    if os.path.lexists(out) and not overwrite:
        raise ValueError(f"{out} exists; --overwrite replaces it with the recovered run, "
                         f"or name the new file: ghv recover {out} FIXED")
    counts = recover(temp, out, overwrite)
    os.unlink(temp)
    return counts
