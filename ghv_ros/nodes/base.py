"""Base class of the ghv_ros nodes: declared, described, range-checked parameters.

Every parameter is declared with a description and, for numbers, its allowed range, so that
``--params-file`` YAML (``node_name: ros__parameters: ...``) is checked at start-up and a bad value
stops the node with a message naming the parameter and the allowed values.
"""

from __future__ import annotations

import math
import sys

import yaml
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.node import Node

from ghv_ros.components.schedule import period_ns
from ghv_ros.graph import CLOCK_MODES, DEFAULT_RATES_HZ
from ghv_ros.nodes.runtime import ConfigurationError

# Parameters rclpy itself may receive for any node.
_ROS_OWN = {"use_sim_time", "start_type_description_service", "qos_overrides"}


def params_files(argv: list[str] | None = None) -> list[str]:
    """The --params-file arguments of this process's command line, in order."""
    argv = sys.argv if argv is None else argv
    return [argv[i + 1] for i, a in enumerate(argv[:-1]) if a == "--params-file"]


class GhvNode(Node):
    """Every ghv_ros node: declared parameters, the graph's clock mode and stage rates."""

    def __init__(self, name: str) -> None:
        super().__init__(name)
        self.clock_mode = self.declare_choice("graph.clock_mode", "lockstep", "graph clock mode", CLOCK_MODES)
        self.stage_periods_ns: dict[str, int] = {}
        for stage, rate in DEFAULT_RATES_HZ.items():
            hz = self.declare_float(f"graph.{stage}_rate_hz", rate, f"rate of the {stage} stage, Hz", 0.1, 10000.0)
            self.stage_periods_ns[stage] = period_ns(rate_hz=hz)

    @staticmethod
    def _param_sections(section: str):
        """(file, parameters of ``section``) for every --params-file of this process."""
        for path in params_files():
            try:
                with open(path, encoding="utf-8") as f:
                    doc = yaml.safe_load(f) or {}
            except (OSError, yaml.YAMLError):
                continue  # rclpy itself reports an unreadable file
            yield path, ((doc.get(section) or {}).get("ros__parameters") or {})

    def _where(self, key: str) -> str:
        """Which parameter file sets this node's parameter ``key`` (for error messages)."""
        files = []
        for section in (self.get_name(), "/" + self.get_name(), "/**"):
            files += [path for path, params in self._param_sections(section) if key in params and path not in files]
        return f" (set in {', '.join(files)})" if files else ""

    def _wildcard_keys(self) -> set[str]:
        """Keys set only for all nodes (``/**`` sections): each node takes the ones it has."""
        return {k for _path, params in self._param_sections("/**") for k in params}

    def declare_config(self, cls, prefix: str = "", skip: tuple[str, ...] = (), fixed: dict | None = None):
        """Declare every field of a component config dataclass as a parameter and build it."""
        from ghv_ros.components.config_io import config_from_params, field_defaults

        values = {}
        for name, default in field_defaults(cls).items():
            if name in skip:
                continue
            key = prefix + name
            try:
                values[name] = self.declare_parameter(
                    key, default, ParameterDescriptor(description=f"{cls.__name__}.{name}")).value
            except Exception as exc:
                raise ConfigurationError(
                    f"parameter '{key}' of node '{self.get_name()}'{self._where(key)}: {exc}") from None
        try:
            return config_from_params(cls, values, f" of node '{self.get_name()}'", fixed)
        except ValueError as exc:
            raise ConfigurationError(f"{exc}{'; files: ' + ', '.join(params_files()) if params_files() else ''}") from None

    def check_unknown_parameters(self) -> None:
        """Refuse parameters given for this node (in its own file section or on the command line)
        that it does not have."""
        unknown = sorted(set(self._parameter_overrides) - set(self._parameters) - _ROS_OWN
                         - self._wildcard_keys())
        if unknown:
            where = "; ".join(f"'{k}'{self._where(k)}" for k in unknown)
            raise ConfigurationError(
                f"node '{self.get_name()}' has no parameter {where}; its parameters are: "
                f"{', '.join(sorted(set(self._parameters) - _ROS_OWN))}")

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
                f"parameter '{name}' of node '{self.get_name()}'{self._where(name)}: {exc} "
                f"(allowed: float in [{low}, {high}])"
            ) from None
        if math.isnan(value) and allow_nan:
            return value
        if not (low <= value <= high):
            raise ConfigurationError(
                f"parameter '{name}' of node '{self.get_name()}'{self._where(name)} = {value!r} "
                f"is outside [{low}, {high}]"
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
                f"parameter '{name}' of node '{self.get_name()}'{self._where(name)}: {exc} "
                f"(allowed: integer in [{low}, {high}])"
            ) from None

    def declare_choice(self, name: str, default: str, description: str, choices: tuple[str, ...]) -> str:
        desc = ParameterDescriptor(description=f"{description} (one of {', '.join(choices)})")
        try:
            value = str(self.declare_parameter(name, default, desc).value)
        except Exception as exc:
            raise ConfigurationError(
                f"parameter '{name}' of node '{self.get_name()}'{self._where(name)}: {exc} "
                f"(allowed: {list(choices)})"
            ) from None
        if value not in choices:
            raise ConfigurationError(
                f"parameter '{name}' of node '{self.get_name()}'{self._where(name)} = {value!r}; "
                f"allowed: {list(choices)}"
            )
        return value

    def declare_list(self, name: str, default: list, description: str):
        """Declare a list parameter (strings or numbers); its elements are checked by the caller."""
        try:
            return list(self.declare_parameter(name, default, ParameterDescriptor(description=description)).value)
        except Exception as exc:
            raise ConfigurationError(
                f"parameter '{name}' of node '{self.get_name()}'{self._where(name)}: {exc}") from None
