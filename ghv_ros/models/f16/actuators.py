"""Control-surface actuators and input limits of the F-16 (not part of the textbook model).

The Stevens & Lewis Appendix A model takes the surface deflections directly. The actuator
data of ``vehicle.json`` (section ``actuators``, attributed to NASA TP-1538-based code, not
checked against the textbook) are a first-order lag with time constant 0.0495 s, rate limits
60 / 80 / 120 deg/s (elevator / aileron / rudder) and position limits 25 / 21.5 / 30 deg
(section ``controls``); throttle is limited to 0..1 and has no actuator (the engine power lag
is in the plant).

``F16Actuators`` is the surface model alone (3 states); ``F16WithActuators`` chains it in
front of ``F16Model`` as one 16-state plant with the shared integrator interface.
"""

from __future__ import annotations

import numpy as np

from .model import DEG2RAD, F16Model
from .tables import load_json

SURFACES = ("elevator", "aileron", "rudder")


class F16Actuators:
    """First-order, rate- and position-limited surface actuators.

    ``delta_dot = clip((sat(delta_cmd) - delta) / tau, -rate_limit, rate_limit)``, with
    ``sat`` the position limit; started inside the limits, the position stays inside.

    Parameters
    ----------
    time_constant_s : float, optional
        Lag time constant, s (> 0). Default from ``vehicle.json`` (0.0495 s).
    rate_limits_rad_s : sequence of 3 floats, optional
        Elevator, aileron, rudder rate limits, rad/s (> 0). Default 60, 80, 120 deg/s.
    position_limits_rad : sequence of 3 floats, optional
        Symmetric position limits, rad (> 0). Default 25, 21.5, 30 deg.
    throttle_limits : (float, float), optional
        Throttle range applied by ``throttle``; default (0, 1) from ``vehicle.json``.
    """

    state_names = ("elevator_rad", "aileron_rad", "rudder_rad")
    input_names = ("elevator_cmd_rad", "aileron_cmd_rad", "rudder_cmd_rad")

    def __init__(self, time_constant_s=None, rate_limits_rad_s=None, position_limits_rad=None,
                 throttle_limits=None):
        veh = load_json("vehicle.json")
        act, ctl = veh["actuators"], veh["controls"]
        if time_constant_s is None:
            time_constant_s = act["first_order_time_constant_s"]
        if rate_limits_rad_s is None:
            rate_limits_rad_s = [act["rate_limit_deg_per_s"][s] * DEG2RAD for s in SURFACES]
        if position_limits_rad is None:
            position_limits_rad = [ctl[f"{s}_deg"]["max"] * DEG2RAD for s in SURFACES]
        if throttle_limits is None:
            throttle_limits = (ctl["throttle"]["min"], ctl["throttle"]["max"])
        tau = float(time_constant_s)
        if not tau > 0.0:
            raise ValueError(f"time_constant_s must be > 0 s, got {tau}")
        rates = [float(v) for v in rate_limits_rad_s]
        lims = [float(v) for v in position_limits_rad]
        for name, vals in (("rate_limits_rad_s", rates), ("position_limits_rad", lims)):
            if len(vals) != 3 or not all(v > 0.0 for v in vals):
                raise ValueError(f"{name} must be 3 values > 0 (elevator, aileron, rudder), got {vals}")
        tmin, tmax = (float(v) for v in throttle_limits)
        if not tmin < tmax:
            raise ValueError(f"throttle_limits must satisfy min < max, got {throttle_limits}")
        self.time_constant_s = tau
        self.rate_limits_rad_s = tuple(rates)
        self.position_limits_rad = tuple(lims)
        self.throttle_limits = (tmin, tmax)
        self._inv_tau = 1.0 / tau

    def throttle(self, throttle_cmd: float) -> float:
        """Throttle command limited to ``throttle_limits``."""
        lo, hi = self.throttle_limits
        return lo if throttle_cmd < lo else (hi if throttle_cmd > hi else throttle_cmd)

    def rates(self, delta, delta_cmd) -> list:
        """Surface rates (rad/s), list of 3 floats, for positions and commands in rad."""
        out = []
        for d, c, lim, rl in zip(delta, delta_cmd, self.position_limits_rad, self.rate_limits_rad_s):
            c = -lim if c < -lim else (lim if c > lim else c)
            v = (c - d) * self._inv_tau
            out.append(-rl if v < -rl else (rl if v > rl else v))
        return out

    def derivatives(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Surface rates, shape (3,), rad/s; ``x`` positions (3,) and ``u`` commands (3,), rad."""
        return np.array(self.rates(list(map(float, x)), list(map(float, u))))


class F16WithActuators:
    """F-16 plant with surface actuators: 16 states, inputs are the commands.

    ``x = [13 F16Model states, elevator rad, aileron rad, rudder rad]``;
    ``u = [throttle command (limited to 0..1), elevator, aileron, rudder commands rad]``.

    Parameters
    ----------
    model : F16Model, optional
        The airframe (default ``F16Model()``, xcg 0.35).
    actuators : F16Actuators, optional
        Default ``F16Actuators()``.
    """

    input_names = ("throttle_cmd", "elevator_cmd_rad", "aileron_cmd_rad", "rudder_cmd_rad")

    def __init__(self, model: F16Model | None = None, actuators: F16Actuators | None = None):
        self.model = F16Model() if model is None else model
        self.actuators = F16Actuators() if actuators is None else actuators
        self.state_names = tuple(self.model.state_names) + F16Actuators.state_names

    def derivatives(self, t: float, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        """State derivative, shape (16,)."""
        xl = [float(v) for v in x]
        thr = self.actuators.throttle(float(u[0]))
        surf = xl[13:16]
        plant = list(self.model.derivatives_seq(xl[:13], [thr] + surf))
        act = self.actuators.rates(surf, [float(u[1]), float(u[2]), float(u[3])])
        return np.array(plant + act)

    def initial_state(self, x_plant, u_plant) -> np.ndarray:
        """16-state vector with the actuators at rest at the plant's surface deflections."""
        return np.concatenate([np.asarray(x_plant, dtype=float), np.asarray(u_plant, dtype=float)[1:4]])


__all__ = ["F16Actuators", "F16WithActuators", "SURFACES"]
