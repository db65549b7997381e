"""Input time delay as a FIFO at the plant step (dissertation section 1.4.1: 0.01 s).

A delay of T seconds at a fixed plant step dt is ``n = round(T/dt)`` samples: the value
pushed at step k comes out at step k + n. T must be a whole number of steps (within 1e-9 of
one), so the delay is exact rather than rounded silently; T = 0 passes inputs straight
through. Before n inputs have been pushed, the output is the initial value (e.g. the trim
command). Units follow the signal (rad for surface commands).
"""

from __future__ import annotations

import numpy as np


class InputDelay:
    """Pure time delay of a vector signal sampled at the plant step.

    Parameters
    ----------
    delay_s : float
        Delay, s, ≥ 0, a whole multiple of ``dt`` (default 0.01 s).
    dt : float
        Plant step, s, > 0.
    initial : array_like
        Output before the first delayed sample arrives, shape (m,).
    """

    def __init__(self, delay_s: float = 0.01, dt: float = 0.001, initial=(0.0,)):
        if not (dt > 0.0):
            raise ValueError(f"dt = {dt!r} must be > 0 s")
        if not (delay_s >= 0.0):
            raise ValueError(f"delay_s = {delay_s!r} must be >= 0 s")
        n = round(delay_s / dt)
        if abs(n * dt - delay_s) > 1e-9:
            raise ValueError(f"delay_s = {delay_s!r} must be a whole multiple of dt = {dt!r}")
        self.delay_s = float(delay_s)
        self.dt = float(dt)
        self.n_samples = int(n)
        self._initial = np.array(initial, dtype=float).reshape(-1)
        self.reset()

    def reset(self, initial=None) -> None:
        """Refill the FIFO with ``initial`` (default: the constructor's)."""
        if initial is not None:
            self._initial = np.array(initial, dtype=float).reshape(-1)
        # A ring of the last n_samples inputs, the oldest at ``head[0]`` (an array, so that the
        # plant's compiled steps, ``plant_loop.held_command_steps``, advance it in place too).
        self.ring = np.tile(self._initial, (self.n_samples, 1)).reshape(self.n_samples, self._initial.size)
        self.head = np.zeros(1, dtype=np.int64)

    def push(self, value) -> np.ndarray:
        """Insert this step's input and return the input of ``n_samples`` steps ago."""
        v = np.array(value, dtype=float).reshape(-1)
        if v.shape != self._initial.shape:
            raise ValueError(f"value must have shape {self._initial.shape}, got {v.shape}")
        if self.n_samples == 0:
            return v
        i = int(self.head[0])
        out = self.ring[i].copy()
        self.ring[i] = v
        self.head[0] = (i + 1) % self.n_samples
        return out
