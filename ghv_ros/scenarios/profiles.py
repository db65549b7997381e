"""Command profiles of the dissertation's experiments, as pure functions of time.

Every profile maps simulated time t (s) to one commanded value in the unit of its amplitude
(angles in rad, rates in rad/s). Profiles are plain callables so that the reference node, the
in-process runner and the tests evaluate exactly the same command.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


def _check_positive(name: str, value: float) -> None:
    if not (value > 0.0 and math.isfinite(value)):
        raise ValueError(f"{name} must be finite and > 0, got {value!r}")


@dataclass(frozen=True)
class Doublet:
    """+amplitude on [start, start + width), -amplitude on [start + width, start + 2 width), else 0."""

    amplitude: float
    start: float = 1.0
    width: float = 2.0

    def __post_init__(self) -> None:
        _check_positive("width", self.width)

    def __call__(self, t: float) -> float:
        s = t - self.start
        if 0.0 <= s < self.width:
            return self.amplitude
        if self.width <= s < 2.0 * self.width:
            return -self.amplitude
        return 0.0


@dataclass(frozen=True)
class RampHoldReturn:
    """Ramp 0 -> amplitude over ``ramp`` s from ``start``, hold ``hold`` s, ramp back to 0."""

    amplitude: float
    start: float = 1.0
    ramp: float = 2.0
    hold: float = 20.0

    def __post_init__(self) -> None:
        _check_positive("ramp", self.ramp)
        if self.hold < 0.0:
            raise ValueError(f"hold must be >= 0, got {self.hold!r}")

    def __call__(self, t: float) -> float:
        s = t - self.start
        if s <= 0.0:
            return 0.0
        if s < self.ramp:
            return self.amplitude * s / self.ramp
        s -= self.ramp
        if s < self.hold:
            return self.amplitude
        s -= self.hold
        if s < self.ramp:
            return self.amplitude * (1.0 - s / self.ramp)
        return 0.0


@dataclass(frozen=True)
class Sinusoid:
    """amplitude * sin(2 pi (t - start) / period) for t >= start, else 0."""

    amplitude: float
    start: float = 0.0
    period: float = 10.0

    def __post_init__(self) -> None:
        _check_positive("period", self.period)

    def __call__(self, t: float) -> float:
        if t < self.start:
            return 0.0
        return self.amplitude * math.sin(2.0 * math.pi * (t - self.start) / self.period)


@dataclass(frozen=True)
class Step:
    """amplitude for start <= t < end (end = inf: hold for ever), else 0."""

    amplitude: float
    start: float = 1.0
    end: float = math.inf

    def __call__(self, t: float) -> float:
        return self.amplitude if self.start <= t < self.end else 0.0


@dataclass(frozen=True)
class Constant:
    amplitude: float = 0.0

    def __call__(self, t: float) -> float:
        return self.amplitude


PROFILES = {
    "doublet": Doublet,
    "ramp_hold_return": RampHoldReturn,
    "sinusoid": Sinusoid,
    "step": Step,
    "constant": Constant,
}


@dataclass(frozen=True)
class RampedDoublet:
    """Doublet with ramps: 0 → +A over ``ramp`` s from ``start``, hold, +A → −A over
    ``reversal`` s centred on start + width, hold, −A → 0 over ``ramp`` ending at
    start + 2·width; else 0.

    The attitude doublets of the robustness analyses (sections 4.7 / 5.7, Figures 4.5 / 5.9:
    "each doublet command lasted for a total of 20 s"); the ramps keep θ̇*d (Φ̇*d) finite. A
    step doublet asks q̇m = −aq·q̄d = 150 deg/s² at each jump, about 45 deg of surface on this
    vehicle; ``ramp`` = 2 s gives at most 6 deg/s for a 6 deg doublet, inside q̄d = 10 deg/s.

    ``reversal`` (s; None: ``ramp``) sets the slope of the +A → −A ramp, 2A/reversal;
    ``reversal = 2·ramp`` gives every edge the slope A/ramp (the E8 episodes,
    ``sim/montecarlo_episodes.py``, which says why).
    """

    amplitude: float
    start: float = 5.0
    width: float = 10.0
    ramp: float = 2.0
    reversal: float | None = None

    def __post_init__(self) -> None:
        if not (0.0 < self.ramp <= self.width):
            raise ValueError(f"ramp = {self.ramp!r} must be in (0, width = {self.width!r}]")
        if self.reversal is not None and not (0.0 < self.reversal <= 2.0 * self.width):
            raise ValueError(f"reversal = {self.reversal!r} s must be in "
                             f"(0, 2·width = {2.0 * self.width!r}]")

    def corners(self) -> tuple[tuple[float, float], ...]:
        """The six (time s, value rad) corners of the piecewise-linear profile, in order."""
        a, r = self.amplitude, self.ramp
        rev = r if self.reversal is None else self.reversal
        return ((self.start, 0.0), (self.start + r, a), (self.start + self.width - rev / 2, a),
                (self.start + self.width + rev / 2, -a), (self.start + 2 * self.width - r, -a),
                (self.start + 2 * self.width, 0.0))

    def __call__(self, t: float) -> float:
        pts = self.corners()
        if t <= pts[0][0] or t >= pts[-1][0]:
            return 0.0
        for (t0, v0), (t1, v1) in zip(pts[:-1], pts[1:]):
            if t0 <= t < t1:
                return v0 + (v1 - v0) * (t - t0) / (t1 - t0)
        return 0.0


def profile_rate(profile, t: float, h: float = 1e-6) -> float:
    """Forward-difference rate of a piecewise-linear profile (exact off the corners), per s.

    Piecewise-constant profiles (:class:`Doublet`, :class:`Step`) give 0: their jumps have no
    finite rate, and a difference across a jump (a sample time a rounding error before it)
    would feed an amplitude/h spike into θ̇*d, Φ̇*d and, through the saturated branch of
    (4.41)/(5.33), into the offset of θd, Φd. The rate limit of (4.42)/(5.34) takes the step.
    """
    if isinstance(profile, (Doublet, Step)):
        return 0.0
    return (profile(t + h) - profile(t)) / h


def make_profile(shape: str, **kwargs: float):
    """Build a profile by name; unknown names or fields give an error listing the allowed ones."""
    try:
        cls = PROFILES[shape]
    except KeyError:
        raise ValueError(f"profile shape {shape!r} is not known; allowed: {sorted(PROFILES)}") from None
    allowed = set(cls.__dataclass_fields__)
    unknown = set(kwargs) - allowed
    if unknown:
        raise ValueError(f"profile {shape!r} has no field(s) {sorted(unknown)}; allowed: {sorted(allowed)}")
    return cls(**kwargs)


#: The profile fields each shape reads (``<channel>.<field>`` parameters, ``stages/reference.py``) ->
#: the profile's constructor argument.
PROFILE_ARGS = {
    "doublet": {"start_s": "start", "width_s": "width"},
    "ramp_hold_return": {"start_s": "start", "ramp_s": "ramp", "hold_s": "hold"},
    "sinusoid": {"start_s": "start", "period_s": "period"},
    "step": {"start_s": "start", "end_s": "end"},
    "constant": {},
}


class ChannelCommand:
    """offset + profile(t) of one commanded channel; angles and rates in rad (rad/s)."""

    def __init__(self, shape: str, amplitude_deg: float, offset_deg: float = 0.0, **timing: float) -> None:
        if shape not in PROFILE_ARGS:
            raise ValueError(f"shape {shape!r} is not known; allowed: {sorted(PROFILE_ARGS)}")
        args = {PROFILE_ARGS[shape][k]: v for k, v in timing.items() if k in PROFILE_ARGS[shape]}
        self.profile = make_profile(shape, amplitude=math.radians(amplitude_deg), **args)
        self.offset = math.radians(offset_deg)

    def __call__(self, t: float) -> float:
        return self.offset + self.profile(t)
