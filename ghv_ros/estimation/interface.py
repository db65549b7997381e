"""What every estimator component shares: its output, measurement parsing, the 12-state map.

An estimator is a ROS-free component with ``period_s`` and

    step(t, measurement, u_applied) -> EstimateOutput

called once per sample at simulated time t (s). ``measurement`` is the dict of
:meth:`ghv_ros.models.sensors.SensorModel.measure` (channel -> value in ft/s, rad, rad/s, ft;
NaN when not measured at this sample). ``u_applied`` is the input applied over the sample
interval that ends at t, ``(surfaces (4,) rad, throttle)`` or a (5,) array
[δf,r, δf,l, δt,r, δt,l, δth]: each estimator predicts from its previous sample time to t
with it, then corrects with the measurement taken at t.

``x_hat`` is always in the :class:`~ghv_ros.models.ghv.six_dof.Ghv6Dof` state order
[VT, φ, θ, ψ, β, α, p, q, r, north, east, h]. States an estimator does not estimate are
filled from the measurement when that channel is measured (else 0; north/east are 0, h is
the altitude the estimator used for q̄), and listed in ``diagnostics`` under
``"passthrough_mask"`` (1.0 = filled, not estimated).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from ghv_ros.models.ghv.six_dof import STATE_NAMES
from ghv_ros.models.ghv.state import H

__all__ = ["EstimateOutput", "STATE_NAMES", "STATE_CHANNEL", "split_input",
           "measured_vector", "altitude_for_qbar", "fill_full_state"]

#: Sensor channel of each Ghv6Dof state (None: no sensor channel).
STATE_CHANNEL = ("airspeed", "phi", "theta", "psi", "beta", "alpha", "p", "q", "r",
                 None, None, "altitude")


class EstimateOutput(NamedTuple):
    """One estimator sample.

    Attributes
    ----------
    x_hat : ndarray (12,)
        Estimate in Ghv6Dof order (ft/s, rad, rad/s, ft).
    std : ndarray (12,) or (0,)
        1-σ of each state (same units), NaN for states not estimated; empty for estimators
        without a covariance (the nonlinear observers).
    innovation : ndarray (m,)
        y − C x̂⁻ of the measured channels the estimator uses (its ``channels``), NaN for a
        channel missing at this sample.
    diagnostics : dict
        Names -> floats or 1-D arrays.
    """

    x_hat: np.ndarray
    std: np.ndarray
    innovation: np.ndarray
    diagnostics: dict


def split_input(u_applied) -> tuple[np.ndarray, float]:
    """(surfaces (4,) rad, throttle) from ``(surfaces, throttle)`` or a (5,) array."""
    if isinstance(u_applied, tuple) and len(u_applied) == 2:
        surf, thr = u_applied
        surf = np.asarray(surf, dtype=float).reshape(-1)
        thr = float(thr)
    else:
        arr = np.asarray(u_applied, dtype=float).reshape(-1)
        if arr.shape != (5,):
            raise ValueError("u_applied must be (surfaces (4,), throttle) or shape (5,), "
                             f"got shape {arr.shape}")
        surf, thr = arr[:4], float(arr[4])
    if surf.shape != (4,):
        raise ValueError(f"u_applied surfaces must have shape (4,), got {surf.shape}")
    if not (np.all(np.isfinite(surf)) and math.isfinite(thr)):
        raise ValueError("u_applied must be finite")
    return surf, thr


def measured_vector(measurement: dict, channels: tuple[str, ...]) -> np.ndarray:
    """Values of ``channels`` (NaN when absent or not measured), shape (len(channels),)."""
    return np.array([float(measurement.get(c, math.nan)) for c in channels])


def altitude_for_qbar(measurement: dict, fallback_ft: float) -> float:
    """Measured altitude when available (q̄'s atmosphere is known, Assumption 4.2.2), else
    the configured flight-condition altitude."""
    h = float(measurement.get("altitude", math.nan))
    return h if math.isfinite(h) else float(fallback_ft)


def fill_full_state(estimated: dict[int, float], measurement: dict, h_ft: float
                    ) -> tuple[np.ndarray, np.ndarray]:
    """12-state vector: ``estimated`` {index: value} plus measured/zero fill.

    Returns
    -------
    x12 : ndarray (12,)
    passthrough_mask : ndarray (12,)  1.0 where the value was filled, not estimated.
    """
    x = np.zeros(12)
    mask = np.ones(12)
    for i, ch in enumerate(STATE_CHANNEL):
        if ch is not None:
            v = float(measurement.get(ch, math.nan))
            if math.isfinite(v):
                x[i] = v
    x[H] = h_ft
    for i, v in estimated.items():
        x[i] = v
        mask[i] = 0.0
    return x, mask
