"""Fused GHV plant loop: input delay, actuators, inlet unstart and RK4 in one compiled call.

At a 1 kHz plant step, composing the Python objects of this package per step (the delay
FIFO, the actuators, the unstart hysteresis, ``Ghv6Dof.rk4_steps``) costs about 15 µs of
Python per step, i.e. ~65× real time, although the RK4 step itself takes ~1.5 µs. This
module runs the same per-step sequence for ``n_steps`` steps inside one compiled kernel
(numba, see ``_jit.py``), with the controller's command held over the call (the controllers
are sampled-data systems: their period is a whole number of plant steps).

Per step k (time t = k·dt), in this order:

1. the held surface command enters the input delay (``delay.py``: a FIFO of whole steps)
   and the command of ``delay_s`` ago comes out;
2. the equations of motion use the actuator positions at the start of the step (held over
   it) and the held throttle;
3. the inlet unstart hysteresis (``unstart.py``) is updated from the state at the start of
   the step (Mach from US76 at the current altitude), which sets the thrust/drag switch;
4. one RK4 step of ``six_dof.ghv_rhs`` with the constant exogenous force/moment plus the
   disturbance pulses active at mid-step t + dt/2;
5. the actuators (``actuators.py``) advance over dt with the delayed command.

It is the sequence of ``ghv_ros.stages.plant.PlantComponent.step`` and gives the same
numbers as composing the Python objects (``test/test_ghv_six_dof.py`` checks it to 1e-12).
Units: s, rad, ft, lbf.
"""

from __future__ import annotations

import numpy as np

from ghv_ros.models._jit import njit
from ghv_ros.models.actuators import SecondOrderActuators, _actuator_kernel
from ghv_ros.models.atmosphere import us76, us76_kernel
from ghv_ros.models.delay import InputDelay
from ghv_ros.models.disturbances import DisturbanceSchedule, pulses_at
from ghv_ros.models.ghv.six_dof import N_BUF, N_DIAG, Ghv6Dof, ghv_rk4_generated, rk4_step_into
from ghv_ros.models.ghv.state import ALPHA, BETA, H, VT
from ghv_ros.models.ghv.unstart import InletUnstartModel, ellipse_value_kernel

# Layout of the float parameter vector of the loop kernel.
_L_DT, _L_K_RATE, _L_A_RATE, _L_PMAX, _L_RMAX, _L_DECAY, _L_H = 0, 1, 2, 3, 4, 5, 6
_L_US_ON, _L_AMAX, _L_AMIN, _L_BMAX, _L_INNER, _L_REFM, _L_SPLIT = 7, 8, 9, 10, 11, 12, 13
_N_LOOP = 14

DEFAULT_UNSTART = object()
"""Default of ``FusedGhvPlant(unstart=...)``: a new ``InletUnstartModel()``."""


@njit
def _delay_and_hold(cmd, ring, index, delayed, act_pos, throttle, u):
    """The first two parts of a plant step: the held command enters the delay ring (its next
    slot at ``index[0]``) and the command of ``ring.shape[0]`` steps ago comes out into
    ``delayed`` (no ring: the command itself); ``u`` = [actuator positions, throttle], held
    over the step."""
    n_delay = ring.shape[0]
    if n_delay == 0:
        for j in range(4):
            delayed[j] = cmd[j]
    else:
        i = index[0]
        for j in range(4):
            delayed[j] = ring[i, j]
            ring[i, j] = cmd[j]
        index[0] = (i + 1) % n_delay
    for j in range(4):
        u[j] = act_pos[j]
    u[4] = throttle


@njit
def plant_loop_kernel(coef, slot, p_alpha, p_mach, p_clbv, bounds, prm, lp, phi, gam,
                      n_sub, x, cmd, throttle, exo_const, pulses, act_pos, act_rate, fifo,
                      ints, flags, n_steps):
    """Advance the plant ``n_steps`` steps in place (see the module docstring).

    In/out: ``x`` (12,), ``act_pos``/``act_rate`` (4,), ``fifo`` (n_delay, 4) with its next
    index in ``ints[0]`` and the step count in ``ints[1]``, ``flags[0]`` the unstart state
    (1.0 unstarted).
    """
    dt = lp[_L_DT]
    k1 = np.empty(12)
    k2 = np.empty(12)
    k3 = np.empty(12)
    k4 = np.empty(12)
    xt = np.empty(12)
    diag = np.empty(N_DIAG)
    buf = np.empty(N_BUF)
    u = np.empty(5)
    delayed = np.empty(4)
    exo = np.empty(6)
    for _ in range(n_steps):
        # 1. input delay; 2. held inputs: actuator positions at the start of the step
        _delay_and_hold(cmd, fifo, ints, delayed, act_pos, throttle, u)
        # 3. unstart hysteresis from the state at the start of the step
        if lp[_L_US_ON] > 0.5:
            _, _, _, a_snd = us76_kernel(x[H])
            k = (x[VT] / a_snd) / lp[_L_REFM]
            if flags[0] > 0.5:
                ki = k * lp[_L_INNER]
                if ellipse_value_kernel(x[ALPHA], x[BETA], lp[_L_AMAX] * ki, lp[_L_AMIN] * ki,
                                        lp[_L_BMAX] * ki, lp[_L_SPLIT] > 0.5) <= 1.0:
                    flags[0] = 0.0
            elif ellipse_value_kernel(x[ALPHA], x[BETA], lp[_L_AMAX] * k, lp[_L_AMIN] * k,
                                      lp[_L_BMAX] * k, lp[_L_SPLIT] > 0.5) > 1.0:
                flags[0] = 1.0
        # 4. RK4 step with the disturbance at mid-step
        t = ints[1] * dt
        for j in range(6):
            exo[j] = exo_const[j]
        pulses_at(pulses, t + 0.5 * dt, exo)
        rk4_step_into(coef, slot, p_alpha, p_mach, p_clbv, bounds, prm, x, u, exo[0:3],
                      exo[3:6], flags[0], dt, k1, k2, k3, k4, xt, diag, buf)
        # 5. actuators with the delayed command
        _actuator_kernel(act_pos, act_rate, delayed, n_sub, lp[_L_H], phi, gam,
                         lp[_L_DECAY], lp[_L_K_RATE], lp[_L_A_RATE], lp[_L_PMAX],
                         lp[_L_RMAX])
        ints[1] += 1


@njit
def held_command_steps(prm, x, cmd, throttle, unstarted, exo_rows, ring, head, act_pos, act_rate,
                       n_sub, h, phi, gam, decay, k_rate, a_rate, p_max, r_max, dt, delayed):
    """``exo_rows.shape[0]`` steps of ``PlantComponent.step`` without an inlet model, in place, with
    the very operations of its Python composition (the same numbers, bit for bit;
    ``test/test_plant_component.py``): the delay ring (``InputDelay.ring``, oldest at ``head[0]``), RK4 of the
    generated aerodynamics (``ghv_rk4_generated``, one step, exogenous row k = [force, moment]),
    the actuators with the delayed command clipped to ±p_max (``SecondOrderActuators.step``).
    ``delayed`` (4,) receives the delayed command of the last step."""
    u = np.empty(5)
    x_out = np.empty(12)
    clipped = np.empty(4)
    for k in range(exo_rows.shape[0]):
        _delay_and_hold(cmd, ring, head, delayed, act_pos, throttle, u)
        ghv_rk4_generated(prm, x, u, exo_rows[k], unstarted, dt, 1, x_out)
        for j in range(12):
            x[j] = x_out[j]
        for j in range(4):
            clipped[j] = min(max(delayed[j], -p_max), p_max)
        _actuator_kernel(act_pos, act_rate, clipped, n_sub, h, phi, gam, decay, k_rate, a_rate, p_max, r_max)


class FusedGhvPlant:
    """The GHV plant (delay, actuators, unstart, 6-DOF) advanced by one compiled kernel.

    Parameters
    ----------
    x0 : array_like, shape (12,)
        Initial state (``Ghv6Dof.state_names``).
    command0 : array_like, shape (4,)
        Initial surface command and actuator positions, rad (e.g. the trim deflections);
        it also fills the delay line.
    throttle0 : float
        Initial throttle, 0..1.
    dt : float
        Plant step, s, > 0.
    model : Ghv6Dof, optional
        Vehicle model (its ``force_ext_lbf``/``moment_ext_lbf_ft`` are added every step;
        its ``disturbance`` is ignored: pass ``disturbance`` here).
    actuators : SecondOrderActuators, optional
        Actuator parameters and initial state (default: the dissertation's, starting at
        ``command0``).
    delay_s : float
        Input delay, s, a whole number of steps (default 0.01).
    unstart : InletUnstartModel or None
        Unstart hysteresis (default ``InletUnstartModel()``; None disables it).
    disturbance : DisturbanceSchedule or None
        Force/moment pulses.
    """

    def __init__(self, x0, command0, throttle0: float, dt: float = 1e-3,
                 model: Ghv6Dof | None = None,
                 actuators: SecondOrderActuators | None = None, delay_s: float = 0.01,
                 unstart: InletUnstartModel | None | object = DEFAULT_UNSTART,
                 disturbance: DisturbanceSchedule | None = None):
        if not (dt > 0.0):
            raise ValueError(f"dt = {dt!r} must be > 0 s")
        self.model = Ghv6Dof() if model is None else model
        self.x = np.array(x0, dtype=float).reshape(12)
        cmd0 = np.array(command0, dtype=float).reshape(4)
        self.dt = float(dt)
        self.actuators = (SecondOrderActuators(n=4, initial_position_rad=cmd0)
                          if actuators is None else actuators)
        if self.actuators.n != 4:
            raise ValueError(f"actuators must have 4 channels, got {self.actuators.n}")
        self.delay = InputDelay(delay_s, dt, initial=cmd0)  # validates delay_s
        self.unstart = InletUnstartModel() if unstart is DEFAULT_UNSTART else unstart
        self.disturbance = DisturbanceSchedule() if disturbance is None else disturbance
        self.command = cmd0.copy()
        self.throttle = float(min(max(throttle0, 0.0), 1.0))
        self._fifo = np.tile(cmd0, (self.delay.n_samples, 1)).reshape(-1, 4)
        self._ints = np.zeros(2, dtype=np.int64)
        self._flags = np.zeros(1)
        if self.unstart is not None and self.unstart.unstarted:
            self._flags[0] = 1.0
        self._pulses = np.ascontiguousarray(self.disturbance.as_array())
        act = self.actuators
        self._n_sub, h, self._phi, self._gam, decay, k_rate, a_rate = act.substeps(dt)
        lp = np.zeros(_N_LOOP)
        lp[_L_DT] = dt
        lp[_L_K_RATE] = k_rate
        lp[_L_A_RATE] = a_rate
        lp[_L_PMAX] = act.position_limit
        lp[_L_RMAX] = act.rate_limit
        lp[_L_DECAY] = decay
        lp[_L_H] = h
        if self.unstart is not None:
            lp[_L_US_ON] = 1.0
            lp[_L_AMAX], lp[_L_AMIN], lp[_L_BMAX] = self.unstart.outer_rad
            lp[_L_INNER] = self.unstart.inner_scale
            lp[_L_REFM] = self.unstart.reference_mach
            lp[_L_SPLIT] = 1.0 if self.unstart.shape == "split" else 0.0
        self._lp = lp

    @property
    def t(self) -> float:
        """Simulated time, s (step count × dt)."""
        return float(self._ints[1] * self.dt)

    @property
    def inlet_unstarted(self) -> bool:
        """Current inlet state."""
        return bool(self._flags[0] > 0.5)

    @property
    def mach(self) -> float:
        """Mach number of the current state."""
        return float(self.x[VT] / us76(float(self.x[H])).a)

    def set_command(self, surfaces_rad, throttle: float | None = None) -> None:
        """Hold a new surface command (rad, (4,)) and throttle (0..1; None keeps it)."""
        cmd = np.asarray(surfaces_rad, dtype=float).reshape(4)
        if not np.all(np.isfinite(cmd)):
            raise ValueError(f"surface command must be finite, got {cmd}")
        self.command = cmd.copy()
        if throttle is not None:
            self.throttle = float(min(max(throttle, 0.0), 1.0))

    def advance(self, n_steps: int = 1) -> np.ndarray:
        """Advance ``n_steps`` plant steps with the held command; returns the state (copy)."""
        if n_steps < 1:
            raise ValueError(f"n_steps = {n_steps!r} must be >= 1")
        m = self.model
        act = self.actuators
        plant_loop_kernel(*m._tables, m._prm, self._lp, self._phi, self._gam, self._n_sub,
                          self.x, self.command, self.throttle, m._exo, self._pulses,
                          act.position, act.rate, self._fifo, self._ints, self._flags,
                          int(n_steps))
        if self.unstart is not None:
            self.unstart.unstarted = self.inlet_unstarted
        return self.x.copy()
