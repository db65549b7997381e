"""Second-order actuators with position and rate limits (dissertation section 1.4.1).

Each channel i follows ``δ̈ = ωn²(δc − δ) − 2ζωn δ̇`` (ζ = 0.7, ωn = 2π·25 rad/s, limits
±30 deg and ±100 deg/s by default, all configurable), vectorised over the channels.

How the limits are never exceeded
---------------------------------
The linear model is written as a rate loop inside a position loop,
``δ̇c = (ωn/2ζ)(δc − δ)``, ``δ̈ = 2ζωn(δ̇c − δ̇)``, which is exactly
``δ̈ = ωn²(δc − δ) − 2ζωn δ̇``. The rate limit clips δ̇c to ±rate_max *inside the dynamics*:
the rate state then relaxes exponentially toward a target within the limit. Each step is
split into ``n_sub`` sub-steps (default: sub-steps of at most 0.5 ms); in each one, per
channel,

* if |δ̇c| ≤ rate_max at the start of the sub-step, the linear system is advanced by its
  exact zero-order-hold transition matrix (``scipy.linalg.expm``);
* otherwise the saturated dynamics δ̈ = 2ζωn(±rate_max − δ̇) are advanced by their exact
  exponential solution;

then, at the integrator boundary, the rate is clipped to ±rate_max (removing the small
overshoot of a sub-step that crossed into saturation), the position change is clipped to
±rate_max·h (so even the rate implied by consecutive positions respects the limit), the
position is clipped to
±position_max, and a rate pushing into a stop is set to zero, so the surface rests on its
stop without winding up. Commands beyond the stops are clipped to them first.

Units: rad and rad/s (the ``*_deg`` constructor arguments are the human-facing edge).
"""

from __future__ import annotations

import math

import numpy as np
from scipy.linalg import expm

from ghv_ros.models._jit import njit


class SecondOrderActuators:
    """Vector of identical second-order actuators with position and rate limits.

    Parameters
    ----------
    n : int
        Number of channels (≥ 1), e.g. 4 for [δf,r, δf,l, δt,r, δt,l].
    zeta : float
        Damping ratio, in (0, 5].
    wn_rps : float
        Natural frequency, rad/s, > 0 (default 2π·25).
    position_limit_deg : float
        Symmetric position limit, deg, > 0 (default 30).
    rate_limit_dps : float
        Symmetric rate limit, deg/s, > 0 (default 100).
    initial_position_rad : array_like, optional
        Initial positions, rad (inside the limit); rates start at zero.
    """

    def __init__(self, n: int = 4, zeta: float = 0.7, wn_rps: float = 2.0 * math.pi * 25.0,
                 position_limit_deg: float = 30.0, rate_limit_dps: float = 100.0,
                 initial_position_rad=None):
        if int(n) != n or n < 1:
            raise ValueError(f"n = {n!r} must be an integer >= 1")
        if not (0.0 < zeta <= 5.0):
            raise ValueError(f"zeta = {zeta!r} must be in (0, 5]")
        if not (wn_rps > 0.0):
            raise ValueError(f"wn_rps = {wn_rps!r} must be > 0 rad/s")
        if not (position_limit_deg > 0.0):
            raise ValueError(f"position_limit_deg = {position_limit_deg!r} must be > 0 deg")
        if not (rate_limit_dps > 0.0):
            raise ValueError(f"rate_limit_dps = {rate_limit_dps!r} must be > 0 deg/s")
        self.n = int(n)
        self.zeta = float(zeta)
        self.wn = float(wn_rps)
        self.position_limit = math.radians(position_limit_deg)
        self.rate_limit = math.radians(rate_limit_dps)
        self.position = np.zeros(self.n)
        self.rate = np.zeros(self.n)
        if initial_position_rad is not None:
            p0 = np.asarray(initial_position_rad, dtype=float).reshape(-1)
            if p0.size != self.n:
                raise ValueError(f"initial_position_rad must have {self.n} entries")
            if np.any(np.abs(p0) > self.position_limit):
                raise ValueError("initial_position_rad must be inside the position limit")
            self.position = p0.copy()
        self._zoh_cache: dict = {}

    def reset(self, position_rad=None) -> None:
        """Set positions (default 0) and zero the rates."""
        self.position = (np.zeros(self.n) if position_rad is None
                         else np.clip(np.asarray(position_rad, dtype=float),
                                      -self.position_limit, self.position_limit))
        self.rate = np.zeros(self.n)

    def _matrices(self, h: float):
        """Exact ZOH transition (Φ, Γ) of the linear actuator for a sub-step h, cached."""
        key = round(h, 15)
        if key not in self._zoh_cache:
            a_mat = np.array([[0.0, 1.0], [-self.wn**2, -2.0 * self.zeta * self.wn]])
            big = np.zeros((3, 3))
            big[:2, :2] = a_mat * h
            big[:2, 2] = np.array([0.0, self.wn**2]) * h
            e = expm(big)
            self._zoh_cache[key] = (e[:2, :2].copy(), e[:2, 2].copy())
        return self._zoh_cache[key]

    def step(self, command_rad, dt: float, n_sub: int | None = None) -> np.ndarray:
        """Advance by ``dt`` s with the command held; returns the new positions, rad.

        The command is clipped to the position limit first (a surface cannot be asked
        past its stop). ``n_sub`` sub-steps (default ``ceil(dt / 0.5 ms)``).
        """
        if not (dt > 0.0):
            raise ValueError(f"dt = {dt!r} must be > 0 s")
        cmd = np.clip(np.asarray(command_rad, dtype=float).reshape(self.n),
                      -self.position_limit, self.position_limit)
        _actuator_kernel(self.position, self.rate, cmd, *self.substeps(dt, n_sub),
                         self.position_limit, self.rate_limit)
        return self.position.copy()

    def substeps(self, dt: float, n_sub: int | None = None) -> tuple:
        """(n_sub, h, Φ, Γ, decay, k_rate, a_rate): how a step of ``dt`` s is advanced, the
        arguments of ``_actuator_kernel`` between the command and the limits. ``n_sub`` sub-steps
        (default ``ceil(dt / 0.5 ms)``) of h s; Φ, Γ the exact ZOH transition of the linear
        actuator over h; decay = exp(−2ζωn h), k_rate = ωn/(2ζ) (1/s), a_rate = 2ζωn (1/s)
        of the rate-limited branch (module docstring). The compiled plant loops use the same."""
        if n_sub is None:
            n_sub = max(1, math.ceil(dt / 5e-4 - 1e-9))
        h = dt / n_sub
        phi, gam = self._matrices(h)
        return (n_sub, h, phi, gam, math.exp(-2.0 * self.zeta * self.wn * h),
                self.wn / (2.0 * self.zeta), 2.0 * self.zeta * self.wn)


@njit
def _actuator_kernel(pos, rate, cmd, n_sub, h, phi, gam, decay, k_rate, a_rate, p_max,
                     r_max):
    """In-place update of ``pos``, ``rate`` (rad, rad/s) over n_sub sub-steps of h s."""
    for i in range(pos.size):
        x = pos[i]
        v = rate[i]
        c = cmd[i]
        for _ in range(n_sub):
            x_prev = x
            rc = k_rate * (c - x)
            if -r_max <= rc <= r_max:
                x, v = (phi[0, 0] * x + phi[0, 1] * v + gam[0] * c,
                        phi[1, 0] * x + phi[1, 1] * v + gam[1] * c)
            else:
                s = r_max if rc > 0.0 else -r_max
                x = x + s * h + (v - s) * (1.0 - decay) / a_rate
                v = s + (v - s) * decay
            v = min(max(v, -r_max), r_max)
            # The position may not move faster than the rate limit either.
            x = min(max(x, x_prev - r_max * h), x_prev + r_max * h)
            if x > p_max:
                x = p_max
                v = min(v, 0.0)
            elif x < -p_max:
                x = -p_max
                v = max(v, 0.0)
        pos[i] = x
        rate[i] = v
