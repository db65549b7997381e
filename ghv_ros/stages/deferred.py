"""Diagnostics of one controller sample, computed when first read (ROS-free).

A node publishes its command first and its diagnostics after it: every microsecond before the
command's publish is on the lockstep critical path (plant → ... → surface command → plant),
while the diagnostics (weight norms, Euler loop-gain bounds, bounding-function values) are only
recorded. ``DeferredDiagnostics`` lets a component's ``step`` return at once and compute its
diagnostics when they are first read. The component calls :meth:`settle` before it changes any
state (the next ``step``, a gain change), so the values are always those of their own sample,
whenever they are read.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping


class DeferredDiagnostics(Mapping):
    """A read-only mapping (names -> floats / 1-D arrays) filled by ``compute()`` on first use."""

    __slots__ = ("_compute", "_data")

    def __init__(self, compute: Callable[[], dict]) -> None:
        self._compute: Callable[[], dict] | None = compute
        self._data: dict | None = None

    def settle(self) -> dict:
        """Compute the values now (once) and return them."""
        if self._data is None:
            self._data = self._compute()
            self._compute = None
        return self._data

    def __getitem__(self, key: str):
        return self.settle()[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self.settle())

    def __len__(self) -> int:
        return len(self.settle())


def settle(pending: DeferredDiagnostics | None) -> None:
    """Settle a component's last diagnostics (None: nothing pending)."""
    if pending is not None:
        pending.settle()
