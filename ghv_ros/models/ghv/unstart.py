"""Inlet unstart model of dissertation section 3.7.1 (hysteresis between two ellipses).

The inlet state depends only on α, β and Mach. Starting from a started inlet, it unstarts
when (α, β) leaves the *outer* ellipse; once unstarted, it restarts only when (α, β) is back
inside the *inner* ellipse (section 3.7.1, Fig. 3.11). Between the two the previous state is
kept (hysteresis).

Ellipse definition. Each ellipse is given, as in the text, by its α limits (upper α_max,
lower α_min) and its symmetric β limit ±β_max; at Mach 6 the outer one is α 14.5 / −5.7 deg,
β ±5.4 deg and the inner one α 4.35 / −1.71 deg, β ±1.62 deg ("70 % smaller": exactly 0.3
times the outer limits, so both shrink toward α = β = 0). The figure itself did not survive
the text extraction, so the shape is a stated choice:

* ``shape="ellipse"`` (default): a true ellipse through the four limits, centred at
  α_c = (α_max + α_min)/2, β = 0, semi-axes (α_max − α_min)/2 and β_max; inside when
  ((α − α_c)/a)² + (β/β_max)² ≤ 1;
* ``shape="split"``: two half-ellipses centred at the origin, semi-axis α_max above α = 0
  and −α_min below, β_max across (reaches each limit along the axes through level flight).

Mach scaling: "the size of the ellipsoids vary linearly with Mach number"; all limits are
multiplied by M / 6 (the values above are for Mach 6).

Units: rad internally; the constructor takes the limits in degrees (``*_deg``).
"""

from __future__ import annotations

import math

from ghv_ros.models._jit import njit, python_version
from ghv_ros.models.ghv.unstart_limits import INNER_SCALE, OUTER_DEG, REFERENCE_MACH, ellipse_limits_rad

SHAPES = ("ellipse", "split")


@njit
def ellipse_value_kernel(alpha_rad, beta_rad, a_max, a_min, b_max, split):
    """Ellipse function of limits (α_max, α_min, β_max) in rad: ≤ 1 inside, > 1 outside.

    ``split`` false: true ellipse centred at (α_max + α_min)/2; true: two half-ellipses
    centred at the origin (module docstring).
    """
    if split:
        da = alpha_rad / (a_max if alpha_rad >= 0.0 else -a_min)
    else:
        da = (alpha_rad - 0.5 * (a_max + a_min)) / (0.5 * (a_max - a_min))
    db = beta_rad / b_max
    return da * da + db * db


# Scalar calls from Python use the uncompiled function (a numba dispatch costs more).
_ELLIPSE_PY = python_version(ellipse_value_kernel)


class InletUnstartModel:
    """Hysteresis unstart/restart logic (section 3.7.1).

    Parameters
    ----------
    outer_deg : tuple of 3 floats
        (α_max, α_min, β_max) of the outer ellipse at the reference Mach, deg; α_max > 0 >
        α_min, β_max > 0. Default (14.5, −5.7, 5.4).
    inner_scale : float
        Inner ellipse limits as a fraction of the outer ones, in (0, 1); default 0.3.
    reference_mach : float
        Mach number of the given limits, > 0 (default 6).
    shape : {"ellipse", "split"}
        See the module docstring.
    """

    def __init__(self, outer_deg=OUTER_DEG, inner_scale: float = INNER_SCALE,
                 reference_mach: float = REFERENCE_MACH, shape: str = "ellipse"):
        a_max, a_min, b_max = (float(v) for v in outer_deg)
        if not (a_max > 0.0 > a_min):
            raise ValueError(f"outer_deg alpha limits ({a_max}, {a_min}) must satisfy "
                             "alpha_max > 0 > alpha_min")
        if not (b_max > 0.0):
            raise ValueError(f"outer_deg beta limit {b_max} must be > 0")
        if not (0.0 < inner_scale < 1.0):
            raise ValueError(f"inner_scale = {inner_scale!r} must be in (0, 1)")
        if not (reference_mach > 0.0):
            raise ValueError(f"reference_mach = {reference_mach!r} must be > 0")
        if shape not in SHAPES:
            raise ValueError(f"shape = {shape!r} must be one of {SHAPES}")
        self.outer_rad = (math.radians(a_max), math.radians(a_min), math.radians(b_max))
        self.inner_scale = float(inner_scale)
        self.reference_mach = float(reference_mach)
        self.shape = shape
        self.unstarted = False

    def limits_rad(self, mach: float, inner: bool = False) -> tuple[float, float, float]:
        """(α_max, α_min, β_max) in rad of the outer (or inner) ellipse at ``mach``."""
        return ellipse_limits_rad(mach, inner, self.outer_rad, self.inner_scale, self.reference_mach)

    def ellipse_value(self, mach: float, alpha_rad: float, beta_rad: float,
                      inner: bool = False) -> float:
        """Ellipse function: ≤ 1 inside (or on) the ellipse, > 1 outside."""
        if not (mach > 0.0):
            raise ValueError(f"mach = {mach!r} must be > 0")
        a_max, a_min, b_max = self.limits_rad(mach, inner)
        return _ELLIPSE_PY(float(alpha_rad), float(beta_rad), a_max, a_min, b_max,
                           self.shape == "split")

    def update(self, mach: float, alpha_rad: float, beta_rad: float) -> bool:
        """Advance the hysteresis with the current flight condition; returns ``unstarted``.

        Started → unstarted exactly when the point is outside the outer ellipse (value > 1);
        unstarted → started only when it is inside the inner ellipse (value ≤ 1).
        """
        if self.unstarted:
            if self.ellipse_value(mach, alpha_rad, beta_rad, inner=True) <= 1.0:
                self.unstarted = False
        elif self.ellipse_value(mach, alpha_rad, beta_rad) > 1.0:
            self.unstarted = True
        return self.unstarted

    def reset(self, unstarted: bool = False) -> None:
        """Set the inlet state (started by default)."""
        self.unstarted = bool(unstarted)
