"""Inlet unstart monitor node: the hysteresis of section 3.7.1 on the truth state.

Stage ``unstart_monitor``: at each instant it updates the hysteresis with the latest truth sample and
publishes ``inlet/status``: started/unstarted, the levels of
(alpha, beta) with respect to the outer (unstart) and inner (restart) ellipses (< 1 inside),
event counts and times. Ellipse sizes scale linearly with Mach (values at Mach 6 in parameters).
"""

from __future__ import annotations

import math

from ghv_msgs.msg import InletStatus, VehicleState

from ghv_ros.nodes.executable import ConfigurationError, run
from ghv_ros.nodes.stage import StageNode
from ghv_ros.stages.unstart_monitor import UNSTART_MONITOR_PARAMETERS, inlet_model


class UnstartMonitorNode(StageNode):
    def __init__(self) -> None:
        super().__init__("unstart_monitor")
        values = self.declare_schema(UNSTART_MONITOR_PARAMETERS)
        try:
            self.model = inlet_model(values)
        except ValueError as exc:
            raise ConfigurationError(f"node 'unstart_monitor': {exc}") from None
        self.status = InletStatus()
        self.status.last_unstart_time = math.nan
        self.status.last_restart_time = math.nan
        self.add_input("truth/state", VehicleState)
        self.pub = self.publisher(InletStatus, "inlet/status")
        self.start_timer()

    def compute(self, t_ns: int, inputs: dict) -> None:
        m = inputs["truth/state"]
        was = self.model.unstarted
        now = self.model.update(m.mach, m.alpha, m.beta)
        s = self.status
        t = t_ns * 1e-9
        if now and not was:
            s.unstart_count += 1
            s.last_unstart_time = t
        elif was and not now:
            s.restart_count += 1
            s.last_restart_time = t
        self.stamp(s, t_ns)
        s.unstarted = now
        s.mach = m.mach
        s.outer_level = self.model.ellipse_value(m.mach, m.alpha, m.beta)
        s.inner_level = self.model.ellipse_value(m.mach, m.alpha, m.beta, inner=True)
        self.pub.publish(s)


def main(args=None) -> int:
    return run(UnstartMonitorNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
