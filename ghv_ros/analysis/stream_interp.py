"""One topic interpolated at another topic's stamps while both arrive in chunks, in a small buffer.

The metrics compare the truth with the reference and the estimate at the reference's and the
estimate's own stamps: ``np.interp(x, t_truth, truth)`` (linear between the two truth samples
around x, the first / last truth sample outside them). ``StreamInterp`` gives exactly
(==) those numbers with the source (truth) and the queries (stamps x, with a payload row each:
the command or the estimate at x) fed chunk by chunk, in any interleaving, keeping only the
source samples a query may still need.

Why the values are equal to ``np.interp`` over the whole arrays: a query x is answered once a
source sample later than x has arrived (or at ``finish``), by ``np.interp`` over the buffered
source; the buffer holds the last source sample at or before x and every one after it, so
numpy picks the same interval [t_j, t_j+1) (t_j <= x < t_j+1, the last of equal stamps) and
computes the same slope and value; before the first source sample and after the last it clamps
as numpy does. Source samples older than the last one at or before the latest query are dropped.

Needs the source's stamps non-decreasing (as ``np.interp`` does) and a query never earlier
than the retained buffer (a query stream in stamp order: the recorder logs every sample at its
stamp and the reader gives log-time order); both are checked (``ValueError``).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np


class StreamInterp:
    """``on_answer(x, y, payload)`` gets the answered queries in the order they were fed:
    x (n,), y (n, source columns) = np.interp of each source column at x, payload (n, k)."""

    def __init__(self, name: str, source_cols: int, payload_cols: int,
                 on_answer: Callable[[np.ndarray, np.ndarray, np.ndarray], None]) -> None:
        self.name = name
        self._t = np.empty(0)
        self._f = np.empty((0, source_cols))
        self._x = np.empty(0)
        self._p = np.empty((0, payload_cols))
        self._floor = -np.inf   # the latest query stamp fed: later queries are assumed >= it
        self._pruned = False
        self._source_done = False
        self._on_answer = on_answer

    def add_source(self, t, f) -> None:
        """Source samples: stamps t (n,), values f (n, source columns)."""
        t = np.asarray(t, dtype=float)
        if t.size == 0:
            return
        f = np.asarray(f, dtype=float).reshape(t.size, -1)
        if self._source_done:
            raise ValueError(f"{self.name}: source samples after end_source()")
        if np.any(np.diff(t) < 0) or (self._t.size and t[0] < self._t[-1]):
            raise ValueError(f"{self.name}: the source stamps decrease; np.interp (and this) needs them in order")
        self._t = np.concatenate([self._t, t])
        self._f = np.concatenate([self._f, f])
        self._answer(final=self._source_done)

    def end_source(self) -> None:
        """No more source samples: queries are answered as they come (clamped after the last
        one, as np.interp does), so none wait for the end of the stream."""
        self._source_done = True
        self._answer(final=True)

    def add_query(self, x, payload) -> None:
        """Query stamps x (n,) with their payload rows (n, payload columns)."""
        x = np.asarray(x, dtype=float)
        if x.size == 0:
            return
        payload = np.asarray(payload, dtype=float).reshape(x.size, -1)
        if self._pruned and np.nanmin(x) < self._t[0]:
            raise ValueError(f"{self.name}: a query stamp ({np.nanmin(x)!r} s) earlier than the source samples "
                             f"kept ({self._t[0]!r} s): the query stamps must come in order")
        self._x = np.concatenate([self._x, x])
        self._p = np.concatenate([self._p, payload])
        self._floor = max(self._floor, float(x[-1]))
        self._answer(final=self._source_done)

    def finish(self) -> None:
        """Answer the queries still waiting (nothing happens without any source sample)."""
        self._answer(final=True)

    def _answer(self, final: bool) -> None:
        if self._t.size == 0 or self._x.size == 0:
            return
        if final:
            k = self._x.size
        else:  # x < the latest source stamp: a later equal stamp could still move the interval
            waiting = ~(self._x < self._t[-1])
            k = int(np.argmax(waiting)) if waiting.any() else self._x.size
        if k:
            x, p = self._x[:k], self._p[:k]
            y = np.column_stack([np.interp(x, self._t, self._f[:, j]) for j in range(self._f.shape[1])])
            self._x, self._p = self._x[k:], self._p[k:]
            self._on_answer(x, y, p)
        keep_from = self._floor if self._x.size == 0 else min(self._floor, float(np.nanmin(self._x)))
        j = int(np.searchsorted(self._t, keep_from, side="right")) - 1
        if j > 0:
            self._t, self._f = self._t[j:], self._f[j:]
            self._pruned = True
