"""Sensors node: samples the truth state at its instants and publishes noisy measurements.

Stage ``sensors`` (rate ``graph.sensors_rate_hz``): at instant t it measures the plant's latest
truth sample at or before t with the seeded sensor model (``ghv_ros.models.sensors``) and stamps
the measurement t.

Parameters: measured (groups: airspeed, attitude, rates, alpha_beta, altitude);
std_airspeed_fps, std_attitude_deg, std_rates_dps, std_alpha_beta_deg (1-sigma); seed.
"""

from __future__ import annotations

import math

from ghv_msgs.msg import Measurement, VehicleState
from rcl_interfaces.msg import ParameterDescriptor

from ghv_ros.models.sensors import GROUPS, SensorConfig, SensorModel
from ghv_ros.nodes.convert import truth_dict
from ghv_ros.nodes.runtime import ConfigurationError, run
from ghv_ros.nodes.stage import StageNode


class SensorsNode(StageNode):
    def __init__(self) -> None:
        super().__init__("sensors")
        measured = self.declare_parameter(
            "measured", ["airspeed", "attitude", "rates"],
            ParameterDescriptor(description=f"measured groups, of {sorted(GROUPS)}")).value
        std_v = self.declare_float("std_airspeed_fps", 0.0, "VT noise 1-sigma, ft/s", 0.0, 1000.0)
        std_att = math.radians(self.declare_float("std_attitude_deg", 0.0, "Euler angle noise, deg", 0.0, 10.0))
        std_rate = math.radians(self.declare_float("std_rates_dps", 0.0, "body rate noise, deg/s", 0.0, 10.0))
        std_ab = math.radians(self.declare_float("std_alpha_beta_deg", 0.0, "alpha/beta noise, deg", 0.0, 10.0))
        seed = self.declare_int("seed", 0, "noise seed (the run's seed)", 0, 2**62)
        std = {"airspeed": std_v, "phi": std_att, "theta": std_att, "psi": std_att,
               "p": std_rate, "q": std_rate, "r": std_rate, "alpha": std_ab, "beta": std_ab}
        try:
            self.model = SensorModel(SensorConfig(measured=tuple(measured), std=std, seed=seed))
        except ValueError as exc:
            raise ConfigurationError(f"node 'sensors': {exc}") from None
        self.sequence = 0
        self.add_input("truth/state", VehicleState)
        self.pub = self.publisher(Measurement, "sensors/measurement")
        self.start_timer()

    def compute(self, t_ns: int, inputs: dict) -> None:
        y = self.model.measure(truth_dict(inputs["truth/state"]))
        msg = Measurement()
        self.stamp(msg, t_ns)
        for k, v in y.items():
            setattr(msg, k, float(v))
        groups = set(self.model.config.measured)
        msg.has_airspeed = "airspeed" in groups
        msg.has_attitude = "attitude" in groups
        msg.has_rates = "rates" in groups
        msg.has_alpha_beta = "alpha_beta" in groups
        msg.has_altitude = "altitude" in groups
        msg.sequence = self.sequence
        self.sequence += 1
        self.pub.publish(msg)


def main(args=None) -> int:
    return run(SensorsNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
