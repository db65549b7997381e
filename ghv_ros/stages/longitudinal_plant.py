"""Longitudinal GHV plant component: the chapter-4 truth plant as the plant node runs it
(ROS-free).

The same step as :class:`~ghv_ros.stages.plant.PlantComponent` (held command → input
delay → second-order actuators → one RK4 step of the plant), with the longitudinal model of
section 4.2, eqs. (4.1)-(4.14) (:class:`~ghv_ros.models.ghv.longitudinal.GhvLongitudinal`)
in place of the 6-DOF one: the truth plant of experiments E5 and E6. It starts from the same
level trim (for symmetric flight the two models agree, ``test_ghv_longitudinal.py``).

What the longitudinal model does not have, the component refuses rather than ignores: an
inlet unstart model (it needs β; ``unstart_enabled`` must be false) and disturbance pulses.
The state is reported in the 6-DOF layout with β = φ = ψ = p = r = 0 and north = east = 0
(the 5-state model does not integrate the ground track).

Units: s, rad, ft, lbf. State: ``GhvLongitudinal.state_names``.
"""

from __future__ import annotations

import numpy as np

from ghv_ros.stages.plant import PlantComponent, PlantConfig
from ghv_ros.models.ghv.longitudinal import GhvLongitudinal
from ghv_ros.models.integrators import rk4_step


class LongitudinalPlantComponent(PlantComponent):
    """GHV longitudinal plant: input delay -> actuators -> RK4 of (4.3)-(4.6) and ḣ."""

    vehicle = "ghv_longitudinal"

    def __init__(self, config: PlantConfig | None = None) -> None:
        c = PlantConfig(unstart_enabled=False) if config is None else config
        if c.unstart_enabled:
            raise ValueError("unstart_enabled must be false with the longitudinal plant: its "
                             "inlet unstart model needs the sideslip angle (section 3.7.1)")
        if c.disturbance.pulses:
            raise ValueError("disturbance pulses are modelled by the 6-DOF plant only "
                             "(vehicle: ghv6dof)")
        super().__init__(c)
        self.longitudinal = GhvLongitudinal(vehicle=self.model.vehicle)
        self.x5 = GhvLongitudinal.from_six_dof_state(self.trim.x)

    @property
    def x(self) -> np.ndarray:
        """The state in the 6-DOF layout (12,), β = φ = ψ = p = r = 0, north = east = 0."""
        return GhvLongitudinal.to_six_dof_state(self.x5)

    @x.setter
    def x(self, value) -> None:
        # The base class sets the trim state once; keep the longitudinal part of it.
        self.x5 = GhvLongitudinal.from_six_dof_state(value)

    def advance(self, n_steps: int) -> None:
        """``n_steps`` of :meth:`step` (the plant node's call per output instant)."""
        for _ in range(n_steps):
            self.step()

    def step(self) -> None:
        """Advance one fixed step dt with the held command."""
        dt = self.config.dt_s
        self.delayed_command = self.delay.push(self.command)
        u = self._input()  # actuator positions at the start of the step, held over it
        self.x5 = rk4_step(self.longitudinal.derivatives, self.t, self.x5, u, dt)
        self.actuators.step(self.delayed_command, dt)
        self.step_count += 1
        self.t = self.step_count * dt
