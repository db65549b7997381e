"""The reference stage's parameters (ROS-free): what it commands and the airspeed command.

Each commanded channel's profile parameters (``<channel>.shape``, ``.amplitude_deg``, ...) and
their defaults are ``scenarios/profiles.CHANNEL_FIELDS``, read by ``channel_commands`` for the
reference node and ``ghv sim`` alike.
"""

from __future__ import annotations

import math

from ghv_ros.runtime.parameters import ParamSpec

#: The commanded quantities of ``command_type``: α, β (chapters 1-3, 6), φ, θ, ψ (chapters 4-5),
#: p, q, r (chapter 7).
COMMAND_TYPE_CHANNELS = {
    "angles_aero": ("alpha", "beta"),
    "euler": ("phi", "theta", "psi"),
    "body_rates": ("p", "q", "r"),
}

REFERENCE_PARAMETERS = (
    ParamSpec("command_type", "angles_aero", "commanded quantities: angles_aero (α, β), euler "
              "(φ, θ, ψ) or body_rates (p, q, r)", choices=tuple(COMMAND_TYPE_CHANNELS)),
    ParamSpec("add_trim_alpha", False, "add the trim α of the flight condition to the α command "
              "(the dissertation's doublets are about trim)"),
    ParamSpec("airspeed_fps", math.nan, "airspeed command to the VT loop (NaN: hold the trim VT)", "ft/s",
              0.0, 20000.0, allow_nan=True),
)
