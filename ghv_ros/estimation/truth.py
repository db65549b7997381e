"""Truth pass-through "estimator": the interface of the estimators, the plant's own state.

Used to run a control law with perfect state information (the baseline of chapters 1-3)
through the same component interface as the observers and the EnKF.
``step(t, measurement, u_applied, truth_x=...)`` returns the truth state when the caller
(the runner, which owns the plant) passes it; otherwise it passes the measurement through
(every channel must then be measured, e.g. a noise-free SensorModel with the
``alpha_beta`` group), filling north/east with 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ghv_ros.estimation.interface import (STATE_CHANNEL, EstimateOutput, measured_vector,
                                          split_input)

__all__ = ["TruthEstimatorConfig", "TruthEstimator"]


@dataclass
class TruthEstimatorConfig:
    """period_s: sample time, s, in (0, 1]."""

    period_s: float = 0.01

    def validate(self) -> None:
        if not (0.0 < self.period_s <= 1.0):
            raise ValueError(f"period_s = {self.period_s!r} must be in (0, 1] s")


class TruthEstimator:
    """Pass-through component (x̂ = x)."""

    channels = tuple(c for c in STATE_CHANNEL if c is not None)

    def __init__(self, config: TruthEstimatorConfig | None = None):
        self.config = TruthEstimatorConfig() if config is None else config
        self.config.validate()
        self.period_s = float(self.config.period_s)

    def step(self, t: float, measurement: dict, u_applied, truth_x=None) -> EstimateOutput:
        """x̂ = ``truth_x`` (12,) if given, else the measured channels.

        Raises
        ------
        ValueError
            If ``truth_x`` is not a finite (12,) vector, or, without it, a state channel is
            missing from the measurement.
        """
        split_input(u_applied)  # same input validation as the real estimators
        if truth_x is not None:
            x = np.asarray(truth_x, dtype=float).reshape(-1)
            if x.shape != (12,) or not np.all(np.isfinite(x)):
                raise ValueError("truth_x must be a finite Ghv6Dof state of shape (12,)")
            source = 1.0
        else:
            x = np.zeros(12)
            for i, ch in enumerate(STATE_CHANNEL):
                if ch is None:
                    continue
                v = float(measurement.get(ch, math.nan))
                if not math.isfinite(v):
                    raise ValueError(f"truth pass-through without truth_x needs channel {ch!r}")
                x[i] = v
            source = 0.0
        innov = np.zeros(len(self.channels))
        y = measured_vector(measurement, self.channels)
        ok = np.isfinite(y)
        x_ch = np.array([x[STATE_CHANNEL.index(c)] for c in self.channels])
        innov[ok] = y[ok] - x_ch[ok]
        innov[~ok] = math.nan
        return EstimateOutput(x.copy(), np.zeros(12), innov,
                              {"from_truth_state": source,
                               "passthrough_mask": np.ones(12)})
