"""Fixed-step integrators shared by every plant model.

Every plant model (GHV 6-DOF, GHV longitudinal, F-16) exposes the same interface::

    model.state_names  : tuple[str, ...]   names (with units) of x, in order
    model.input_names  : tuple[str, ...]   names (with units) of u, in order
    model.derivatives(t, x, u) -> xdot     t in s, x and u 1-D float arrays

so the plant component can integrate any of them with the same fixed step. The step is
fixed on purpose: the controllers are sampled-data systems and the plant holds their last
command (zero-order hold) over each step, so the input ``u`` is constant within a step.
"""

from __future__ import annotations

from typing import Callable, Protocol

import numpy as np

Derivatives = Callable[[float, np.ndarray, np.ndarray], np.ndarray]


class PlantModel(Protocol):
    """What the plant component needs from a vehicle model."""

    state_names: tuple[str, ...]
    input_names: tuple[str, ...]

    def derivatives(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """State derivative xdot = f(t, x, u), same shape as ``x``."""
        ...


def euler_step(f: Derivatives, t: float, x: np.ndarray, u: np.ndarray, dt: float) -> np.ndarray:
    """One forward-Euler step of xdot = f(t, x, u) with u held over the step."""
    return x + dt * f(t, x, u)


def rk4_step(f: Derivatives, t: float, x: np.ndarray, u: np.ndarray, dt: float) -> np.ndarray:
    """One classical fourth-order Runge-Kutta step of xdot = f(t, x, u), u held over the step.

    Parameters
    ----------
    f : callable
        ``f(t, x, u) -> xdot``.
    t : float
        Time at the start of the step, s.
    x : ndarray, shape (n,)
        State at ``t``.
    u : ndarray, shape (m,)
        Input, constant over ``[t, t + dt)`` (zero-order hold).
    dt : float
        Step, s (> 0).

    Returns
    -------
    ndarray, shape (n,)
        State at ``t + dt``.
    """
    k1 = f(t, x, u)
    k2 = f(t + 0.5 * dt, x + 0.5 * dt * k1, u)
    k3 = f(t + 0.5 * dt, x + 0.5 * dt * k2, u)
    k4 = f(t + dt, x + dt * k3, u)
    return x + (dt / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


INTEGRATORS: dict[str, Callable[..., np.ndarray]] = {"rk4": rk4_step, "euler": euler_step}


def integrator(name: str) -> Callable[..., np.ndarray]:
    """Look an integrator up by name ("rk4" or "euler"), with a clear error otherwise."""
    try:
        return INTEGRATORS[name]
    except KeyError:
        raise ValueError(
            f"integrator {name!r} is not known; allowed: {sorted(INTEGRATORS)}"
        ) from None
