"""Plant component: the GHV 6-DOF truth plant as the plant node runs it (ROS-free).

One ``step()`` advances simulated time by the fixed plant step ``dt`` (1 ms by default) with the
last surface command held (zero-order hold: the controllers are sampled-data systems). Per step:

1. the held command enters the input time delay (0.01 s by default, a FIFO of whole steps);
2. the actuators (second order, position and rate limits) are advanced with the delayed command;
   the equations of motion see the actuator positions at the start of the step, held over it;
3. the inlet unstart model is updated from the state at the start of the step (section 3.7.1);
   while unstarted the plant has no thrust and more drag;
4. the equations of motion (1.30)-(1.36) are integrated by one RK4 step, with the disturbance
   force and moment of the schedule (evaluated at mid-step) and the throttle held.

Units: s, rad, ft, lbf. State layout: ``Ghv6Dof.state_names``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ghv_ros.models.actuators import SecondOrderActuators
from ghv_ros.models.atmosphere import dynamic_pressure, us76
from ghv_ros.models.delay import InputDelay
from ghv_ros.models.disturbances import DisturbanceSchedule
from ghv_ros.models.ghv.six_dof import Ghv6Dof
from ghv_ros.models.ghv.state import ALPHA, BETA, H, VT
from ghv_ros.models.ghv.trim import trim_level
from ghv_ros.models.ghv.unstart import InletUnstartModel
from ghv_ros.models.ghv.vehicle import SURFACE_NAMES


#: GHV surface actuator models (the plant node's ``actuators`` parameter, ``PlantConfig``
#: keyword arguments).
#: "dissertation": the common set-up of section 1.4.1 (second order, 25 Hz, ζ 0.7, ±30 deg,
#: 100 deg/s), the default of every experiment but E11.
#: "direct": E11 (section 7.6: "the GHV was modified such that a digital control signal with
#: a designer chosen controller sample time could be implemented"): the held command reaches
#: the surfaces almost at once (250 Hz, ζ 0.7, ±30 deg, 10,000 deg/s: ~1 ms lag, no rate
#: limit reached). Under the 1.4.1 actuators the sampled-data law as specified does not track
#: (its one-step-ahead inversion does not model the ~9 ms actuator lag nor the rate limit): at
#: 0.01 s the surfaces sit at their limits in 97 % of the samples and the roll-rate error peaks
#: at three times the command.
ACTUATOR_MODELS = {
    "dissertation": dict(actuator_wn_hz=25.0, actuator_zeta=0.7, position_limit_deg=30.0,
                         rate_limit_dps=100.0),
    "direct": dict(actuator_wn_hz=250.0, actuator_zeta=0.7, position_limit_deg=30.0,
                   rate_limit_dps=1.0e4),
}


@dataclass
class PlantConfig:
    """Plant settings. Ranges are checked in ``PlantComponent``.

    mach, altitude_ft : trim condition of the initial state (Mach 5-8, 70,000-100,000 ft).
    dt_s : fixed integration step, s (1e-4 to 0.01).
    delay_s : input time delay, s (0 to 0.1, a whole number of steps).
    actuator_zeta, actuator_wn_hz, position_limit_deg, rate_limit_dps : actuator model.
    unstart_enabled : inlet unstart model on/off.
    disturbance : schedule of exogenous force/moment pulses.
    """

    mach: float = 6.0
    altitude_ft: float = 80_000.0
    dt_s: float = 0.001
    delay_s: float = 0.01
    actuator_zeta: float = 0.7
    actuator_wn_hz: float = 25.0
    position_limit_deg: float = 30.0
    rate_limit_dps: float = 100.0
    unstart_enabled: bool = True
    disturbance: DisturbanceSchedule = field(default_factory=DisturbanceSchedule)


def _check_range(name: str, value: float, low: float, high: float) -> None:
    if not (low <= value <= high):
        raise ValueError(f"plant parameter '{name}' = {value!r} is outside [{low}, {high}]")


class PlantComponent:
    """GHV 6-DOF plant: input delay -> actuators -> RK4 of (1.30)-(1.36), unstart, disturbances."""

    surface_names = SURFACE_NAMES
    vehicle = "ghv6dof"

    def __init__(self, config: PlantConfig | None = None) -> None:
        c = PlantConfig() if config is None else config
        _check_range("dt_s", c.dt_s, 1e-4, 0.01)
        _check_range("delay_s", c.delay_s, 0.0, 0.1)
        _check_range("actuator_wn_hz", c.actuator_wn_hz, 0.1, 1000.0)
        self.config = c
        self.model = Ghv6Dof()
        self.model.disturbance = c.disturbance
        self.trim = trim_level(c.mach, c.altitude_ft, self.model)
        self.x = self.trim.x.copy()
        self.t = 0.0
        self.step_count = 0
        self.command = self.trim.u[:4].copy()  # held surface command, rad
        self.throttle = float(self.trim.u[4])
        self.delay = InputDelay(c.delay_s, c.dt_s, initial=self.command)
        self.actuators = SecondOrderActuators(
            n=4, zeta=c.actuator_zeta, wn_rps=2.0 * np.pi * c.actuator_wn_hz,
            position_limit_deg=c.position_limit_deg, rate_limit_dps=c.rate_limit_dps,
            initial_position_rad=self.command)
        self.inlet = InletUnstartModel() if c.unstart_enabled else None
        self.delayed_command = self.command.copy()

    def set_command(self, surfaces_rad, throttle: float | None = None) -> None:
        """Hold a new surface command (rad, shape (4,)) and throttle (0-1; None keeps it)."""
        cmd = np.asarray(surfaces_rad, dtype=float).reshape(4)
        if not np.all(np.isfinite(cmd)):
            raise ValueError(f"surface command must be finite, got {cmd}")
        self.command = cmd
        if throttle is not None and np.isfinite(throttle):
            self.throttle = float(np.clip(throttle, 0.0, 1.0))

    @property
    def mach(self) -> float:
        """Mach number of the current state (US76 speed of sound at the current altitude)."""
        return float(self.x[VT] / us76(float(self.x[H])).a)

    def truth_fields(self) -> dict[str, float]:
        """The VehicleState fields of the current state (ft/s, rad, rad/s, ft, lbf/ft^2)."""
        names = ("airspeed", "phi", "theta", "psi", "beta", "alpha", "p", "q", "r", "north", "east", "altitude")
        out = dict(zip(names, (float(v) for v in self.x)))
        out.update(mach=self.mach, dynamic_pressure=dynamic_pressure(us76(float(self.x[H])).rho, float(self.x[VT])),
                   engine_power=float("nan"), throttle=self.throttle)
        return out

    def actuator_state(self):
        """(position, rate, command after the delay, position-limited, rate-limited), rad and rad/s."""
        a = self.actuators
        return (a.position.copy(), a.rate.copy(), self.delayed_command.copy(),
                np.abs(a.position) >= a.position_limit - 1e-12, np.abs(a.rate) >= a.rate_limit - 1e-12)

    def _input(self) -> np.ndarray:
        return np.concatenate([self.actuators.position, [self.throttle]])

    def advance(self, n_steps: int) -> None:
        """``n_steps`` of :meth:`step`, the same numbers bit for bit; without an inlet model (and
        with the generated aerodynamics) in one compiled call (``plant_loop.held_command_steps``):
        about 2 µs a step instead of 12 (the plant node calls it once per output instant)."""
        m = self.model
        if self.inlet is not None or m.unstart_model is not None or not m.aero.use_generated or n_steps < 1:
            for _ in range(n_steps):
                self.step()
            return
        from ghv_ros.models.ghv.plant_loop import held_command_steps

        dt = self.config.dt_s
        rows = np.empty((n_steps, 6))
        pulses = m.disturbance is not None and m.disturbance.pulses
        for k in range(n_steps):
            if not pulses:
                rows[k] = m._exo + 0.0  # as rk4_steps: zeros (no pulse) + the constant part
                continue
            df, dm = m.disturbance((self.step_count + k) * dt + 0.5 * dt * 1)  # rk4_steps' mid-step
            rows[k, 0:3] = df
            rows[k, 3:6] = dm
            rows[k] += m._exo
        a = self.actuators
        delayed = np.empty(4)
        x = np.array(self.x, dtype=float)
        held_command_steps(m._prm, x, np.asarray(self.command, dtype=float), float(self.throttle),
                           1.0 if m.inlet_unstarted else 0.0, rows, self.delay.ring, self.delay.head,
                           a.position, a.rate, *a.substeps(dt), a.position_limit, a.rate_limit, dt, delayed)
        self.x = x
        self.delayed_command = delayed
        self.step_count += n_steps
        self.t = self.step_count * dt

    def step(self) -> None:
        """Advance one fixed step dt with the held command."""
        dt = self.config.dt_s
        self.delayed_command = self.delay.push(self.command)
        u = self._input()  # actuator positions at the start of the step, held over it
        if self.inlet is not None:
            self.model.inlet_unstarted = self.inlet.update(self.mach, self.x[ALPHA], self.x[BETA])
        self.x = self.model.rk4_steps(self.t, self.x, u, dt)
        self.actuators.step(self.delayed_command, dt)
        self.step_count += 1
        self.t = self.step_count * dt  # no accumulated round-off in simulated time
