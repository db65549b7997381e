"""Sensor model: what the vehicle can measure, with white noise and optional bias (ROS-free).

A hypersonic vehicle measures VT, the Euler angles and the body rates; α and β only in the
experiments that say so (no vanes survive Mach 6). Each measured channel is
``y = x + bias + σ·n`` with n ~ N(0, 1) drawn from a numpy Generator seeded from the run's seed,
so the same seed gives the same noise sequence. Standard deviations are in the channel's unit
(ft/s, rad, rad/s); the dissertation's cases (SEED_GUIDE E5-E9) are e.g. σ(VT, q) =
(7.07 ft/s, 0.1 deg/s) for low noise and (10 ft/s, 0.5 deg/s) for high noise.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

CHANNELS = ("airspeed", "phi", "theta", "psi", "p", "q", "r", "alpha", "beta", "altitude")
GROUPS = {
    "airspeed": ("airspeed",),
    "attitude": ("phi", "theta", "psi"),
    "rates": ("p", "q", "r"),
    "alpha_beta": ("alpha", "beta"),
    "altitude": ("altitude",),
}


@dataclass
class SensorConfig:
    """measured: groups of GROUPS that are measured; std/bias: per channel, channel units."""

    measured: tuple[str, ...] = ("airspeed", "attitude", "rates")
    std: dict[str, float] = field(default_factory=dict)
    bias: dict[str, float] = field(default_factory=dict)
    seed: int = 0

    def validate(self) -> None:
        unknown = set(self.measured) - set(GROUPS)
        if unknown:
            raise ValueError(f"sensor 'measured' has unknown groups {sorted(unknown)}; allowed: {sorted(GROUPS)}")
        for name, table in (("std", self.std), ("bias", self.bias)):
            bad = set(table) - set(CHANNELS)
            if bad:
                raise ValueError(f"sensor '{name}' has unknown channels {sorted(bad)}; allowed: {list(CHANNELS)}")
            for k, v in table.items():
                if not math.isfinite(v) or (name == "std" and v < 0.0):
                    raise ValueError(f"sensor {name}['{k}'] = {v!r} must be finite" + (" and >= 0" if name == "std" else ""))
        if not (0 <= int(self.seed) < 2**63):
            raise ValueError(f"sensor 'seed' = {self.seed!r} must be in [0, 2**63)")


class SensorModel:
    def __init__(self, config: SensorConfig | None = None) -> None:
        self.config = SensorConfig() if config is None else config
        self.config.validate()
        self.rng = np.random.default_rng(int(self.config.seed))
        self.channels = tuple(c for g in self.config.measured for c in GROUPS[g])
        self._std = np.array([self.config.std.get(c, 0.0) for c in self.channels])
        self._bias = np.array([self.config.bias.get(c, 0.0) for c in self.channels])

    def measure(self, truth: dict[str, float]) -> dict[str, float]:
        """One sample: measured channels get bias + noise; the others are NaN."""
        x = np.array([truth[c] for c in self.channels], dtype=float)
        y = x + self._bias + self._std * self.rng.standard_normal(len(self.channels))
        out = {c: math.nan for c in CHANNELS}
        out.update(zip(self.channels, y.tolist()))
        return out
