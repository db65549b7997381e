"""The leading stamp of a serialised message, read from its CDR bytes (recording/cdr.py)."""

from builtin_interfaces.msg import Time
from ghv_msgs.msg import SurfaceCommand
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock

from ghv_ros.recording.cdr import cdr_stamp, cdr_stamp_ns


def test_stamp_of_a_header_message_and_of_clock():
    cmd = SurfaceCommand()
    cmd.header.stamp = Time(sec=12, nanosec=340_000_000)
    assert cdr_stamp(serialize_message(cmd)) == (12, 340_000_000)
    assert cdr_stamp_ns(serialize_message(Clock(clock=Time(sec=3, nanosec=5))), -1) == 3_000_000_005


def test_bytes_that_cannot_hold_a_stamp_give_none_or_the_default():
    assert cdr_stamp(b"\x00\x01\x00\x00\x01") is None                  # too short
    assert cdr_stamp(b"\x00\x07\x00\x00" + bytes(8)) is None           # not plain CDR
    bad_nsec = b"\x00\x01\x00\x00" + (1).to_bytes(4, "little") + (2_000_000_000).to_bytes(4, "little")
    assert cdr_stamp_ns(bad_nsec, 42) == 42
