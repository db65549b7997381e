"""F-16 plant component: the Stevens & Lewis airframe with its surface actuators (ROS-free).

The same role as ``components/plant.py`` for the GHV: one ``step()`` advances the fixed step
``dt_s`` (1 ms) with the last command held (zero-order hold); the actuators are first-order lags
with rate and position limits (``F16Actuators``, data from vehicle.json), integrated exactly over
the step; the airframe by RK4 (numba-compiled when available, ``F16Model(backend="auto")``). The
initial state is the wings-level trim at (vt_fps, altitude_ft, xcg) — E10: 750 ft/s, 20,000 ft,
0.25 c̄. No input time delay (chapter 7's F-16 example has none).

State: ``F16Model`` order [VT, α, β, φ, θ, ψ, p, q, r, north, east, h, power %]; surfaces
[elevator, aileron, rudder] rad (positive per the model's conventions); throttle 0-1.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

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
    """(model, trim) of the wings-level F-16 at the given condition."""
    from ghv_ros.models.f16 import F16Model, trim_wings_level

    model = F16Model(xcg=xcg, backend="auto")
    tr = trim_wings_level(model, vt_fps, altitude_ft)
    if not tr.success:
        raise ValueError(f"no F-16 wings-level trim at VT = {vt_fps} ft/s, h = {altitude_ft} ft, xcg = {xcg}")
    return model, tr


class F16PlantComponent:
    surface_names = SURFACE_NAMES
    vehicle = "f16"

    def __init__(self, config: F16PlantConfig | None = None) -> None:
        from ghv_ros.models.f16.atmosphere import Atmosphere
        from ghv_ros.sim.sampled_data_loop import F16LoopPlant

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

    def step(self) -> None:
        before = self._plant.surfaces
        self._plant.advance()
        self._rate = (self._plant.surfaces - before) / self.config.dt_s
        self.step_count += 1
        self.t = self.step_count * self.config.dt_s
        if self._plant.diverged():
            raise FloatingPointError(f"F-16 left its envelope at t = {self.t:.3f} s: {np.round(self.x, 3)}")

    def truth_fields(self) -> dict[str, float]:
        x = self.x
        mach, qbar = self._atm.adc(float(x[0]), float(x[11]))
        names = ("airspeed", "alpha", "beta", "phi", "theta", "psi", "p", "q", "r", "north", "east", "altitude")
        out = dict(zip(names, (float(v) for v in x[:12])))
        out.update(mach=mach, dynamic_pressure=qbar, engine_power=float(x[12]), throttle=self.throttle)
        return out

    def actuator_state(self):
        act = self._plant.act
        pos = self._plant.surfaces
        lim = np.asarray(act.position_limits_rad, dtype=float)
        rl = np.asarray(act.rate_limits_rad_s, dtype=float)
        return (pos, self._rate.copy(), np.asarray(self._plant.command, dtype=float),
                np.abs(pos) >= lim - 1e-12, np.abs(self._rate) >= rl - 1e-9)
