"""Limits of the inlet unstart ellipses (dissertation section 3.7.1), in plain Python.

The outer ellipse at Mach 6 is α 14.5 / −5.7 deg, β ±5.4 deg; the inner (restart) one is 0.3
times it ("70 % smaller"); both scale linearly with Mach (see ``unstart.py`` for the model).
Kept apart from the model's compiled kernels so that a reader of these numbers (the α-β plane
figure of ``ghv analyze``) does not load numba (~60 MB of resident memory).
"""

from __future__ import annotations

import math

#: (α_max, α_min, β_max) of the outer ellipse at REFERENCE_MACH, deg
OUTER_DEG = (14.5, -5.7, 5.4)
#: inner ellipse limits as a fraction of the outer ones
INNER_SCALE = 0.3
REFERENCE_MACH = 6.0


def ellipse_limits_rad(mach: float, inner: bool = False, outer_rad: tuple[float, float, float] | None = None,
                       inner_scale: float = INNER_SCALE,
                       reference_mach: float = REFERENCE_MACH) -> tuple[float, float, float]:
    """(α_max, α_min, β_max) in rad of the outer (or inner) ellipse at ``mach``; ``outer_rad``:
    the outer limits at ``reference_mach`` in rad (default OUTER_DEG)."""
    a_max, a_min, b_max = outer_rad if outer_rad is not None else tuple(math.radians(v) for v in OUTER_DEG)
    k = mach / reference_mach
    if inner:
        k *= inner_scale
    return a_max * k, a_min * k, b_max * k
