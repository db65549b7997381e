"""Is a path a finished MCAP recording that can be read? One clear sentence when it is not.

``check_recording(path)`` is what ``ghv analyze``, ``ghv compare``, ``ghv info``, ``ghv replay``
and ``ghv bag`` ask before they read a run. It raises ``RecordingError`` (a ``ValueError``)
saying what is wrong with the file:

* it does not exist (and, where a killed recorder left its temporary file for that output
  path, that ``ghv recover PATH`` makes the run of it), or it is a folder, or it is empty;
* it is not an MCAP file (its first 8 bytes are not the MCAP magic);
* it is unfinished: MCAP ends with a footer and the magic again, and a file whose writer was
  killed has neither; ``ghv recover`` copies what is intact into a finished file;
* it is damaged inside (a record or chunk the ``mcap`` reader cannot decode), with the reader's
  own words.

``reading(path)`` is a context manager that turns an error of the ``mcap`` library raised while
a finished file is being read (a damaged chunk deep inside) into the same ``RecordingError``.
"""

from __future__ import annotations

import contextlib
import os
from pathlib import Path

from ghv_ros.recording.output_path import partial_path

MCAP_MAGIC = b"\x89MCAP0\r\n"
#: The footer record: opcode (1) + length (8) + summary start (8) + summary offset start (8) + CRC (4).
FOOTER_BYTES = 1 + 8 + 8 + 8 + 4

RECOVER_HINT = "`ghv recover {path}` writes a finished copy of what is intact"


class RecordingError(ValueError):
    """A path that is not a readable, finished MCAP recording; the message says why."""


def check_recording(path: str | os.PathLike) -> Path:
    """``path`` as a ``Path`` when it is a finished MCAP file; else ``RecordingError``."""
    p, size, tail = check_mcap_start(path)
    if size < 2 * len(MCAP_MAGIC) + FOOTER_BYTES or tail != MCAP_MAGIC:
        raise RecordingError(f"{p} is an unfinished MCAP file (no footer: its writer was stopped "
                             "before it closed the file); " + RECOVER_HINT.format(path=p))
    return p


def check_mcap_start(path: str | os.PathLike) -> tuple[Path, int, bytes]:
    """(path, size in bytes, its last 8 bytes) when ``path`` is a readable, non-empty file that
    begins with the MCAP magic (finished or not); else ``RecordingError``."""
    p = Path(path)
    if not os.path.lexists(p):
        partial = partial_path(p)
        if os.path.lexists(partial):
            raise RecordingError(f"{p} does not exist, but the temporary file of an unfinished recording "
                                 f"does ({partial}): " + RECOVER_HINT.format(path=p))
        raise RecordingError(f"{p} does not exist")
    if p.is_dir():
        bag_files = sorted(p.glob("*.mcap"))
        hint = f" (a bag folder? its recording is {bag_files[0]})" if len(bag_files) == 1 else ""
        raise RecordingError(f"{p} is a folder, not an MCAP file{hint}")
    try:
        size = p.stat().st_size
        with open(p, "rb") as f:
            head = f.read(len(MCAP_MAGIC))
            f.seek(max(0, size - len(MCAP_MAGIC)))
            tail = f.read(len(MCAP_MAGIC))
    except OSError as exc:
        raise RecordingError(f"{p}: cannot read it: {exc.strerror}") from None
    if size == 0:
        raise RecordingError(f"{p} is empty (0 bytes): not a recording")
    if head != MCAP_MAGIC:
        raise RecordingError(f"{p} is not an MCAP file (it does not begin with the MCAP magic bytes)")
    return p, size, tail


@contextlib.contextmanager
def reading(path: str | os.PathLike):
    """Run the enclosed reading of ``path``; an ``mcap`` decoding error becomes ``RecordingError``
    naming the file."""
    from mcap.exceptions import McapError
    from mcap.stream_reader import CRCValidationError

    try:
        yield
    except (McapError, CRCValidationError) as exc:
        raise RecordingError(f"{path} is damaged ({type(exc).__name__}: {exc}); "
                             + RECOVER_HINT.format(path=path)) from None
