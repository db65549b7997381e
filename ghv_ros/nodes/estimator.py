"""Estimator node: state estimate for the controllers.

``estimator: truth`` — the truth pass-through (E1-E4, and the perfect-information baseline of
E5/E7/E9): at each instant it republishes the latest truth sample as a StateEstimate.

``estimator: observer | enkf`` (with ``model: longitudinal | six_dof``) — the estimators of the
observer-based experiments E5, E7, E9 (``stages/estimator.py``, the same component the
in-process loops ``sim/observer_loops.py`` run): the nonlinear observer of section 4.4 / 5.4 or
the EnKF of (4.133)-(4.137), built on the law's assumed model and bounds (the
``observer_based.*`` parameters, shared with the velocity node). At t_k it uses:

* ``sensors/measurement`` of t_k;
* ``control/surface_command`` of t_{k−1} (a lagged input, ``InputSpec.lag_samples`` = 1) and
  ``control/velocity_diagnostics`` of t_{k−1} (the law's ν, ν1, ν2 fields ``adaptive_term*``):
  the samples that exist at t_k. From them the component's ``AppliedInputHistory`` gives the
  surface command applied over [t_{k−1}, t_k) (the law's command of sample k − 1 − n_d, n_d =
  ``input_delay_samples``), the throttle of k − 1 and ν of k − 1 − n_d. In lockstep the node
  waits for those samples; before the first one (k = 0) the trim input and ν = 0 are used.

It publishes ``estimate/state`` with x̂ (α̂, β̂, the estimator's VT, Φ, rates); the EnKF adds
the ensemble 1-σ of its filter states (``state_names``, ``std_dev``, ``ensemble_size``).

An invalid input sample (NaN, inf, out of the physical bounds of ``runtime/input_gate.py``)
is rejected and counted (``rejected_inputs`` of every estimate, and the end-of-run line); the
instant is estimated from the last valid sample. While an input is stale (``stale_timeout_s``)
the estimator publishes nothing in realtime, so its consumers see the staleness.
"""

from __future__ import annotations

import math

import numpy as np
from ghv_msgs.msg import AdaptiveDiagnostics, Measurement, StateEstimate, SurfaceCommand, VehicleState

from ghv_ros.stages.estimator import (ESTIMATOR_CONFIG_SKIP, ESTIMATOR_KIND, ESTIMATOR_MODEL, EstimatorComponent,
                                      EstimatorConfig, NU_CHOICES)
from ghv_ros.nodes.ndi_common import declare_observer_based_law, measurement_dict
from ghv_ros.nodes.executable import ConfigurationError, run
from ghv_ros.nodes.stage import StageNode

FIELDS = ("airspeed", "alpha", "beta", "phi", "theta", "psi", "p", "q", "r", "altitude")
#: StateEstimate field -> Ghv6Dof index
INDEX = {"airspeed": 0, "phi": 1, "theta": 2, "psi": 3, "beta": 4, "alpha": 5, "p": 6, "q": 7, "r": 8,
         "altitude": 11}


class EstimatorNode(StageNode):
    def __init__(self) -> None:
        super().__init__("estimator")
        self.kind = self.declare_spec(ESTIMATOR_KIND)
        self.pub = self.publisher(StateEstimate, "estimate/state")
        if self.kind == "truth":
            self.add_input("truth/state", VehicleState)
            self.start_timer()
            return
        model = self.declare_spec(ESTIMATOR_MODEL)
        params, law = declare_observer_based_law(self, self.kind)
        self.config = self.declare_config(
            EstimatorConfig, skip=ESTIMATOR_CONFIG_SKIP,
            fixed={"estimator": self.kind, "model": model, "experiment": params.experiment})
        if self.config.use_nu not in NU_CHOICES:  # pragma: no cover - the dataclass checks it
            raise ConfigurationError(f"use_nu must be one of {NU_CHOICES}")
        try:
            self.component = EstimatorComponent(self.config, law, law.trim.x)
        except ValueError as exc:
            raise ConfigurationError(f"node 'estimator': {exc}") from None
        self.law_period_s = law.period_s
        self.history = self.component.history(law.trim.u[:4], float(law.trim.u[4]))
        self.add_input("sensors/measurement", Measurement)
        self.add_input("control/surface_command", SurfaceCommand, lag_samples=1)
        self.add_input("control/velocity_diagnostics", AdaptiveDiagnostics, lag_samples=1)
        # Not used by the estimate (never waited for): subscribed because the plant starts t = 0
        # once every launched node of graph.TRUTH_SUBSCRIBERS has subscribed to truth/state.
        self.add_input("truth/state", VehicleState, required=False)
        self.start_timer()

    def compute(self, t_ns: int, inputs: dict) -> None:
        if self.kind == "truth":
            self._publish_truth(t_ns, inputs["truth/state"])
            return
        cmd, diag = inputs["control/surface_command"], inputs["control/velocity_diagnostics"]
        if cmd is not None and diag is not None:  # the law's output of sample k − 1
            nu = diag.adaptive_term1 if self.config.use_nu == "nu1" else diag.adaptive_term
            n_w = 3 if self.component.six else 1
            nu = np.array(nu, float) if len(nu) == n_w else np.zeros(n_w)
            nu2 = np.array(diag.adaptive_term2, float) if len(diag.adaptive_term2) == n_w else np.zeros(n_w)
            self.history.push(list(cmd.deflection), float(cmd.throttle), nu, nu2)
        y = measurement_dict(inputs["sensors/measurement"])
        surf, thr, nu_a, nu2_a = self.history.applied()
        try:
            # k·T as the in-process loop computes it (t_ns·1e-9 differs from it in the last bit)
            t = (t_ns // self.period_ns) * self.law_period_s
            out = self.component.step(t, y, surf, thr, nu_a, nu2_a)
        except (ValueError, ArithmeticError, np.linalg.LinAlgError) as exc:
            raise FloatingPointError(f"estimator failed at t = {t_ns * 1e-9:.3f} s: {exc}") from None
        est = StateEstimate()
        self.stamp(est, t_ns)
        est.estimator = self.kind
        for f, i in INDEX.items():
            setattr(est, f, float(out.x_hat[i]))
        if not math.isfinite(est.altitude):
            est.altitude = y["altitude"]
        if out.covariance is not None:
            est.state_names = list(self.component.state_names)
            est.std_dev = [float(v) for v in np.sqrt(np.diag(out.covariance))]
            est.ensemble_size = int(self.config.enkf_members)
        est.gain_hurwitz = True
        est.rejected_inputs = self.gate.totals()["rejected"]
        self.pub.publish(est)

    def _publish_truth(self, t_ns: int, m) -> None:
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
