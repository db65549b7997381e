"""Make a recorded run a rosbag2 bag: a folder with the MCAP file and rosbag2's metadata.yaml.

``ros2 bag info/play`` and other rosbag2 readers (for example the ``rosbags`` library) open bag
*folders*; the recorder writes a single MCAP file. ``export_bag(run.mcap, folder)`` puts a copy of
the file (or a hard link) into ``folder`` with a ``metadata.yaml`` (format version 5) built from the
file's summary: topics with types, serialisation format, QoS and message counts; start and duration.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import yaml
from mcap.reader import make_reader


def export_bag(mcap_path: str, folder: str) -> Path:
    src = Path(mcap_path)
    out = Path(folder)
    if out.exists() and any(out.iterdir()):
        raise ValueError(f"bag folder {out} exists and is not empty")
    out.mkdir(parents=True, exist_ok=True)
    with open(src, "rb") as f:
        summary = make_reader(f).get_summary()
    if summary is None or summary.statistics is None:
        raise ValueError(f"{src}: no summary section (finish or recover the file first)")
    stats = summary.statistics
    name = src.stem + "_0.mcap"
    try:
        os.link(src, out / name)
    except OSError:
        shutil.copyfile(src, out / name)
    topics = []
    for cid, ch in sorted(summary.channels.items()):
        topics.append({
            "topic_metadata": {
                "name": ch.topic,
                "type": summary.schemas[ch.schema_id].name,
                "serialization_format": ch.message_encoding,
                "offered_qos_profiles": ch.metadata.get("offered_qos_profiles", ""),
            },
            "message_count": int(stats.channel_message_counts.get(cid, 0)),
        })
    start = int(stats.message_start_time)
    duration = int(stats.message_end_time - stats.message_start_time)
    info = {"rosbag2_bagfile_information": {
        "version": 5,
        "storage_identifier": "mcap",
        "duration": {"nanoseconds": duration},
        "starting_time": {"nanoseconds_since_epoch": start},
        "message_count": int(stats.message_count),
        "topics_with_message_count": topics,
        "compression_format": "",
        "compression_mode": "",
        "relative_file_paths": [name],
        "files": [{"path": name, "starting_time": {"nanoseconds_since_epoch": start},
                   "duration": {"nanoseconds": duration}, "message_count": int(stats.message_count)}],
    }}
    (out / "metadata.yaml").write_text(yaml.safe_dump(info, sort_keys=False))
    return out
