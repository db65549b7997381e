"""Summary of a recorded run: per topic, type, message count, time span and mean rate."""

from __future__ import annotations

from mcap.reader import make_reader


def summarize(path: str) -> str:
    """Counts, span and mean rate of each topic of the finished recording ``path``
    (``RecordingError`` naming the file when it is not one)."""
    from ghv_ros.recording.check import check_recording, reading

    with reading(check_recording(path)):
        return _summarize(path)


def _summarize(path: str) -> str:
    with open(path, "rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        if summary is None or summary.statistics is None:
            raise ValueError(f"{path}: no summary section (file not finished; see README, Recording)")
        stats = summary.statistics
        lines = [f"{path}: {stats.message_count} messages, "
                 f"{(stats.message_end_time - stats.message_start_time) * 1e-9:.3f} s"]
        spans: dict[int, list[int]] = {}
        for _schema, channel, message in reader.iter_messages():
            span = spans.setdefault(channel.id, [message.log_time, message.log_time])
            span[1] = message.log_time
        for cid, channel in sorted(summary.channels.items(), key=lambda kv: kv[1].topic):
            n = stats.channel_message_counts.get(cid, 0)
            schema = summary.schemas[channel.schema_id].name
            rate = ""
            if n > 1:
                t0, t1 = spans[cid]
                if t1 > t0:  # e.g. the end-of-run publish counts all share one stamp
                    rate = f"{(n - 1) / ((t1 - t0) * 1e-9):8.1f} Hz"
            lines.append(f"  {channel.topic:32s} {schema:36s} {n:8d} {rate}")
        return "\n".join(lines)
