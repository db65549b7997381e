"""The velocity node's choice of law (``law``), apart from the laws themselves: the launcher
reads it to check the settings that must agree across nodes before any node starts, without
loading numba and SciPy.

Choices: the two-loop tracking law (``stages/velocity_ndi``), the chapter-7 sampled-data or
continuous + ZOH laws (``stages/sampled_data_velocity_ndi``) or the observer-based laws of E5,
E7, E9 (``stages/observer_based_ndi``, both control levels in the velocity node).
"""

from __future__ import annotations

from ghv_ros.runtime.parameters import ParamSpec

__all__ = ["VELOCITY_LAW"]

VELOCITY_LAW = ParamSpec("law", "tracking", "velocity-level law: tracking (two-loop, sections 1.4, "
                         "2.5), sampled_data or continuous_zoh (chapter 7), observer_based (E5, E7, E9)",
                         choices=("tracking", "sampled_data", "continuous_zoh", "observer_based"))
