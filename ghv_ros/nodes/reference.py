"""Reference node: publishes the commanded trajectory (ReferenceCommand) at a fixed rate.

Stage ``reference`` (rate ``graph.reference_rate_hz``). Parameters (``reference: ros__parameters:``):
  command_type   angles_aero (alpha, beta) | euler (phi, theta, psi) | body_rates (p, q, r)
  channel        which field carries the profile: alpha, beta, phi, theta, psi, p, q or r
  shape          doublet | ramp_hold_return | sinusoid | step | constant
  amplitude_deg  amplitude, deg (or deg/s for body rates)
  start_s, width_s, ramp_s, hold_s, period_s   profile timing, s
  airspeed_fps   VT command for the throttle PID, ft/s
The stage runs on the node clock: with use_sim_time the profile's t is simulated time.
"""

from __future__ import annotations

import math

from ghv_msgs.msg import ReferenceCommand

from ghv_ros.nodes.runtime import ConfigurationError, run
from ghv_ros.nodes.stage import StageNode
from ghv_ros.scenarios.profiles import make_profile

TOPIC = "reference/command"
COMMAND_TYPES = {
    "angles_aero": (ReferenceCommand.ANGLES_AERO, ("alpha", "beta")),
    "euler": (ReferenceCommand.ANGLES_EULER, ("phi", "theta", "psi")),
    "body_rates": (ReferenceCommand.BODY_RATES, ("p", "q", "r")),
}
PROFILE_FIELDS = {
    "doublet": ("start_s", "width_s"),
    "ramp_hold_return": ("start_s", "ramp_s", "hold_s"),
    "sinusoid": ("start_s", "period_s"),
    "step": ("start_s",),
    "constant": (),
}


class ReferenceNode(StageNode):
    def __init__(self) -> None:
        super().__init__("reference")
        kind = self.declare_choice("command_type", "angles_aero", "commanded quantities", tuple(COMMAND_TYPES))
        self._type, channels = COMMAND_TYPES[kind]
        self._channel = self.declare_choice("channel", channels[0], "field carrying the profile", channels)
        shape = self.declare_choice("shape", "doublet", "profile shape", tuple(PROFILE_FIELDS))
        amp = math.radians(self.declare_float("amplitude_deg", 4.0, "amplitude, deg or deg/s", -90.0, 90.0))
        timing = {
            "start_s": self.declare_float("start_s", 1.0, "profile start, s", 0.0, 1e6),
            "width_s": self.declare_float("width_s", 2.0, "doublet half-period, s", 1e-3, 1e6),
            "ramp_s": self.declare_float("ramp_s", 2.0, "ramp duration, s", 1e-3, 1e6),
            "hold_s": self.declare_float("hold_s", 20.0, "hold duration, s", 0.0, 1e6),
            "period_s": self.declare_float("period_s", 10.0, "sinusoid period, s", 1e-3, 1e6),
        }
        self._airspeed = self.declare_float("airspeed_fps", math.nan, "VT command, ft/s (NaN: hold trim)",
                                            0.0, 20000.0, allow_nan=True)
        names = {"start_s": "start", "width_s": "width", "ramp_s": "ramp", "hold_s": "hold", "period_s": "period"}
        try:
            self._profile = make_profile(shape, amplitude=amp,
                                         **{names[k]: timing[k] for k in PROFILE_FIELDS[shape]})
        except ValueError as exc:
            raise ConfigurationError(f"node 'reference': {exc}") from None
        self._shape = shape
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
        msg.profile = self._shape
        for f in ("alpha", "beta", "phi", "theta", "psi", "p", "q", "r"):
            setattr(msg, f, math.nan)
        for f in COMMAND_TYPES_FIELDS[self._type]:
            setattr(msg, f, 0.0)
        setattr(msg, self._channel, self._profile(t))
        msg.airspeed = self._airspeed
        self._pub.publish(msg)


COMMAND_TYPES_FIELDS = {code: fields for code, fields in COMMAND_TYPES.values()}


def main(args=None) -> int:
    return run(ReferenceNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
