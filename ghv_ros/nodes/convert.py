"""Conversions between ghv_msgs messages and the numerical core's dicts."""

from __future__ import annotations

from ghv_msgs.msg import VehicleState

from ghv_ros.models.ghv.state import STATE_FIELDS

TRUTH_FIELDS = STATE_FIELDS


def truth_dict(msg: VehicleState) -> dict[str, float]:
    """VehicleState -> {field: value} of the state fields (ft/s, rad, rad/s, ft)."""
    return {f: getattr(msg, f) for f in TRUTH_FIELDS}
