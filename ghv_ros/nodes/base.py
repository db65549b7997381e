"""Base class of the ghv_ros nodes: declared, described, range-checked parameters.

Every parameter is declared with a description and, for numbers, its allowed range, so that
``--params-file`` YAML (``node_name: ros__parameters: ...``) is checked at start-up and a bad value
stops the node with a message naming the parameter and the allowed values.
"""

from __future__ import annotations

import math

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.node import Node

from ghv_ros.nodes.runtime import ConfigurationError


class GhvNode(Node):
    def __init__(self, name: str) -> None:
        super().__init__(name)

    def declare_float(self, name: str, default: float, description: str,
                      low: float = -math.inf, high: float = math.inf, allow_nan: bool = False) -> float:
        """Declare a double parameter in [low, high] (or NaN where allowed); return its value."""
        desc = ParameterDescriptor(description=description)
        if math.isfinite(low) and math.isfinite(high) and not allow_nan:
            desc.floating_point_range = [FloatingPointRange(from_value=low, to_value=high, step=0.0)]
        try:
            value = float(self.declare_parameter(name, float(default), desc).value)
        except Exception as exc:  # rclpy raises several types for type/range violations
            raise ConfigurationError(
                f"parameter '{name}' of node '{self.get_name()}': {exc} (allowed: float in [{low}, {high}])"
            ) from None
        if math.isnan(value) and allow_nan:
            return value
        if not (low <= value <= high):
            raise ConfigurationError(
                f"parameter '{name}' of node '{self.get_name()}' = {value!r} is outside [{low}, {high}]"
            )
        return value

    def declare_int(self, name: str, default: int, description: str,
                    low: int = -(2**63), high: int = 2**63 - 1) -> int:
        desc = ParameterDescriptor(description=description)
        desc.integer_range = [IntegerRange(from_value=low, to_value=high, step=1)]
        try:
            return int(self.declare_parameter(name, int(default), desc).value)
        except Exception as exc:
            raise ConfigurationError(
                f"parameter '{name}' of node '{self.get_name()}': {exc} (allowed: integer in [{low}, {high}])"
            ) from None

    def declare_choice(self, name: str, default: str, description: str, choices: tuple[str, ...]) -> str:
        desc = ParameterDescriptor(description=f"{description} (one of {', '.join(choices)})")
        try:
            value = str(self.declare_parameter(name, default, desc).value)
        except Exception as exc:
            raise ConfigurationError(
                f"parameter '{name}' of node '{self.get_name()}': {exc} (allowed: {list(choices)})"
            ) from None
        if value not in choices:
            raise ConfigurationError(
                f"parameter '{name}' of node '{self.get_name()}' = {value!r}; allowed: {list(choices)}"
            )
        return value

    def period_from_rate(self, rate_hz: float) -> float:
        return 1.0 / rate_hz
