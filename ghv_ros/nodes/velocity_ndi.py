"""Velocity-level NDI node: desired p, q, r -> the four surfaces, and the VT PID -> throttle.

Stage ``velocity_ndi`` (rate ``graph.velocity_ndi_rate_hz``). At each instant t it reads the
estimate and the body-rate command of t, steps ``VelocityNdiComponent`` (tracking law (1.9)-(1.15)
with Λ̂v adaptation, pseudo-inverse over the four surfaces, direction-preserving saturation; VT
held at the trim speed by the PID on throttle) and publishes ``control/surface_command`` and
``control/velocity_diagnostics`` stamped t. The plant holds that command from t (zero-order hold).
Every field of ``VelocityNdiConfig`` is a parameter except period_s (graph rate) and
vt_cmd_fps/throttle_trim (from the trim of the flight condition).
"""

from __future__ import annotations

from ghv_msgs.msg import AdaptiveDiagnostics, BodyRateCommand, StateEstimate, SurfaceCommand

from ghv_ros.components.plant import SURFACE_NAMES
from ghv_ros.components.velocity_ndi import VelocityNdiComponent, VelocityNdiConfig
from ghv_ros.nodes.ndi_common import declare_assumed_model, diagnostics_msg, state_vector
from ghv_ros.nodes.runtime import run
from ghv_ros.nodes.stage import StageNode


class VelocityNdiNode(StageNode):
    def __init__(self) -> None:
        super().__init__("velocity_ndi")
        trim, assumed = declare_assumed_model(self)
        self.config = self.declare_config(
            VelocityNdiConfig, skip=("period_s", "vt_cmd_fps", "throttle_trim"),
            fixed={"period_s": self.period_ns * 1e-9, "vt_cmd_fps": float(trim.x[0]),
                   "throttle_trim": float(trim.u[4])})
        self.component = VelocityNdiComponent(self.config, assumed)
        self.add_input("estimate/state", StateEstimate)
        self.add_input("control/body_rate_command", BodyRateCommand)
        self.pub = self.publisher(SurfaceCommand, "control/surface_command")
        self.diag_pub = self.publisher(AdaptiveDiagnostics, "control/velocity_diagnostics")
        self.start_timer()

    def compute(self, t_ns: int, inputs: dict) -> None:
        x = state_vector(inputs["estimate/state"])
        rates = inputs["control/body_rate_command"]
        out = self.component.step(t_ns * 1e-9, x, [rates.p, rates.q, rates.r])
        msg = SurfaceCommand()
        self.stamp(msg, t_ns)
        msg.names = list(SURFACE_NAMES)
        msg.deflection = [float(v) for v in out.surfaces_rad]
        msg.throttle = float(out.throttle)
        self.pub.publish(msg)
        self.diag_pub.publish(diagnostics_msg("tracking", "velocity", out.diagnostics, t_ns, self.stamp))


def main(args=None) -> int:
    return run(VelocityNdiNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
