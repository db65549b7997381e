"""Sensors node: samples the truth state at its instants and publishes noisy measurements.

Stage ``sensors`` (rate ``graph.sensors_rate_hz``): at instant t it measures the plant's latest
truth sample at or before t with the seeded sensor model (``ghv_ros.models.sensors``) and stamps
the measurement t.

Parameters: ``stages/sensors.py`` ``SENSORS_PARAMETERS`` (measured groups, 1-sigma noise per
channel group, seed).
"""

from __future__ import annotations

from ghv_msgs.msg import Measurement, VehicleState

from ghv_ros.nodes.convert import truth_dict
from ghv_ros.nodes.executable import ConfigurationError, run
from ghv_ros.nodes.stage import StageNode
from ghv_ros.stages.sensors import SENSORS_PARAMETERS, sensor_model


class SensorsNode(StageNode):
    def __init__(self) -> None:
        super().__init__("sensors")
        values = self.declare_schema(SENSORS_PARAMETERS)
        try:
            self.model = sensor_model(values)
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
