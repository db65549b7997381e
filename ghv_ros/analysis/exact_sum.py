"""An exact running sum of floats, so that a sum over a stream does not depend on how the stream
is cut into chunks.

``ExactSum`` keeps the running total as a short list of floats (a non-overlapping expansion)
whose exact sum is the exact sum of every value added. Adding a chunk rebuilds that list with
``math.fsum`` (correctly rounded): hi = fsum(partials + chunk), then the residual
fsum(partials + chunk - hi), and so on until a residual is 0 (each one is ~2^-53 of the one before,
so a few passes). ``value()`` is fsum of the list: the correctly rounded exact sum of everything
added, i.e. ``math.fsum`` of all the values at once, whatever the chunking and the order. The
metrics use it for the trapezoidal ISE (4.138), times at a limit and mean latencies, so that the
streaming analysis of a file and the metrics of the same arrays in memory are equal (==).

Non-finite values (inf, nan) are summed apart in floats (inf + inf = inf, inf - inf = nan, nan
absorbs: independent of order too); any of them makes the result that sum.
"""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np


class ExactSum:
    __slots__ = ("_partials", "_special", "_has_special")

    def __init__(self) -> None:
        self._partials: list[float] = []
        self._special = 0.0
        self._has_special = False

    def add(self, values) -> None:
        """Add every element of ``values`` (array-like of floats, any shape)."""
        v = np.asarray(values, dtype=float).ravel()
        if v.size == 0:
            return
        finite = np.isfinite(v)
        if not finite.all():
            self._special += float(np.sum(v[~finite]))
            self._has_special = True
            v = v[finite]
        terms = self._partials + v.tolist()
        try:
            out: list[float] = []
            while True:
                r = math.fsum(terms + [-p for p in out])
                if r == 0.0:
                    break
                out.append(r)
        except OverflowError:  # the exact total is beyond the float range: it is ±inf
            self._special += float(np.sum(terms))
            self._has_special = True
            out = []
        self._partials = out

    def exact(self) -> Fraction | float:
        """The exact sum as a Fraction (the non-finite sum, a float, if there was one)."""
        if self._has_special:
            return self._special
        return sum((Fraction(p) for p in self._partials), Fraction(0))

    def value(self) -> float:
        """The sum of everything added: correctly rounded (0.0 when nothing was)."""
        if self._has_special:
            return self._special
        return math.fsum(self._partials)
