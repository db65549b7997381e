"""Conversions between ghv_msgs messages and the numerical core's arrays and dicts."""

from __future__ import annotations

import math

from ghv_msgs.msg import VehicleState

GHV_FIELDS = ("airspeed", "phi", "theta", "psi", "beta", "alpha", "p", "q", "r", "north", "east", "altitude")


def stamp_from_seconds(msg_stamp, t: float) -> None:
    ns = int(round(t * 1e9))
    msg_stamp.sec, msg_stamp.nanosec = divmod(ns, 1_000_000_000)


def vehicle_state_from_ghv(x, t: float, mach: float, qbar: float, throttle: float) -> VehicleState:
    """Ghv6Dof state (12,) -> VehicleState stamped at simulated time t (s)."""
    msg = VehicleState()
    stamp_from_seconds(msg.header.stamp, t)
    msg.header.frame_id = "body"
    msg.vehicle = "ghv6dof"
    for name, value in zip(GHV_FIELDS, x):
        setattr(msg, name, float(value))
    msg.mach = float(mach)
    msg.dynamic_pressure = float(qbar)
    msg.engine_power = math.nan
    msg.throttle = float(throttle)
    return msg


def truth_dict(msg: VehicleState) -> dict[str, float]:
    return {f: getattr(msg, f) for f in GHV_FIELDS}
