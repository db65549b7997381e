"""The series the figures draw, decimated while a run streams: one min/max ``Envelope`` per topic
over the figure fields of ``plots.FIELDS`` (an array field gives one channel per column), so the
figures of an hour take the memory of those of a minute.

``FigureTraces.feed(topic, data)`` takes chunks (``load.TopicData``); ``traces_of(run)`` builds
them from a run in memory (``load.load_run``, ``load.run_from_sim``), so the figures have one
input form. A field whose array changes width, or is not numeric, is left out (as the figures
did with a ragged column).
"""

from __future__ import annotations

import numpy as np

from ghv_ros.analysis.envelope import Envelope

#: The topics and fields the figures read (``analysis.plots``; see also ``metrics.FIELDS``).
FIELDS: dict[str, tuple[str, ...]] = {
    "/truth/state": ("alpha", "beta", "airspeed", "phi", "theta", "psi", "p", "q", "r"),
    "/truth/actuators": ("position", "names"),
    "/reference/command": ("alpha", "beta"),
    "/control/body_rate_command": ("p", "q", "r"),
    "/control/position_diagnostics": ("weight_column_norms",),
    "/control/velocity_diagnostics": ("weight_column_norms",),
}
#: fields that label the channels (the surface names), kept from the first sample
LABELS = ("names",)


def _key(topic: str) -> str:
    return "/" + topic.lstrip("/")


class FigureTraces:
    def __init__(self, buckets: int = 2048) -> None:
        self.buckets = buckets
        self._env: dict[str, Envelope] = {}
        self._layout: dict[str, list[tuple[str, int | None]]] = {}  # topic -> channels (field, column)
        self._labels: dict[str, dict[str, list]] = {}
        self._dropped: dict[str, set[str]] = {}
        self._samples: dict[str, int] = {}

    def feed(self, topic: str, data) -> None:
        key = _key(topic)
        wanted = FIELDS.get(key)
        if wanted is None or len(data.t) == 0:
            return
        layout: list[tuple[str, int | None]] = []
        cols = []
        dropped = self._dropped.setdefault(key, set())
        for f in wanted:
            if f not in data.fields:
                continue
            v = data[f]
            if f in LABELS:
                self._labels.setdefault(key, {}).setdefault(f, list(v[0]) if len(v) else [])
                continue
            if f in dropped:
                continue
            if isinstance(v, np.ndarray) and v.dtype.kind in "fiub" and v.ndim in (1, 2):
                v = np.asarray(v, dtype=float)
                if v.ndim == 1:
                    layout.append((f, None))
                    cols.append(v[:, None])
                else:
                    layout += [(f, j) for j in range(v.shape[1])]
                    cols.append(v)
            else:
                dropped.add(f)
        known = self._layout.get(key)
        rows = np.column_stack(cols) if cols else np.empty((len(data.t), 0))
        if known is None:
            self._layout[key] = known = layout
            self._env[key] = Envelope(len(layout), self.buckets)
        elif layout != known:
            # A field whose channels changed (another width, no longer numeric) is left out from
            # here on, and its channels so far too, as a ragged column was before.
            def per_field(lay):
                out: dict[str, list] = {}
                for f, j in lay:
                    out.setdefault(f, []).append(j)
                return out

            old, new = per_field(known), per_field(layout)
            changed = {f for f in old if old[f] != new.get(f)}
            dropped |= changed
            keep = [ch for ch in known if ch[0] not in changed]
            if keep != known:
                self._rebuild(key, keep)
                known = keep
            rows = rows[:, [layout.index(ch) for ch in known]]
        if known:
            self._env[key].add(data.t, rows)
            self._samples[key] = self._samples.get(key, 0) + len(data.t)

    def _rebuild(self, key: str, keep: list[tuple[str, int | None]]) -> None:
        """Keep only the channels ``keep`` of a topic's envelope."""
        old, layout = self._env[key], self._layout[key]
        idx = [layout.index(ch) for ch in keep]
        env = Envelope(len(keep), old.buckets, old.width0_s)
        env.t0, env.shift = old.t0, old.shift
        env.t, env.v = old.t[:, idx], old.v[:, idx]
        env.rows = old.rows[:, idx][:, :, :, idx]
        self._env[key], self._layout[key] = env, keep

    # what the figures read

    def has(self, topic: str) -> bool:
        key = _key(topic)
        return key in self._env and len(self._env[key]) > 0

    def columns(self, topic: str, field: str) -> list[int | None]:
        """The channels of ``field``: [None] for a scalar field, [0, 1, ...] for an array one,
        [] when the topic or the field is not there."""
        return [j for f, j in self._layout.get(_key(topic), []) if f == field]

    def series(self, topic: str, field: str, column: int | None = None) -> tuple[np.ndarray, np.ndarray] | None:
        """(t s, values) of one channel, decimated (``Envelope.series``); None when absent or
        without a finite value."""
        key = _key(topic)
        layout = self._layout.get(key, [])
        if (field, column) not in layout:
            return None
        t, y = self._env[key].series(layout.index((field, column)))
        return (t, y) if t.size else None

    def pairs(self, topic: str, fx: str, fy: str) -> tuple[np.ndarray, np.ndarray] | None:
        """(x, y) of two scalar fields at the same instants (``Envelope.pairs``)."""
        key = _key(topic)
        layout = self._layout.get(key, [])
        if (fx, None) not in layout or (fy, None) not in layout:
            return None
        x, y = self._env[key].pairs(layout.index((fx, None)), layout.index((fy, None)))
        return (x, y) if x.size else None

    def samples(self, topic: str) -> int:
        """Samples of the topic fed (the series hold all of them when a short run fits)."""
        return self._samples.get(_key(topic), 0)

    def bucket_width_s(self, topic: str) -> float:
        """Width of the topic's time buckets, s (each keeps its extremes)."""
        env = self._env.get(_key(topic))
        return env.width_s if env is not None else 0.0

    def labels(self, topic: str, field: str = "names") -> list:
        return list(self._labels.get(_key(topic), {}).get(field, []))

    def points(self) -> int:
        """Samples held over all topics (bounded: 2 · buckets per channel)."""
        return sum(len(e) for e in self._env.values())


def traces_of(run) -> FigureTraces:
    """The figure series of a run in memory (``load.Run``), each topic in one chunk."""
    tr = FigureTraces()
    for topic, data in run.topics.items():
        tr.feed(topic, data)
    return tr
