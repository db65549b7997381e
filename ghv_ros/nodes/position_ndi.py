"""Position-level NDI node: α, β -> desired body rates p, q, r (sections 1.4, 2.5, 3.6, 3.7).

Stage ``position_ndi`` (rate ``graph.position_ndi_rate_hz``, the sample time T of the law). At
each instant t it reads the estimate, the reference (ANGLES_AERO: absolute α, β commands) and the
inlet status of t (latency semantics: runtime/schedule.py), steps
``PositionNdiComponent`` (law ``law``: tracking | smsc | bfsc, with the unstart recovery bounding
functions while the inlet is unstarted) and publishes ``control/body_rate_command`` and
``control/position_diagnostics`` stamped t. Every field of ``PositionNdiConfig`` is a parameter
(except period_s, from the graph rate, and throttle_default, the trim throttle).

Inputs are checked by the stage's input gate (``StageNode``): an invalid estimate, reference or
inlet status is rejected and counted; an instant whose sample was rejected or dropped is not
computed and the last command is published again (``lost_sample_policy: hold_output``, default;
``hold_input`` computes it with the last valid sample). α, β commands beyond ``reference_limits.alpha_deg`` / ``reference_limits.beta_deg`` are clipped to
them (``ndi_common.declare_command_limits``). While an input is stale (``stale_timeout_s``) the
node holds its last body-rate command and does not step the law (adaptation frozen); the
diagnostics say ``stale`` and which inputs.

Run-time tuning (``nodes/tuning.py``, README "Run-time tuning"): ``k_diag`` and ``gamma_w``
(and ``k2_diag`` with SMSC) may be changed through the parameter services while the node runs;
each change is validated as at start-up, queued, and installed at the start of the node's next
instant, which it logs (``[position_ndi] tuned k_diag = ... (was ...), effective from t = ...
s``). k_diag/k2_diag act on that instant's body-rate command (and so on the surface command of
the same instant), gamma_w from the instant after it. Every other parameter is refused: "not
tunable in flight: restart the node with the new value".
"""

from __future__ import annotations

from ghv_msgs.msg import AdaptiveDiagnostics, BodyRateCommand, InletStatus, ReferenceCommand, StateEstimate

from ghv_ros.runtime.input_gate import ANGLES_AERO, reference_checker
from ghv_ros.stages.position_ndi import (POSITION_NDI_SKIPPED, POSITION_NDI_TUNABLE, PositionNdiComponent,
                                       PositionNdiConfig)
from ghv_ros.nodes.ndi_common import declare_assumed_model, declare_command_limits, diagnostics_msg, state_vector
from ghv_ros.nodes.executable import run
from ghv_ros.nodes.stage import StageNode
from ghv_ros.nodes.tuning import RuntimeTuning


class PositionNdiNode(StageNode):
    def __init__(self) -> None:
        super().__init__("position_ndi")
        trim, assumed = declare_assumed_model(self)
        self.config = self.declare_config(
            PositionNdiConfig, skip=POSITION_NDI_SKIPPED, tunable=POSITION_NDI_TUNABLE,
            fixed={"period_s": self.period_ns * 1e-9, "throttle_default": float(trim.u[4])})
        self.component = PositionNdiComponent(self.config, assumed)
        self.declare_lost_sample_policy()
        limits = declare_command_limits(self)
        self.add_input("estimate/state", StateEstimate)
        self.add_input("reference/command", ReferenceCommand, check=reference_checker(ANGLES_AERO), clip_to=limits)
        self.add_input("inlet/status", InletStatus)
        self.pub = self.publisher(BodyRateCommand, "control/body_rate_command")
        self.diag_pub = self.publisher(AdaptiveDiagnostics, "control/position_diagnostics")
        self._held = None  # (p, q, r, diagnostics) of the last computed instant
        self.start_timer()
        self.tuning = RuntimeTuning(self, self.component)  # after every declaration

    stale_action = "holding the last body-rate command, adaptation frozen"

    def compute(self, t_ns: int, inputs: dict) -> None:
        ref: ReferenceCommand = inputs["reference/command"]
        x = state_vector(inputs["estimate/state"])
        out = self.component.step(t_ns * 1e-9, x, [ref.alpha, ref.beta], bool(inputs["inlet/status"].unstarted))
        self._held = (*(float(v) for v in out.body_rate_cmd), out.diagnostics)
        self._publish(t_ns)

    def compute_stale(self, t_ns: int, inputs: dict, stale) -> None:
        if self._held is not None:
            self._publish(t_ns)  # the last command again; the law is not stepped

    def _publish(self, t_ns: int) -> None:
        msg = BodyRateCommand()
        self.stamp(msg, t_ns)
        msg.p, msg.q, msg.r, diagnostics = self._held
        self.pub.publish(msg)
        self.diag_pub.publish(diagnostics_msg(self.config.law, "position", diagnostics, t_ns, self.stamp,
                                              self.input_health()))


def main(args=None) -> int:
    return run(PositionNdiNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
