"""F-16 plant component: the Stevens & Lewis airframe with its surface actuators (ROS-free).

The same role as ``stages/plant.py`` for the GHV: one ``step()`` advances the fixed step
``dt_s`` (1 ms) with the last command held (zero-order hold); the actuators are first-order lags
with rate and position limits (``F16Actuators``, data from vehicle.json), integrated exactly over
the step; the airframe by RK4 (numba-compiled when available, ``F16Model(backend="auto")``). The
initial state is the wings-level trim at (vt_fps, altitude_ft, xcg) — E10: 750 ft/s, 20,000 ft,
0.25 c̄. No input time delay (chapter 7's F-16 example has none).

:class:`F16LoopPlant` is the airframe-plus-actuators step itself; :class:`F16PlantComponent`
wraps it for the plant node and ``ghv sim`` (trim, truth fields, actuator state, the envelope
check that ends a diverged run).

State: ``F16Model`` order [VT, α, β, φ, θ, ψ, p, q, r, north, east, h, power %]; surfaces
[elevator, aileron, rudder] rad (positive per the model's conventions); throttle 0-1.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from ghv_ros.models.f16.state import ALPHA, BETA, H, P, POW, Q, R, VT

DEG = math.pi / 180.0
SURFACE_NAMES = ("elevator", "aileron", "rudder")


@dataclass(frozen=True)
class F16PlantConfig:
    vt_fps: float = 750.0
    altitude_ft: float = 20_000.0
    xcg: float = 0.25
    dt_s: float = 0.001

    def __post_init__(self):
        for name, lo, hi in (("vt_fps", 300.0, 1000.0), ("altitude_ft", 0.0, 40_000.0),
                             ("xcg", 0.1, 0.5), ("dt_s", 1e-4, 0.01)):
            v = getattr(self, name)
            if not (lo <= v <= hi):
                raise ValueError(f"F-16 plant parameter '{name}' = {v!r} is outside [{lo}, {hi}]")


def f16_trim(vt_fps: float, altitude_ft: float, xcg: float):
    """(model, trim) of the wings-level F-16 at the given condition: a model of its own for each
    caller, the trim solved once per process and condition (the plant and the E10 controller of
    one ``ghv sim`` share it; each gets its own copy of the arrays)."""
    from ghv_ros.models.f16 import F16Model

    tr = _wings_level_trim(float(vt_fps), float(altitude_ft), float(xcg))
    return F16Model(xcg=xcg, backend="auto"), copy.deepcopy(tr)


@lru_cache(maxsize=8)
def _wings_level_trim(vt_fps: float, altitude_ft: float, xcg: float):
    from ghv_ros.models.f16 import F16Model, trim_wings_level

    tr = trim_wings_level(F16Model(xcg=xcg, backend="auto"), vt_fps, altitude_ft)
    if not tr.success:
        raise ValueError(f"no F-16 wings-level trim at VT = {vt_fps} ft/s, h = {altitude_ft} ft, xcg = {xcg}")
    return tr


class F16LoopPlant:
    """F-16 airframe (``F16Model``, numba when available) with its surface actuators.

    Parameters
    ----------
    model : F16Model
    x0 : array_like, shape (13,)
        Initial airframe state.
    surfaces0 : array_like, shape (3,)
        Initial actuator positions = initial command, [elevator, aileron, rudder] rad.
    throttle0 : float
        Throttle (0..1), held unless ``set_command`` changes it.
    actuators : F16Actuators, optional
    dt : float
        Plant step, s.
    """

    def __init__(self, model, x0, surfaces0, throttle0: float, actuators=None, dt: float = 1e-3):
        from ghv_ros.models.f16 import F16Actuators
        if not (0.0 < dt <= 0.01):
            raise ValueError(f"dt must be in (0, 0.01] s, got {dt!r}")
        self.model = model
        self.act = F16Actuators() if actuators is None else actuators
        self.dt = float(dt)
        self._x = tuple(float(v) for v in np.asarray(x0, dtype=float).reshape(13))
        self.delta = [float(v) for v in np.asarray(surfaces0, dtype=float).reshape(3)]
        self.command = list(self.delta)
        self.throttle = float(self.act.throttle(float(throttle0)))
        self._decay = math.exp(-self.dt / self.act.time_constant_s)
        self.steps = 0

    @property
    def x(self) -> np.ndarray:
        return np.array(self._x)

    @property
    def t(self) -> float:
        return self.steps * self.dt

    @property
    def surfaces(self) -> np.ndarray:
        return np.array(self.delta)

    def set_command(self, surfaces_rad, throttle: float | None = None) -> None:
        """Hold [elevator, aileron, rudder] rad (and throttle) from now on."""
        cmd = np.asarray(surfaces_rad, dtype=float).reshape(3)
        if not np.all(np.isfinite(cmd)):
            raise ValueError(f"surface command must be finite, got {cmd}")
        self.command = [float(v) for v in cmd]
        if throttle is not None and math.isfinite(throttle):
            self.throttle = float(self.act.throttle(float(throttle)))

    def advance(self) -> None:
        """One plant step dt with the held command."""
        dt, dec = self.dt, self._decay
        mid = [0.0, 0.0, 0.0]
        for i in range(3):
            lim, rl = self.act.position_limits_rad[i], self.act.rate_limits_rad_s[i]
            c = self.command[i]
            c = -lim if c < -lim else (lim if c > lim else c)
            d0 = self.delta[i]
            step = (c - d0) * (1.0 - dec)          # exact first-order lag over dt
            rmax = rl * dt
            step = -rmax if step < -rmax else (rmax if step > rmax else step)
            d1 = d0 + step
            d1 = -lim if d1 < -lim else (lim if d1 > lim else d1)
            mid[i] = 0.5 * (d0 + d1)
            self.delta[i] = d1
        self._x = self.model.step_rk4_seq(self._x, (self.throttle, mid[0], mid[1], mid[2]), dt)
        self.steps += 1

    def diverged(self) -> bool:
        """Non-finite state, |rate| > 5 rad/s, α outside [−20, 50] deg or VT < 200 ft/s."""
        x = self._x
        if not all(math.isfinite(v) for v in x):
            return True
        return (max(abs(x[P]), abs(x[Q]), abs(x[R])) > 5.0 or not (-20 * DEG < x[ALPHA] < 50 * DEG)
                or abs(x[BETA]) > 30 * DEG or x[VT] < 200.0)


class F16PlantComponent:
    surface_names = SURFACE_NAMES
    vehicle = "f16"

    def __init__(self, config: F16PlantConfig | None = None) -> None:
        from ghv_ros.models.f16.atmosphere import Atmosphere

        self.config = F16PlantConfig() if config is None else config
        self.model, self.trim = f16_trim(self.config.vt_fps, self.config.altitude_ft, self.config.xcg)
        surf0 = self.trim.u[1:4]
        self._plant = F16LoopPlant(self.model, self.trim.x, surf0, float(self.trim.u[0]), dt=self.config.dt_s)
        self._atm = Atmosphere()
        self._rate = np.zeros(3)
        self.step_count = 0
        self.t = 0.0

    @property
    def x(self) -> np.ndarray:
        return self._plant.x

    @property
    def throttle(self) -> float:
        return self._plant.throttle

    def set_command(self, surfaces_rad, throttle: float | None = None) -> None:
        self._plant.set_command(surfaces_rad, throttle)

    def advance(self, n_steps: int) -> None:
        """``n_steps`` of :meth:`step` (the plant node's call per output instant)."""
        for _ in range(n_steps):
            self.step()

    def step(self) -> None:
        before = self._plant.surfaces
        self._plant.advance()
        self._rate = (self._plant.surfaces - before) / self.config.dt_s
        self.step_count += 1
        self.t = self.step_count * self.config.dt_s
        if self._plant.diverged():
            x, d = self.x, 180.0 / math.pi
            raise FloatingPointError(
                f"F-16 left its envelope at t = {self.t:.3f} s: VT {x[VT]:.1f} ft/s, alpha {x[ALPHA] * d:.1f} deg, "
                f"beta {x[BETA] * d:.1f} deg, p, q, r {x[P] * d:.1f}, {x[Q] * d:.1f}, {x[R] * d:.1f} deg/s "
                "(envelope: VT >= 200 ft/s, alpha in (-20, 50) deg, |beta| <= 30 deg, |rates| <= 5 rad/s)")

    def truth_fields(self) -> dict[str, float]:
        x = self.x
        mach, qbar = self._atm.adc(float(x[VT]), float(x[H]))
        names = ("airspeed", "alpha", "beta", "phi", "theta", "psi", "p", "q", "r", "north", "east", "altitude")
        out = dict(zip(names, (float(v) for v in x[:H + 1])))
        out.update(mach=mach, dynamic_pressure=qbar, engine_power=float(x[POW]), throttle=self.throttle)
        return out

    def actuator_state(self):
        act = self._plant.act
        pos = self._plant.surfaces
        lim = np.asarray(act.position_limits_rad, dtype=float)
        rl = np.asarray(act.rate_limits_rad_s, dtype=float)
        return (pos, self._rate.copy(), np.asarray(self._plant.command, dtype=float),
                np.abs(pos) >= lim - 1e-12, np.abs(self._rate) >= rl - 1e-9)
