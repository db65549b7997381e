"""Load a recorded run (MCAP) into numpy arrays, per topic and field. Needs no ROS runtime.

``load_run(path, topics=None, fields=None)`` reads the file chunk by chunk (``mcap``'s indexed
reader, log-time order) and returns a ``Run``:

* ``run.topics["/truth/state"].t``  — header stamps, s (simulated time of each sample);
* ``run.topics["/truth/state"].log_t`` — the recorder's receive times, s (MCAP publish_time;
  the MCAP log_time is the sample's stamp);
* ``run.topics["/truth/state"]["alpha"]`` — a field as an array: scalars give shape (n,),
  fixed-length arrays (n, k), strings a list;
* ``run.metadata`` — the MCAP metadata records (run parameters, seed, software version).

Memory: the loader streams. Each message is decoded (``mcap-ros2-support``), its stamps and the
kept fields are appended to compact per-field storage (``array('d')`` of float64 for float
scalars and for numeric arrays of one length, ``array('b')``/``array('q')`` for bool/int
scalars, one copy of each distinct string and of a list equal to the previous row) and the
message object is dropped, so resident memory grows with the columns kept (8 bytes per float
per sample), not with the decoded messages. ``fields`` limits what is kept per topic; a topic
asked for with no fields (``fields={"/clock": ()}``) keeps only its two time columns and, when
its messages start with a ``Header`` or a ``Time`` (every graph message, ``/clock``), is not
decoded at all: the stamp is read from CDR bytes 4-12. The arrays are those the former
whole-file loader gave, value for value and dtype for dtype (a numeric array field that changes
length, or holds anything but numbers, falls back to a list of the decoded values, then to the
former rule: one length gives a float array, else the list).

``run_from_sim(result)`` gives the in-process runner's arrays (``ghv sim``, ``sim.runner.run``)
the same form, so that the metrics (``analysis.metrics.run_metrics``) and figures take either.

``load_run`` keeps whole columns (memory grows with the run): the API for full arrays. ``ghv
analyze`` does not use it; it reads with the same decoding loop (``_add_messages``) and hands
the rows to its accumulators chunk by chunk (``analysis.stream``).
"""

from __future__ import annotations

from array import array
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field

import numpy as np
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from ghv_ros.models.ghv.state import STATE_FIELDS
from ghv_ros.recording.cdr import cdr_stamp


@dataclass
class TopicData:
    topic: str
    schema: str
    t: np.ndarray
    log_t: np.ndarray
    fields: dict[str, object] = field(default_factory=dict)

    def __getitem__(self, name: str):
        try:
            return self.fields[name]
        except KeyError:
            raise KeyError(f"topic {self.topic} ({self.schema}) has no field {name!r}; "
                           f"fields: {sorted(self.fields)} (a load_run(fields=...) selection "
                           "keeps only the fields it names)") from None

    def __len__(self) -> int:
        return len(self.t)


@dataclass
class Run:
    path: str
    topics: dict[str, TopicData]
    metadata: dict[str, dict[str, str]]

    def __getitem__(self, topic: str) -> TopicData:
        key = topic if topic.startswith("/") else "/" + topic
        try:
            return self.topics[key]
        except KeyError:
            raise KeyError(f"{self.path} has no messages on {key}; topics: {sorted(self.topics)}") from None

    def has(self, topic: str) -> bool:
        key = topic if topic.startswith("/") else "/" + topic
        return key in self.topics and len(self.topics[key]) > 0


def _stamp(msg) -> float:
    header = getattr(msg, "header", None)
    if header is not None:
        return header.stamp.sec + 1e-9 * header.stamp.nanosec
    clock = getattr(msg, "clock", None)  # rosgraph_msgs/Clock
    return clock.sec + 1e-9 * clock.nanosec if clock is not None else float("nan")


def _leading_time(msg):
    """The builtin_interfaces/Time a decoded message starts with (Header stamp or Clock), or None."""
    slots = getattr(msg, "__slots__", None)
    if not slots:
        return None
    if slots[0] == "header":
        return msg.header.stamp
    if slots[0] == "clock":
        return msg.clock
    return None


def _old_rule(values: list):
    """The former loader's rule for a column it kept as a list of sequences: one length for all
    rows gives a float array (n, k) if the elements convert, else the list."""
    try:
        return np.asarray(values, dtype=float) if len({len(v) for v in values}) == 1 else values
    except (TypeError, ValueError):
        return values


class _Column:
    """One field of one topic, appended to sample by sample (compact storage, see the module
    docstring). ``kind`` is fixed by the first sample, as the former loader decided by it."""

    __slots__ = ("kind", "data", "width", "elem", "rows", "strings")

    def __init__(self, v0) -> None:
        self.width: int | None = None
        self.elem: type | None = None
        self.rows = 0
        self.strings: dict[str, str] = {}
        if isinstance(v0, bool):
            self.kind, self.data = "bool", array("b")
        elif isinstance(v0, int):
            self.kind, self.data = "int", array("q")
        elif isinstance(v0, float):
            self.kind, self.data = "float", array("d")
        elif isinstance(v0, (np.floating, np.integer)):
            self.kind, self.data = "scalar_list", []
        elif isinstance(v0, str):
            self.kind, self.data = "str", []
        elif isinstance(v0, (list, tuple, np.ndarray)):
            self.kind, self.data = "seq", array("d")
        else:
            self.kind, self.data = "list", []

    def append(self, v) -> None:
        kind = self.kind
        if kind == "float" or kind == "bool":
            self.data.append(v)
        elif kind == "int":
            try:
                self.data.append(v)
            except OverflowError:  # beyond int64: keep Python ints, numpy decides as before
                self.kind, self.data = "scalar_list", self.data.tolist()
                self.data.append(v)
        elif kind == "seq":
            self._append_seq(v)
        elif kind == "seq_list":
            # A row equal to the previous one (e.g. the surface names of every actuator sample)
            # is kept as that same list object: equal values, one copy.
            self.data.append(self.data[-1] if self.data and v == self.data[-1] else v)
        elif kind == "str":
            self.data.append(self.strings.setdefault(v, v))
        else:
            self.data.append(v)

    def _append_seq(self, v) -> None:
        n = len(v)
        if self.width is None:
            self.width = n
        if n == self.width and isinstance(v, list) and self._numeric(v):
            self.data.extend(v)  # array('d') stores ints and bools as their float64 values
            self.rows += 1
            return
        # Fall back to the decoded values: the earlier rows rebuilt exactly (floats, or ints and
        # bools that round-trip through float64), then the former rule at the end.
        w, flat, cast = self.width, self.data.tolist(), self.elem or float
        rows = [[cast(x) for x in flat[i * w:(i + 1) * w]] for i in range(self.rows)]
        self.kind, self.data = "seq_list", rows
        self.append(v)

    def _numeric(self, v: list) -> bool:
        """Elements of one numeric type (that of the first non-empty row; a typed ROS array holds
        one type) whose float64 value is exact, as the former ``np.asarray(values, dtype=float)``
        made them."""
        if not v:
            return True
        e = type(v[0])
        if self.elem is None:
            if e not in (float, int, bool):
                return False
            self.elem = e
        if e is not self.elem:
            return False
        return e is not int or (-(2 ** 53) < min(v) and max(v) < 2 ** 53)

    def finish(self, n: int):
        kind = self.kind
        if kind == "float":
            return np.frombuffer(self.data, dtype=np.float64)
        if kind == "bool":
            return np.frombuffer(self.data, dtype=np.int8).astype(bool)
        if kind == "int":
            return np.frombuffer(self.data, dtype=np.int64)
        if kind == "scalar_list":
            return np.asarray(self.data)
        if kind == "seq":
            return np.frombuffer(self.data, dtype=np.float64).reshape(self.rows, self.width or 0)
        if kind == "seq_list":
            return _old_rule(self.data)
        return self.data  # strings, other values: a list, as before


class _TopicColumns:
    """Stamps and kept fields of one topic while the file is read."""

    def __init__(self, topic: str, schema: str, wanted: set[str] | None) -> None:
        self.topic, self.schema, self.wanted = topic, schema, wanted
        self.t = array("d")
        self.log_t = array("d")
        self.columns: dict[str, _Column] | None = None
        self.raw_stamps = False  # stamps read from the CDR bytes, no decoding
        self.checked_raw = False

    def __len__(self) -> int:
        return len(self.t)

    def add_decoded(self, msg, publish_time_ns: int) -> None:
        self.t.append(_stamp(msg))
        self.log_t.append(publish_time_ns * 1e-9)
        if self.columns is None:
            names = [n for n in getattr(msg, "__slots__", []) if n != "header"] or [
                n for n in vars(msg) if not n.startswith("_") and n != "header"]
            if self.wanted is not None:
                names = [n for n in names if n in self.wanted]
            self.columns = {name: _Column(getattr(msg, name)) for name in names}
        for name, col in self.columns.items():
            col.append(getattr(msg, name))

    def finish(self) -> TopicData:
        n = len(self.t)
        cols = {name: col.finish(n) for name, col in (self.columns or {}).items()}
        # np.frombuffer: views of the arrays' own memory (writable), no copy
        return TopicData(self.topic, self.schema, np.frombuffer(self.t, dtype=np.float64),
                         np.frombuffer(self.log_t, dtype=np.float64), cols)

    def take(self) -> TopicData:
        """The rows so far as a ``TopicData`` (a chunk of the topic); the columns start empty
        again (a chunk's column kinds are set by its own first sample)."""
        chunk = self.finish()
        self.t, self.log_t = array("d"), array("d")
        self.columns = None
        return chunk


def _wanted_fields(fields, topic: str) -> set[str] | None:
    if fields is None:
        return None
    if isinstance(fields, Mapping):
        for key in (topic, topic.lstrip("/"), "*"):
            if key in fields:
                return set(fields[key])
        return None
    return set(fields)


def _add_messages(f, path: str, per_topic: dict[str, _TopicColumns], topics=None, fields=None, records=None):
    """Read the MCAP file ``f`` (open, binary) message by message in log-time order (or the
    (schema, channel, message) of ``records``), adding each to its topic's columns in
    ``per_topic`` (created on a topic's first message); yields those columns after each message,
    so that a caller can take the rows so far (``_TopicColumns.take``) and go on in bounded
    memory (``analysis.stream``)."""
    decoders: dict[int, object] = {}
    factory = DecoderFactory()
    if records is None:
        records = make_reader(f).iter_messages(topics=topics)
    for schema, channel, message in records:
        cols = per_topic.get(channel.topic)
        if cols is None:
            cols = per_topic[channel.topic] = _TopicColumns(
                channel.topic, schema.name if schema is not None else "",
                _wanted_fields(fields, channel.topic))
        if cols.raw_stamps:
            stamp = cdr_stamp(message.data)
            if stamp is not None:
                cols.t.append(stamp[0] + 1e-9 * stamp[1])
                cols.log_t.append(message.publish_time * 1e-9)
                yield cols
                continue
            cols.raw_stamps = False  # not this layout after all: decode from here on
        decoder = decoders.get(message.channel_id)
        if decoder is None:
            decoder = factory.decoder_for(channel.message_encoding, schema)
            if decoder is None:
                raise ValueError(f"{path}: no decoder for topic {channel.topic} (message encoding "
                                 f"{channel.message_encoding!r}, schema "
                                 f"{getattr(schema, 'encoding', None)!r}); load_run reads ros2msg/CDR")
            decoders[message.channel_id] = decoder
        msg = decoder(message.data)
        first = cols.columns is None
        cols.add_decoded(msg, message.publish_time)
        if first and not cols.columns and not cols.checked_raw:
            # Nothing kept but the stamps: when the CDR bytes give the decoded stamp, the
            # rest of this topic is read without decoding.
            lead, raw = _leading_time(msg), cdr_stamp(message.data)
            cols.raw_stamps = lead is not None and raw == (lead.sec, lead.nanosec)
            cols.checked_raw = True
        yield cols


def read_metadata(f) -> dict[str, dict[str, str]]:
    """The MCAP metadata records of the open file ``f`` (run parameters, seed, software
    version, loss accounting); none for an unfinished file (no metadata index)."""
    metadata: dict[str, dict[str, str]] = {}
    f.seek(0)
    try:
        for record in make_reader(f).iter_metadata():
            metadata[record.name] = dict(record.metadata)
    except Exception:  # noqa: BLE001 - an unfinished file has no metadata index
        pass
    return metadata


def load_run(path: str, topics: Iterable[str] | None = None,
             fields: Mapping[str, Iterable[str]] | Iterable[str] | None = None) -> Run:
    """Read an MCAP file written by the recorder (or any ros2msg/CDR MCAP), streaming.

    ``topics``: topics to read (with their leading "/", as recorded; None: all). ``fields``: the
    fields to keep — a mapping topic -> field names (topic keys with or without the leading "/";
    the key "*" for every topic not named, else such a topic keeps all its fields; an empty
    selection keeps only ``t`` and ``log_t``), or one list of names for every topic; None keeps every field. Names a topic does not have
    are ignored (asking for them later raises ``KeyError``)."""
    if isinstance(topics, str):
        topics = [topics]
    topics = None if topics is None else list(topics)
    per_topic: dict[str, _TopicColumns] = {}
    with open(path, "rb") as f:
        for _ in _add_messages(f, path, per_topic, topics, fields):
            pass
        metadata = read_metadata(f)
    data = {topic: cols.finish() for topic, cols in per_topic.items()}
    return Run(path, data, metadata)


#: ``ghv sim`` array name -> recorded message field, where they differ
_RENAMED = {"truth/state": {"qbar": "dynamic_pressure"}}


def parameter_changes(path: str) -> list[tuple[float, str, dict]]:
    """The parameter changes made in flight in the recorded run ``path`` (its
    ``/ghv/parameter_changes``), as ``ghv sim``'s ``tuning`` argument takes them: a list of
    ``(t_s, node, {name: new value})``, one entry per node and instant, in time order (t_s the
    instant from which the values apply). Empty for a run without changes."""
    import json

    from ghv_ros.topics import PARAMETER_CHANGES

    run = load_run(path, topics=[PARAMETER_CHANGES])
    if PARAMETER_CHANGES not in run.topics:
        return []
    col = run.topics[PARAMETER_CHANGES]
    batches: dict[tuple[int, str], dict] = {}
    for t, node, name, value in zip(col.t, col["node"], col["name"], col["new_value"]):
        batches.setdefault((int(round(float(t) * 1e9)), node), {})[name] = json.loads(value)
    return [(t_ns / 1e9, node, gains) for (t_ns, node), gains in sorted(batches.items())]


def _stamps_as_loaded(t: np.ndarray) -> np.ndarray:
    """Sample times t = k·P (s) as ``load_run`` gives them from a header stamp: sec + 1e-9·nanosec
    of the integer-ns stamp (that sum and k·P·1e-9 may differ in the last bit)."""
    ns = np.rint(np.asarray(t, dtype=float) * 1e9).astype(np.int64)
    return (ns // 1_000_000_000).astype(float) + 1e-9 * (ns % 1_000_000_000).astype(float)


def run_from_sim(result, path: str = "<ghv sim>") -> Run:
    """A ``Run`` of the in-process runner's result (``SimResult.streams``: per stream, "t" in s
    and one array per quantity): stamps as ``load_run`` makes them, the state vector ``x`` split
    into the message fields (ft/s, rad, rad/s, ft), the other arrays under their message field
    names. No MCAP, no ROS: the same metric code then runs on the in-process arrays."""
    topics: dict[str, TopicData] = {}
    for stream, arrays in result.streams.items():
        fields: dict[str, object] = {}
        for name, values in arrays.items():
            if name == "t":
                continue
            values = np.asarray(values)
            if name == "x" and values.ndim == 2 and values.shape[1] == len(STATE_FIELDS):
                fields.update({f: values[:, i] for i, f in enumerate(STATE_FIELDS)})
            else:
                fields[_RENAMED.get(stream, {}).get(name, name)] = values
        t = _stamps_as_loaded(arrays["t"])
        key = "/" + stream.lstrip("/")
        topics[key] = TopicData(key, "ghv sim", t, t.copy(), fields)
    return Run(path, topics, {})
