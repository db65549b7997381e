"""The streaming loader (``analysis.load.load_run``) gives what the former whole-file loader gave,
value for value and dtype for dtype, on the awkward columns too (arrays that change length, empty
string arrays, uint64 counters, strings), and its ``fields`` selection keeps only what it names.

The file is a real MCAP (``RunWriter``) of messages serialised to CDR by rclpy; the expected
columns come from an independent statement of the former rule applied to the messages decoded
with mcap-ros2-support (every message kept, then the columns built)."""

from __future__ import annotations

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from ghv_ros.analysis.load import load_run
from ghv_ros.recording.mcap_writer import RunWriter

N = 40


def _diag(k: int):
    from ghv_msgs.msg import AdaptiveDiagnostics

    m = AdaptiveDiagnostics()
    m.header.stamp.sec, m.header.stamp.nanosec = k // 100, (k % 100) * 10_000_000
    m.law, m.level = "bfsc", "position"
    m.tracking_error = [0.1 * k, -0.2 * k, 1e-300 * k]                 # fixed length: (n, 3)
    m.weights = [float(i) for i in range(2 if k < N // 2 else 3)]       # changes length: a list
    m.weights_shape = [2, 1]                                            # uint32[]: float (n, 2)
    m.rejected_inputs = [k, 2**53 - 1]                                  # uint64[] as float
    m.dropped_inputs = [2**60 + k] if k == N - 1 else [0]               # last one inexact as float64
    m.projection_active = k % 3 == 0                                    # bool: bool (n,)
    m.clipped_references = 7 * k                                        # uint64: int64 (n,)
    m.stale_inputs = []                                                 # always empty: (n, 0)
    m.slow_inputs = ["estimate/state"] if k == 5 else []                # strings, varying: list
    m.input_topics = ["estimate/state", "reference/command"]            # strings, fixed: list
    m.adaptive_term = [float("nan"), k * 1.0]
    return m


def _state(k: int):
    from ghv_msgs.msg import VehicleState

    m = VehicleState(vehicle="ghv6dof", alpha=0.001 * k, airspeed=6000.0 + k)
    m.header.stamp.sec, m.header.stamp.nanosec = k // 100, (k % 100) * 10_000_000
    return m


def _clock(k: int):
    from rosgraph_msgs.msg import Clock

    m = Clock()
    m.clock.sec, m.clock.nanosec = k // 100, (k % 100) * 10_000_000
    return m


@pytest.fixture(scope="module")
def mcap_file(tmp_path_factory):
    from rclpy.serialization import serialize_message

    path = tmp_path_factory.mktemp("load") / "awkward.mcap"
    w = RunWriter(str(path), chunk_size=4096)  # many chunks: the reader streams across them
    topics = {"/control/position_diagnostics": ("ghv_msgs/msg/AdaptiveDiagnostics", _diag),
              "/truth/state": ("ghv_msgs/msg/VehicleState", _state),
              "/clock": ("rosgraph_msgs/msg/Clock", _clock)}
    for topic, (msg_type, _) in topics.items():
        w.add_channel(topic, msg_type)
    for k in range(N):
        for topic, (_, make) in topics.items():
            stamp = k * 10_000_000
            w.write(topic, serialize_message(make(k)), stamp, stamp + 12345)
    w.add_metadata("ghv_ros", {"version": "test"})
    w.finish()
    return path


def _former_columns(path):
    """Every message decoded and kept, then the former rule per field."""
    per_topic: dict[str, tuple[list, list, list]] = {}
    with open(path, "rb") as f:
        for _, channel, message, msg in make_reader(f, decoder_factories=[DecoderFactory()]).iter_decoded_messages():
            ts, lts, msgs = per_topic.setdefault(channel.topic, ([], [], []))
            st = msg.header.stamp if hasattr(msg, "header") else msg.clock
            ts.append(st.sec + 1e-9 * st.nanosec)
            lts.append(message.publish_time * 1e-9)
            msgs.append(msg)
    out = {}
    for topic, (ts, lts, msgs) in per_topic.items():
        cols = {}
        for name in (n for n in msgs[0].__slots__ if n != "header"):
            values = [getattr(m, name) for m in msgs]
            if isinstance(values[0], (bool, int, float)):
                cols[name] = np.asarray(values)
            elif isinstance(values[0], list):
                try:
                    cols[name] = np.asarray(values, dtype=float) if len({len(v) for v in values}) == 1 else values
                except ValueError:
                    cols[name] = values
            else:
                cols[name] = values
        out[topic] = (np.asarray(ts), np.asarray(lts), cols)
    return out


def _same(a, b) -> bool:
    if isinstance(a, np.ndarray):
        return isinstance(b, np.ndarray) and a.dtype == b.dtype and a.shape == b.shape and np.array_equal(
            a, b, equal_nan=a.dtype.kind == "f")
    if isinstance(a, list):
        return isinstance(b, list) and len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    if hasattr(a, "__slots__") and not isinstance(a, (int, float, str)):  # decoded Time of /clock
        return type(a).__name__ == type(b).__name__ and all(_same(getattr(a, s), getattr(b, s)) for s in a.__slots__)
    return type(a) is type(b) and (a == b or (a != a and b != b))


def test_streaming_loader_equals_the_former_loader(mcap_file):
    expected = _former_columns(mcap_file)
    run = load_run(str(mcap_file))
    assert set(run.topics) == set(expected)
    for topic, (t, lt, cols) in expected.items():
        d = run[topic]
        assert _same(d.t, t) and _same(d.log_t, lt), topic
        assert set(d.fields) == set(cols), (topic, set(d.fields) ^ set(cols))
        for name, col in cols.items():
            assert _same(d[name], col), (topic, name, d[name], col)
    d = run["control/position_diagnostics"]
    # The awkward columns are what the module docstring says they are.
    assert d["tracking_error"].shape == (N, 3) and d["stale_inputs"].shape == (N, 0)
    assert isinstance(d["weights"], list) and d["weights"][0] == [0.0, 1.0] and d["weights"][-1] == [0.0, 1.0, 2.0]
    assert d["dropped_inputs"].shape == (N, 1)  # one length: floats, as numpy rounds 2**60 + 39
    assert d["projection_active"].dtype == bool and d["clipped_references"].dtype == np.int64
    assert isinstance(d["slow_inputs"], list) and d["slow_inputs"][5] == ["estimate/state"]
    assert d["law"] == ["bfsc"] * N
    assert run.metadata["ghv_ros"] == {"version": "test"}


def test_field_selection_keeps_only_what_it_names(mcap_file):
    full = load_run(str(mcap_file))
    sel = load_run(str(mcap_file), fields={"truth/state": ["alpha", "no_such_field"], "*": ()})
    assert set(sel.topics) == set(full.topics)
    assert sorted(sel["truth/state"].fields) == ["alpha"]
    assert _same(sel["truth/state"]["alpha"], full["truth/state"]["alpha"])
    for topic in full.topics:  # stamps kept for every topic; /clock and the diagnostics undecoded
        assert _same(sel[topic].t, full[topic].t) and _same(sel[topic].log_t, full[topic].log_t), topic
    assert sel["clock"].fields == {} and sel["control/position_diagnostics"].fields == {}
    with pytest.raises(KeyError, match="fields=") as err:
        sel["truth/state"]["airspeed"]
    assert "alpha" in str(err.value)
    # A mapping without "*" leaves the other topics whole; topics= reads only those named.
    part = load_run(str(mcap_file), topics=["/truth/state"], fields={"/clock": ()})
    assert list(part.topics) == ["/truth/state"] and set(part["truth/state"].fields) == set(full["truth/state"].fields)
    one = load_run(str(mcap_file), fields=["alpha"])
    assert sorted(one["truth/state"].fields) == ["alpha"] and one["clock"].fields == {}
