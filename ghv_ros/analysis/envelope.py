"""A series decimated to a fixed number of points for the figures: the minimum and the maximum of
each channel in each time bucket (a min/max envelope), so that the memory of a figure does not
grow with the run and no spike is lost.

``Envelope(channels)`` takes rows (t, values[channels]) in chunks. Time is cut into buckets of
width w0·2^k from the first stamp t0 (w0 = 2^-7 s: at the graph's 100 Hz each bucket starts
with one or two samples); when a stamp falls beyond the last of the ``buckets`` buckets,
neighbouring buckets are merged in pairs (the width doubles) until it fits. Each bucket keeps,
per channel, the sample with the smallest and the one with the largest value (the earliest on
a tie; NaN values are skipped) and the whole row of each, so that a pair of channels (β, α for
the α-β plane) can be drawn from the same instants. A bucket index is ``floor((t - t0)/w0) >> k``
(an integer shift: the same bucket whatever the width was when a sample came), so the envelope
is the same however the rows are chunked. With 2048 buckets a series keeps at most 4096 points
(a 24 s run at 100 Hz keeps every sample; an hour keeps the extremes of every 2 s).
"""

from __future__ import annotations

import numpy as np

#: finest bucket width, s (a power of two: dividing by it and shifting are exact)
WIDTH0_S = 2.0 ** -7


class Envelope:
    def __init__(self, channels: int, buckets: int = 2048, width0_s: float = WIDTH0_S) -> None:
        self.channels, self.buckets, self.width0_s = channels, buckets, width0_s
        self.t0: float | None = None
        self.shift = 0  # bucket width = width0_s · 2**shift
        # [bucket, channel, 0 = min / 1 = max]: the sample's stamp and value, and its whole row
        self.t = np.full((buckets, channels, 2), np.nan)
        self.v = np.full((buckets, channels, 2), np.nan)
        self.rows = np.full((buckets, channels, 2, channels), np.nan)

    @property
    def width_s(self) -> float:
        return self.width0_s * 2 ** self.shift

    def add(self, t, rows) -> None:
        """Rows of one chunk: stamps t (n,) s, values rows (n, channels)."""
        t = np.asarray(t, dtype=float)
        rows = np.asarray(rows, dtype=float).reshape(t.size, self.channels)
        ok = ~np.isnan(t)
        t, rows = t[ok], rows[ok]
        if t.size == 0:
            return
        if self.t0 is None:
            self.t0 = float(t[0])
        # A stamp before t0 (out of order) joins the first bucket.
        fine = np.maximum(np.floor((t - self.t0) / self.width0_s), 0.0).astype(np.int64)
        while (int(fine.max()) >> self.shift) >= self.buckets:
            self._double()
        b = fine >> self.shift
        for c in range(self.channels):
            v = rows[:, c]
            for e, key in ((0, v), (1, -v)):
                # per bucket: smallest key (NaN sorts last), then earliest stamp; lexsort is stable
                order = np.lexsort((t, key, b))
                first = np.ones(order.size, dtype=bool)
                first[1:] = b[order][1:] != b[order][:-1]
                i = order[first]
                self._offer(b[i], c, e, t[i], v[i], rows[i])

    def _offer(self, b, c: int, e: int, t, v, rows) -> None:
        """Candidates (one per bucket b) for extreme e of channel c: kept where better."""
        old_t, old_v = self.t[b, c, e], self.v[b, c, e]
        better = v < old_v if e == 0 else v > old_v
        take = ~np.isnan(v) & (np.isnan(old_v) | better | ((v == old_v) & (t < old_t)))
        bt = b[take]
        self.t[bt, c, e], self.v[bt, c, e], self.rows[bt, c, e] = t[take], v[take], rows[take]

    def _double(self) -> None:
        """Merge buckets 2i and 2i+1 into i (the width doubles)."""
        half = self.buckets // 2
        t, v, rows = self.t, self.v, self.rows
        self.t = np.full_like(t, np.nan)
        self.v = np.full_like(v, np.nan)
        self.rows = np.full_like(rows, np.nan)
        self.t[:half], self.v[:half], self.rows[:half] = t[0::2][:half], v[0::2][:half], rows[0::2][:half]
        idx = np.arange(half)
        for c in range(self.channels):
            for e in (0, 1):
                self._offer(idx, c, e, t[1::2, c, e][:half], v[1::2, c, e][:half], rows[1::2, c, e][:half])
        self.shift += 1

    def _points(self, channels) -> tuple[np.ndarray, np.ndarray]:
        """Stamps and rows of the kept extremes of ``channels``, in time order, each sample once."""
        t = self.t[:, channels, :]
        keep = ~np.isnan(t)
        t = t[keep]
        rows = self.rows[:, channels, :, :][keep]
        order = np.lexsort(tuple(rows.T[::-1]) + (t,))  # by stamp, then by the row: equal samples adjoin
        t, rows = t[order], rows[order]
        if t.size:
            new = np.ones(t.size, dtype=bool)
            same_row = np.all((rows[1:] == rows[:-1]) | (np.isnan(rows[1:]) & np.isnan(rows[:-1])), axis=1)
            new[1:] = ~((t[1:] == t[:-1]) & same_row)
            t, rows = t[new], rows[new]
        return t, rows

    def series(self, channel: int) -> tuple[np.ndarray, np.ndarray]:
        """(t, y) of one channel: its minimum and maximum in every bucket, in time order."""
        t, rows = self._points([channel])
        return t, rows[:, channel]

    def pairs(self, cx: int, cy: int) -> tuple[np.ndarray, np.ndarray]:
        """(x, y) of two channels at the same instants: the samples of every bucket's extremes of
        either, in time order (the α-β plane's trajectory with its farthest excursions)."""
        _, rows = self._points([cx, cy])
        return rows[:, cx], rows[:, cy]

    def __len__(self) -> int:
        """Number of samples the envelope holds (at most 2 · buckets · channels)."""
        return int(np.count_nonzero(~np.isnan(self.t)))
