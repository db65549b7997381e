"""Load a recorded run (MCAP) into numpy arrays, per topic and field. Needs no ROS runtime.

``load_run(path)`` decodes every message with ``mcap-ros2-support`` and returns a ``Run``:

* ``run.topics["/truth/state"].t``  — header stamps, s (simulated time of each sample);
* ``run.topics["/truth/state"].log_t`` — the recorder's receive times, s (MCAP publish_time;
  the MCAP log_time is the sample's stamp);
* ``run.topics["/truth/state"]["alpha"]`` — a field as an array: scalars give shape (n,),
  fixed-length arrays (n, k), strings a list;
* ``run.metadata`` — the MCAP metadata records (run parameters, seed, software version).

``run_from_sim(result)`` gives the in-process runner's arrays (``ghv sim``, ``sim.runner.run``)
the same form, so that the metrics (``analysis.metrics.run_metrics``) and figures take either.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory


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
                           f"fields: {sorted(self.fields)}") from None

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


def _columns(msgs: list) -> dict[str, object]:
    first = msgs[0]
    names = [n for n in getattr(first, "__slots__", []) if n != "header"] or [
        n for n in vars(first) if not n.startswith("_") and n != "header"]
    out: dict[str, object] = {}
    for name in names:
        values = [getattr(m, name) for m in msgs]
        v0 = values[0]
        if isinstance(v0, (bool, int, float, np.floating, np.integer)):
            out[name] = np.asarray(values)
        elif isinstance(v0, str):
            out[name] = values
        elif isinstance(v0, (list, tuple, np.ndarray)):
            try:
                out[name] = np.asarray(values, dtype=float) if len({len(v) for v in values}) == 1 else values
            except (TypeError, ValueError):
                out[name] = values
        else:
            out[name] = values
    return out


def load_run(path: str, topics: list[str] | None = None) -> Run:
    """Read an MCAP file written by the recorder (or any ros2msg/CDR MCAP)."""
    per_topic: dict[str, tuple[str, list, list, list]] = {}
    metadata: dict[str, dict[str, str]] = {}
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for schema, channel, message, msg in reader.iter_decoded_messages(topics=topics):
            entry = per_topic.setdefault(channel.topic, (schema.name, [], [], []))
            entry[1].append(_stamp(msg))
            entry[2].append(message.publish_time * 1e-9)
            entry[3].append(msg)
        f.seek(0)
        reader = make_reader(f)
        try:
            for record in reader.iter_metadata():
                metadata[record.name] = dict(record.metadata)
        except Exception:  # noqa: BLE001 - an unfinished file has no metadata index
            pass
    data = {
        topic: TopicData(topic, schema, np.asarray(t), np.asarray(lt), _columns(msgs))
        for topic, (schema, t, lt, msgs) in per_topic.items()
    }
    return Run(path, data, metadata)


#: Fields of the state vector x of ``ghv sim``'s truth/state and estimate/state rows, in order
#: (the Ghv6Dof layout; the names are the VehicleState / StateEstimate fields).
_STATE_FIELDS = ("airspeed", "phi", "theta", "psi", "beta", "alpha", "p", "q", "r", "north", "east", "altitude")
#: ``ghv sim`` array name -> recorded message field, where they differ
_RENAMED = {"truth/state": {"qbar": "dynamic_pressure"}}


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
            if name == "x" and values.ndim == 2 and values.shape[1] == len(_STATE_FIELDS):
                fields.update({f: values[:, i] for i, f in enumerate(_STATE_FIELDS)})
            else:
                fields[_RENAMED.get(stream, {}).get(name, name)] = values
        t = _stamps_as_loaded(arrays["t"])
        key = "/" + stream.lstrip("/")
        topics[key] = TopicData(key, "ghv sim", t, t.copy(), fields)
    return Run(path, topics, {})
