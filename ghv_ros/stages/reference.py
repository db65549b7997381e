"""The reference stage's parameters (ROS-free): what it commands, each commanded channel's
profile, and the airspeed command.

Each channel c of ``command_type`` has the profile parameters of :func:`channel_parameters`
(``c.shape``, ``c.amplitude_deg``, ...); the reference node declares them and ``ghv sim`` reads
them through the same schema, and :func:`channel_commands` builds the profiles
(``scenarios/profiles.ChannelCommand``) of both.
"""

from __future__ import annotations

import math

from ghv_ros.runtime.parameters import ParamSpec
from ghv_ros.scenarios.profiles import PROFILE_ARGS, ChannelCommand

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

#: Rate channels: their amplitude and offset are in deg/s.
RATE_CHANNELS = ("p", "q", "r")


def channel_parameters(channel: str) -> tuple[ParamSpec, ...]:
    """The profile parameters of one commanded channel (``<channel>.<field>``); which of the
    timing fields a shape reads: ``scenarios/profiles.PROFILE_ARGS``."""
    unit = "deg/s" if channel in RATE_CHANNELS else "deg"
    c = channel
    return (
        ParamSpec(f"{c}.shape", "constant", f"{c} command profile", choices=tuple(PROFILE_ARGS)),
        ParamSpec(f"{c}.amplitude_deg", 0.0, f"{c} profile amplitude", unit, -1e3, 1e3),
        ParamSpec(f"{c}.offset_deg", 0.0, f"{c} constant offset added to the profile", unit, -1e3, 1e3),
        ParamSpec(f"{c}.start_s", 1.0, f"{c} profile start (doublet, ramp_hold_return, sinusoid, step)", "s",
                  0.0, 1e6),
        ParamSpec(f"{c}.width_s", 2.0, f"{c} doublet half-width", "s", 0.0, 1e6),
        ParamSpec(f"{c}.ramp_s", 2.0, f"{c} ramp_hold_return ramp time", "s", 0.0, 1e6),
        ParamSpec(f"{c}.hold_s", 20.0, f"{c} ramp_hold_return hold time", "s", 0.0, 1e6),
        ParamSpec(f"{c}.period_s", 10.0, f"{c} sinusoid period", "s", 0.0, 1e6),
        ParamSpec(f"{c}.end_s", 1.0e6, f"{c} step end", "s", 0.0, 1e6),
    )


def channels_parameters(channels: tuple[str, ...]) -> tuple[ParamSpec, ...]:
    """:func:`channel_parameters` of every channel, in order."""
    return tuple(s for ch in channels for s in channel_parameters(ch))


def channel_commands(values: dict, channels: tuple[str, ...], extra_offset_rad: dict | None = None) -> dict:
    """channel -> ``ChannelCommand`` of the checked values of :func:`channels_parameters`
    (``{"<channel>.<field>": value}``); ``extra_offset_rad`` adds to a channel's offset (rad).
    ValueError from a profile that does not accept its values."""
    out = {}
    for ch in channels:
        fields = {s.name.split(".", 1)[1]: values[s.name] for s in channel_parameters(ch)}
        shape = fields.pop("shape")
        cmd = ChannelCommand(shape, **fields)
        if extra_offset_rad and ch in extra_offset_rad:
            cmd.offset += extra_offset_rad[ch]
        out[ch] = cmd
    return out
