"""Make a recorded run a rosbag2 bag: a folder with the MCAP file and rosbag2's metadata.yaml.

``ros2 bag info/play`` and other rosbag2 readers (for example the ``rosbags`` library) open bag
*folders*; the recorder writes a single MCAP file. ``export_bag(run.mcap, folder)`` puts a copy of
the file into ``folder`` (a reflink where the file system shares blocks between files, else a plain
copy: the bag never changes with its source path) with a ``metadata.yaml`` (format version 5)
built from the file's summary: topics with types, serialisation format, QoS and message counts;
start and duration. The bag is built in a temporary folder beside ``folder`` and renamed onto it
when complete, so a failure leaves no bag folder.
"""

from __future__ import annotations

import errno
import fcntl
import os
import shutil
import tempfile
from pathlib import Path
from typing import BinaryIO

import yaml
from mcap.reader import make_reader

from ghv_ros.recording.output_path import umasked

#: ioctl FICLONE (linux/fs.h, _IOW(0x94, 9, int)): the destination shares the source's blocks.
FICLONE = 0x40049409
#: errno of FICLONE where the file system (or the pair of files) cannot share blocks.
_NO_REFLINK = {errno.EOPNOTSUPP, errno.ENOTTY, errno.EXDEV, errno.EINVAL, errno.ENOSYS,
               errno.EPERM, errno.EBADF}


def copy_file(src: BinaryIO, dst: BinaryIO) -> str:
    """Copy the open file ``src`` (whole) into the empty open file ``dst``: a reflink (FICLONE)
    where the file system supports it, else a plain copy. Returns "reflink" or "copy"."""
    try:
        fcntl.ioctl(dst.fileno(), FICLONE, src.fileno())
        return "reflink"
    except OSError as exc:
        if exc.errno not in _NO_REFLINK:
            raise
    src.seek(0)
    shutil.copyfileobj(src, dst, 1 << 20)
    return "copy"


def export_bag(mcap_path: str, folder: str) -> Path:
    from ghv_ros.recording.check import check_recording

    src = check_recording(mcap_path)
    out = Path(folder)
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        raise ValueError(f"bag folder {out} exists and is not an empty folder")
    try:
        f = open(src, "rb")
    except IsADirectoryError:
        raise ValueError(f"{src} is a folder, not an MCAP file") from None
    except OSError as exc:
        raise ValueError(f"{src}: {exc.strerror}") from None
    with f:  # one open file for the summary and the copy: the same file even if src is replaced
        try:
            summary = make_reader(f).get_summary()
        except Exception as exc:  # noqa: BLE001 - any parse failure: not a finished MCAP file
            raise ValueError(f"{src} is not a finished MCAP file "
                             f"({type(exc).__name__}: {exc})") from None
        if summary is None or summary.statistics is None:
            raise ValueError(f"{src}: no summary section (finish or recover the file first)")
        try:
            out.parent.mkdir(parents=True, exist_ok=True)
            build = Path(tempfile.mkdtemp(dir=out.parent, prefix=f".{out.name}.",
                                          suffix=".partial"))
        except (FileExistsError, NotADirectoryError):
            raise ValueError(f"bag folder {out}: a parent of it is a file, not a folder") from None
        except OSError as exc:
            raise ValueError(f"bag folder {out}: cannot write in {out.parent}: "
                             f"{exc.strerror}") from None
        try:
            name = src.stem + "_0.mcap"
            with open(build / name, "xb") as dst:
                copy_file(f, dst)
            info = yaml.safe_dump(_metadata(summary, name), sort_keys=False)
            (build / "metadata.yaml").write_text(info)
            os.chmod(build, umasked(0o777))  # mkdtemp makes it private
            os.rename(build, out)   # onto nothing or onto an empty folder
        except BaseException:
            shutil.rmtree(build, ignore_errors=True)
            raise
    return out


def _metadata(summary, name: str) -> dict:
    """rosbag2's metadata.yaml (version 5) of a single-file bag, from the MCAP summary."""
    stats = summary.statistics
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
                   "duration": {"nanoseconds": duration},
                   "message_count": int(stats.message_count)}],
    }}
    return info
