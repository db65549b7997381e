"""Exogenous disturbance forces and moments at the c.g. (body axes), as rectangular pulses.

The dissertation's experiments inject one-second force pulses: E2 1250 lbf along +z at
17 s and 2000 lbf along −y at 20 s (section 2.5), E4 500 lbf (prevention) or 2500 lbf
(recovery) along +z at 10.8 s (section 3.7). A pulse is active for
``start_s ≤ t < start_s + duration_s``. Units: s, lbf, lbf·ft; axes x forward, y right,
z down.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ghv_ros.models._jit import njit

_AXES = {"x": 0, "y": 1, "z": 2}


@dataclass(frozen=True)
class DisturbancePulse:
    """One rectangular pulse of force (lbf) or moment (lbf·ft) along one body axis.

    ``magnitude`` is signed: a −y force is ``axis="y", magnitude=-2000``.
    """

    axis: str
    start_s: float
    duration_s: float
    magnitude: float
    kind: str = "force"

    def __post_init__(self):
        if self.axis not in _AXES:
            raise ValueError(f"axis = {self.axis!r} must be one of {sorted(_AXES)}")
        if self.kind not in ("force", "moment"):
            raise ValueError(f"kind = {self.kind!r} must be 'force' or 'moment'")
        if not (self.duration_s > 0.0):
            raise ValueError(f"duration_s = {self.duration_s!r} must be > 0 s")
        if not (self.start_s >= 0.0):
            raise ValueError(f"start_s = {self.start_s!r} must be >= 0 s")

    def active(self, t: float) -> bool:
        """True while ``start_s ≤ t < start_s + duration_s``."""
        return self.start_s <= t < self.start_s + self.duration_s


class DisturbanceSchedule:
    """Sum of pulses; call it as ``schedule(t) -> (force (3,) lbf, moment (3,) lbf·ft)``.

    It has the signature of ``Ghv6Dof.disturbance``.
    """

    def __init__(self, pulses=()):
        self.pulses = tuple(pulses)
        for p in self.pulses:
            if not isinstance(p, DisturbancePulse):
                raise ValueError(f"pulses must be DisturbancePulse objects, got {p!r}")

    def as_array(self) -> np.ndarray:
        """Pulses as rows [channel, start_s, duration_s, magnitude], shape (n, 4); channel
        0-2 force x, y, z (lbf), 3-5 moment x, y, z (lbf·ft). For :func:`pulses_at`."""
        rows = [[(_AXES[p.axis] + (3 if p.kind == "moment" else 0)), p.start_s,
                 p.duration_s, p.magnitude] for p in self.pulses]
        return np.array(rows, dtype=float).reshape(-1, 4)

    def __call__(self, t: float):
        force = np.zeros(3)
        moment = np.zeros(3)
        for p in self.pulses:
            if p.active(t):
                (force if p.kind == "force" else moment)[_AXES[p.axis]] += p.magnitude
        return force, moment


def experiment_e2_alpha() -> DisturbanceSchedule:
    """E2 α case (section 2.5): 1250 lbf along +z at 17 s for 1 s."""
    return DisturbanceSchedule([DisturbancePulse("z", 17.0, 1.0, 1250.0)])


def experiment_e2_beta() -> DisturbanceSchedule:
    """E2 β case (section 2.5): 2000 lbf along −y at 20 s for 1 s."""
    return DisturbanceSchedule([DisturbancePulse("y", 20.0, 1.0, -2000.0)])


def experiment_e4(recovery: bool = False) -> DisturbanceSchedule:
    """E4 (section 3.7): +z at 10.8 s for 1 s, 500 lbf (prevention) or 2500 lbf (recovery)."""
    return DisturbanceSchedule(
        [DisturbancePulse("z", 10.8, 1.0, 2500.0 if recovery else 500.0)])


@njit
def pulses_at(pulses, t, exo):
    """Add the pulses of :meth:`DisturbanceSchedule.as_array` active at t into ``exo`` (6,)
    = [force (lbf), moment (lbf·ft)]; same rule as ``DisturbancePulse.active``."""
    for i in range(pulses.shape[0]):
        start = pulses[i, 1]
        if start <= t < start + pulses[i, 2]:
            exo[int(pulses[i, 0])] += pulses[i, 3]


def parse_pulses(spec: str) -> DisturbanceSchedule:
    """A schedule from its text form, as the plant's ``disturbance_pulses`` parameter gives it.

    ``"z force 10.8 1.0 500; y force 20 1 -2000"``: pulses separated by ``;``, each
    ``axis kind start_s duration_s magnitude`` (axis x|y|z, kind force|moment, magnitude in lbf
    or lbf·ft, signed). An empty string is no disturbance.
    """
    pulses = []
    for i, item in enumerate(p for p in spec.split(";") if p.strip()):
        fields = item.split()
        if len(fields) != 5:
            raise ValueError(f"disturbance pulse {i + 1} {item.strip()!r}: expected 'axis kind start_s "
                             f"duration_s magnitude', e.g. 'z force 10.8 1.0 500'")
        axis, kind = fields[0], fields[1]
        try:
            start, duration, magnitude = (float(v) for v in fields[2:])
        except ValueError:
            raise ValueError(f"disturbance pulse {i + 1} {item.strip()!r}: start_s, duration_s and "
                             "magnitude must be numbers") from None
        pulses.append(DisturbancePulse(axis, start, duration, magnitude, kind))
    return DisturbanceSchedule(pulses)
