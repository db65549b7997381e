"""Sampler and zero-order hold around any control law (the comparison of sections 7.5-7.6).

"The values of the control deflections were calculated according to the continuous time
control law at each sample time T and kept constant for the remainder of the sampling
period" (section 7.5.2). :class:`SampleAndHold` does exactly that for any callable law: the
simulation may call it at its own (finer) step; the law itself is evaluated only at the
sampling instants t0 + kT and its output held in between. A continuous law with internal
adaptive states (e.g. ``TrackingNDI``) must be built with ``dt = T`` so that its states are
advanced once per sample.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from .validation import positive_scalar


class SampleAndHold:
    """Evaluate ``law`` at t0 + kT and hold its output (zero-order hold).

    Parameters
    ----------
    law : callable
        ``law(*args, **kwargs) -> u``; called once per sampling instant.
    period : float
        Sampling period T, s.
    t0 : float
        First sampling instant, s.
    law_dt : float, optional
        The law's own sample time (e.g. ``TrackingNDI.dt``); must equal ``period`` if given.
    """

    def __init__(self, law: Callable[..., np.ndarray], period: float, t0: float = 0.0,
                 law_dt: float | None = None):
        if not callable(law):
            raise ValueError("law must be callable")
        self.law = law
        self.period = positive_scalar("period", period)
        if law_dt is not None and abs(float(law_dt) - self.period) > 1e-12 * self.period:
            raise ValueError(f"law_dt must equal period = {self.period} s; got {law_dt!r}")
        self.t0 = float(t0)
        self.k = 0              # index of the next sampling instant
        self.u = None
        self.sample_times: list[float] = []

    def next_sample_time(self) -> float:
        """t0 + kT of the next evaluation, s."""
        return self.t0 + self.k * self.period

    def __call__(self, t: float, *args, **kwargs) -> np.ndarray:
        """Held command at time t (s); evaluates the law if a sampling instant was reached.

        Arguments after ``t`` are passed to the law unchanged. Sampling instants are
        detected with a tolerance of 1e-9·T so that accumulated float time steps do not skip
        or double a sample.
        """
        tol = 1e-9 * self.period
        if self.u is None and t < self.t0 - tol:
            raise ValueError(f"t = {t} s is before the first sampling instant t0 = {self.t0} s")
        if t >= self.next_sample_time() - tol:
            self.u = np.asarray(self.law(*args, **kwargs), dtype=float)
            self.sample_times.append(self.next_sample_time())
            # advance past t (a coarse caller may skip several instants; the law is sampled once)
            self.k = int(np.floor((t - self.t0 + tol) / self.period)) + 1
        return self.u
