"""Estimator node: state estimate for the controllers.

Implemented so far: ``estimator: truth`` — the truth pass-through of the full-state-feedback
experiments (E1-E4): at each instant it republishes the latest truth sample as a StateEstimate.
The nonlinear observer and the EnKF (chapters 4-5) come with the estimation issue; selecting them
now stops the node with a configuration error rather than silently passing truth through.

An invalid truth sample (NaN, inf, out of the physical bounds of ``components/input_guard.py``)
is rejected and counted (``rejected_inputs`` of every estimate, and the end-of-run line); the
instant is estimated from the last valid sample. While truth/state is stale
(``stale_timeout_s``) the estimator publishes nothing, so its consumers see the staleness.
"""

from __future__ import annotations

from ghv_msgs.msg import StateEstimate, VehicleState

from ghv_ros.nodes.runtime import ConfigurationError, run
from ghv_ros.nodes.stage import StageNode

FIELDS = ("airspeed", "alpha", "beta", "phi", "theta", "psi", "p", "q", "r", "altitude")


class EstimatorNode(StageNode):
    def __init__(self) -> None:
        super().__init__("estimator")
        kind = self.declare_choice("estimator", "truth", "estimator", ("truth", "observer", "enkf"))
        if kind != "truth":
            raise ConfigurationError(
                f"parameter 'estimator' of node 'estimator' = {kind!r} is not implemented yet; allowed now: ['truth']")
        self.add_input("truth/state", VehicleState)
        self.pub = self.publisher(StateEstimate, "estimate/state")
        self.start_timer()

    def compute(self, t_ns: int, inputs: dict) -> None:
        m = inputs["truth/state"]
        est = StateEstimate()
        self.stamp(est, t_ns)
        est.estimator = "truth"
        for f in FIELDS:
            setattr(est, f, getattr(m, f))
        est.gain_hurwitz = True
        est.rejected_inputs = self.gate.totals()["rejected"]
        self.pub.publish(est)


def main(args=None) -> int:
    return run(EstimatorNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
