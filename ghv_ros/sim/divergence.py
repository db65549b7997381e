"""The one error of a closed loop that leaves the models' domain.

``ghv sim`` (``runner``), the in-process loops and the Monte Carlo episodes raise
:class:`DivergedError` when the state becomes non-finite or non-physical; the Monte Carlo engine
records such an episode as ``diverged`` (any ``FloatingPointError`` counts), anything else as
``error``.
"""

from __future__ import annotations


class DivergedError(FloatingPointError):
    """The closed loop diverged at time ``t`` (s); ``reason`` says how (may be empty);
    ``result``: what the run produced up to then (``ghv sim``: its ``SimResult``), or None."""

    def __init__(self, t: float, reason: str = "", result=None):
        super().__init__(f"the closed loop diverged at t = {t:.3f} s" + (f": {reason}" if reason else ""))
        self.t = float(t)
        self.reason = reason
        self.result = result
