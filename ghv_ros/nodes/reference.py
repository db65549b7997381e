"""Reference node: publishes the commanded trajectory (ReferenceCommand) at its instants.

Stage ``reference`` (rate ``graph.reference_rate_hz``). ``command_type`` selects the commanded
quantities: angles_aero (α, β: chapters 1-3, 6), euler (φ, θ, ψ: chapters 4-5) or body_rates
(p, q, r: chapter 7). Each channel c has a profile (scenarios/profiles.py) set by the parameters
``c.shape`` (constant | doublet | ramp_hold_return | sinusoid | step), ``c.amplitude_deg``,
``c.offset_deg``, ``c.start_s``, ``c.width_s``, ``c.ramp_s``, ``c.hold_s``, ``c.period_s``,
``c.end_s`` (deg or deg/s, s; ``stages/reference.channel_parameters``). ``add_trim_alpha: true`` adds the trim α of ``flight.mach``,
``flight.altitude_ft`` to the α command (the dissertation's doublets are about trim).
With use_sim_time, t is simulated time; ``airspeed_fps`` (NaN: hold trim) goes to the VT loop.
"""

from __future__ import annotations

import math

from ghv_msgs.msg import ReferenceCommand

from ghv_ros.models.ghv.state import ALPHA
from ghv_ros.nodes.ndi_common import declare_flight_condition
from ghv_ros.nodes.executable import ConfigurationError, run
from ghv_ros.nodes.stage import StageNode
from ghv_ros.stages.reference import (COMMAND_TYPE_CHANNELS, REFERENCE_PARAMETERS, channel_commands,
                                     channels_parameters)

TOPIC = "reference/command"
_MSG_TYPE = {"angles_aero": ReferenceCommand.ANGLES_AERO, "euler": ReferenceCommand.ANGLES_EULER,
             "body_rates": ReferenceCommand.BODY_RATES}
COMMAND_TYPES = {k: (_MSG_TYPE[k], ch) for k, ch in COMMAND_TYPE_CHANNELS.items()}
ALL_CHANNELS = ("alpha", "beta", "phi", "theta", "psi", "p", "q", "r")


def trim_alpha(mach: float, altitude_ft: float) -> float:
    from ghv_ros.models.ghv.trim import trim_level

    return float(trim_level(mach, altitude_ft).x[ALPHA])


class ReferenceNode(StageNode):
    def __init__(self) -> None:
        super().__init__("reference")
        v = self.declare_schema(REFERENCE_PARAMETERS)
        self._type, self._channels = COMMAND_TYPES[v["command_type"]]
        mach, h = declare_flight_condition(self)
        add_trim = v["add_trim_alpha"]
        params = self.declare_schema(channels_parameters(self._channels))
        offsets = {"alpha": trim_alpha(mach, h)} if add_trim and "alpha" in self._channels else None
        try:
            self._commands = channel_commands(params, self._channels, offsets)
        except ValueError as exc:
            raise ConfigurationError(f"node 'reference': {exc}") from None
        self._profile_name = "+".join(f"{ch}:{params[ch + '.shape']}" for ch in self._channels)
        self._airspeed = v["airspeed_fps"]
        self._pub = self.publisher(ReferenceCommand, TOPIC)
        if not self.get_parameter("use_sim_time").value:
            # On wall time the profile starts at the node's first instant.
            self._next_ns = self.get_clock().now().nanoseconds
        self._t0_ns = self._next_ns
        self.start_timer()

    def compute(self, t_ns: int, inputs: dict) -> None:
        t = (t_ns - self._t0_ns) * 1e-9
        msg = ReferenceCommand()
        self.stamp(msg, t_ns)
        msg.command_type = self._type
        msg.profile = self._profile_name
        for f in ALL_CHANNELS:
            setattr(msg, f, self._commands[f](t) if f in self._commands else math.nan)
        msg.airspeed = self._airspeed
        self._pub.publish(msg)


def main(args=None) -> int:
    return run(ReferenceNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
