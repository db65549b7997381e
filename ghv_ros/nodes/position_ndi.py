"""Position-level NDI node: α, β -> desired body rates p, q, r (sections 1.4, 2.5, 3.6, 3.7).

Stage ``position_ndi`` (rate ``graph.position_ndi_rate_hz``, the sample time T of the law). At
each instant t it reads the estimate, the reference (ANGLES_AERO: absolute α, β commands) and the
inlet status of t (latency semantics: components/schedule.py), steps
``PositionNdiComponent`` (law ``law``: tracking | smsc | bfsc, with the unstart recovery bounding
functions while the inlet is unstarted) and publishes ``control/body_rate_command`` and
``control/position_diagnostics`` stamped t. Every field of ``PositionNdiConfig`` is a parameter
(except period_s, from the graph rate, and throttle_default, the trim throttle).
"""

from __future__ import annotations

from ghv_msgs.msg import AdaptiveDiagnostics, BodyRateCommand, InletStatus, ReferenceCommand, StateEstimate

from ghv_ros.components.position_ndi import PositionNdiComponent, PositionNdiConfig
from ghv_ros.nodes.ndi_common import declare_assumed_model, diagnostics_msg, state_vector
from ghv_ros.nodes.runtime import run
from ghv_ros.nodes.stage import StageNode


class PositionNdiNode(StageNode):
    def __init__(self) -> None:
        super().__init__("position_ndi")
        trim, assumed = declare_assumed_model(self)
        self.config = self.declare_config(
            PositionNdiConfig, skip=("period_s", "throttle_default"),
            fixed={"period_s": self.period_ns * 1e-9, "throttle_default": float(trim.u[4])})
        self.component = PositionNdiComponent(self.config, assumed)
        self.add_input("estimate/state", StateEstimate)
        self.add_input("reference/command", ReferenceCommand)
        self.add_input("inlet/status", InletStatus)
        self.pub = self.publisher(BodyRateCommand, "control/body_rate_command")
        self.diag_pub = self.publisher(AdaptiveDiagnostics, "control/position_diagnostics")
        self.start_timer()

    def compute(self, t_ns: int, inputs: dict) -> None:
        ref: ReferenceCommand = inputs["reference/command"]
        if ref.command_type != ReferenceCommand.ANGLES_AERO:
            raise ValueError(f"position_ndi needs ANGLES_AERO reference commands, got type {ref.command_type}")
        x = state_vector(inputs["estimate/state"])
        out = self.component.step(t_ns * 1e-9, x, [ref.alpha, ref.beta], bool(inputs["inlet/status"].unstarted))
        msg = BodyRateCommand()
        self.stamp(msg, t_ns)
        msg.p, msg.q, msg.r = (float(v) for v in out.body_rate_cmd)
        self.pub.publish(msg)
        self.diag_pub.publish(diagnostics_msg(self.config.law, "position", out.diagnostics, t_ns, self.stamp))


def main(args=None) -> int:
    return run(PositionNdiNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
