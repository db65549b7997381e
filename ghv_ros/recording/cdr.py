"""The stamp at the start of a serialised graph message, read without decoding it.

Every graph message starts with a ``std_msgs/Header`` or, for /clock, a
``builtin_interfaces/Time``: after the 4-byte CDR encapsulation header (byte 1: 0 big-endian,
1 little-endian) come ``sec`` (int32) and ``nanosec`` (uint32), bytes 4-12. The recorder logs
each message at this stamp; the analysis reads it for topics it does not decode.
"""

from __future__ import annotations

import struct


def cdr_stamp(data: bytes) -> tuple[int, int] | None:
    """(sec, nanosec) of the builtin_interfaces/Time at the start of CDR message ``data``, or
    None when the bytes cannot hold one (too short, or not a plain CDR encapsulation)."""
    if len(data) < 12 or data[0] != 0 or data[1] not in (0, 1):
        return None
    return struct.unpack("<iI" if data[1] == 1 else ">iI", data[4:12])


def cdr_stamp_ns(data: bytes, default: int) -> int:
    """The leading stamp of ``data`` in ns, or ``default`` when there is no valid one."""
    stamp = cdr_stamp(data)
    if stamp is None or stamp[0] < 0 or stamp[1] >= 1_000_000_000:
        return default
    return stamp[0] * 1_000_000_000 + stamp[1]
