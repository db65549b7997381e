"""Velocity-level NDI node: desired p, q, r -> the four surfaces, and the VT PID -> throttle.

Stage ``velocity_ndi`` (rate ``graph.velocity_ndi_rate_hz``). At each instant t it reads the
estimate and the body-rate command of t, steps ``VelocityNdiComponent`` (tracking law (1.9)-(1.15)
with Λ̂v adaptation, pseudo-inverse over the four surfaces, direction-preserving saturation; VT
held at the trim speed by the PID on throttle) and publishes ``control/surface_command`` and
``control/velocity_diagnostics`` stamped t. The plant holds that command from t (zero-order hold).
Every field of ``VelocityNdiConfig`` is a parameter except period_s (graph rate) and
vt_cmd_fps/throttle_trim (from the trim of the flight condition).

Chapter 7 (``law: sampled_data | continuous_zoh``, the stage rate is 1/T): the settings are the
``sampled_data.*`` parameters (``stages/sampled_data_velocity_ndi.SAMPLED_DATA_PARAMETERS``);
``sampled_data.vehicle: f16`` flies the F-16 (``f16.*`` trim, E10), ``ghv`` the GHV 6-DOF (the
assumed model is fitted at the trim of ``flight.*`` at start-up and perturbed with
``assumed.uncertainty_seed``, -1: none; E11). Both read the estimate and the body-rate command
(``reference/command``) of t = nT; E11 runs with the plant's ``delay_s: 0.0``,
``unstart_enabled: false``, ``actuators: direct`` (config/experiments/e11_*.yaml).

Chapters 4-6 (``law: observer_based``, E5/E7/E9): this node runs **both control levels** of the
observer-based law (``ObserverBasedNdiComponent``: E5 θ loop and q loop, E7 Φ loop and rate
loop, E9 BFSC on α̂, β̂ and rate loop) from the estimate and the measurement; the position level
of E9 needs the rate level's assumed-model terms and α̂, β̂ of the same instant, so the two are one
stage, and those runs launch no position_ndi node (``launcher.nodes`` of config/experiments/e05_*,
e07_*, e09_*).

Inputs are checked by the stage's input gate (``StageNode``): an invalid estimate or rate command
is rejected and counted; an instant whose sample was rejected or dropped is not computed and the
last command is published again (``lost_sample_policy: hold_output``, default; ``hold_input``
computes it with the last valid sample). The chapter-7 laws' p, q, r references are clipped to
``reference_limits.rate_dps``. Safe action while an input is
stale (``stale_timeout_s``): the last surface and throttle command is held (published again each
instant, so the plant keeps it) and the law is not stepped (adaptation and the VT PID frozen).

Run-time tuning (``nodes/tuning.py``, README "Run-time tuning"): with the tracking law,
``kv_diag``, ``ref_pole``, ``gamma_lambda`` and ``gamma_w_blocks`` may be changed through the
parameter services while the node runs; each change is validated as at start-up, queued, and
installed at the start of the node's next instant, which it logs
(``[velocity_ndi] tuned kv_diag = ... (was ...), effective from t = ... s``). Kv and the
reference-model pole act on that instant's surface command, the adaptation gains from the
instant after it. Every other parameter, and every parameter of the sampled-data and
observer-based laws, is refused: "not tunable in flight: restart the node with the new value".
"""

from __future__ import annotations

import math

import numpy as np
from ghv_msgs.msg import (AdaptiveDiagnostics, BodyRateCommand, Measurement, ReferenceCommand, StateEstimate,
                          SurfaceCommand)

from ghv_ros.runtime.input_gate import BODY_RATES, reference_checker
from ghv_ros.stages.velocity_law import VELOCITY_LAW
from ghv_ros.stages.velocity_ndi import VELOCITY_NDI_SKIPPED, VelocityNdiComponent, VelocityNdiConfig
from ghv_ros.models.ghv import state as sx
from ghv_ros.models.ghv.state import STATE_FIELDS
from ghv_ros.models.ghv.vehicle import SURFACE_NAMES
from ghv_ros.nodes.ndi_common import (declare_assumed_model, declare_command_limits, declare_observer_based_law,
                                      diagnostics_msg, state_vector)
from ghv_ros.nodes.executable import ConfigurationError, run
from ghv_ros.nodes.stage import StageNode
from ghv_ros.nodes.tuning import RuntimeTuning


class VelocityNdiNode(StageNode):
    def __init__(self) -> None:
        super().__init__("velocity_ndi")
        self.law = self.declare_spec(VELOCITY_LAW)
        self.declare_lost_sample_policy()
        self._held = None  # (surface names, deflections, throttle, law name, diagnostics) of the last instant
        if self.law == "observer_based":
            self._init_observer_based()
        elif self.law != "tracking":
            self._init_sampled_data()
        else:
            self._init_tracking()
        self.tuning = RuntimeTuning(self, self.component)  # after every declaration

    def _init_tracking(self) -> None:
        trim, assumed = declare_assumed_model(self)
        self.config = self.declare_config(
            VelocityNdiConfig, skip=VELOCITY_NDI_SKIPPED, tunable=VelocityNdiComponent.TUNABLE_GAINS,
            fixed={"period_s": self.period_ns * 1e-9, "vt_cmd_fps": float(trim.x[sx.VT]),
                   "throttle_trim": float(trim.u[4])})
        self.component = VelocityNdiComponent(self.config, assumed)
        self.add_input("estimate/state", StateEstimate)
        self.add_input("control/body_rate_command", BodyRateCommand)
        self.pub = self.publisher(SurfaceCommand, "control/surface_command")
        self.diag_pub = self.publisher(AdaptiveDiagnostics, "control/velocity_diagnostics")
        self.start_timer()

    def _init_sampled_data(self) -> None:
        """Chapter 7: the controller ``ghv sim`` builds of the same parameters
        (``stages/sampled_data_velocity_ndi.sampled_data_controller``) at T = the stage period:
        vehicle f16 (E10) at the plant's ``f16.*`` trim, or ghv (E11) with the assumed model
        fitted at the trim of ``flight.*`` at start-up and perturbed with
        ``assumed.uncertainty_seed`` (-1: none)."""
        from ghv_ros.stages.assumed_model import ASSUMED_MODEL_PARAMETERS
        from ghv_ros.stages.plant_parameters import FLIGHT_CONDITION, F16_TRIM_PARAMETERS
        from ghv_ros.stages.sampled_data_velocity_ndi import SAMPLED_DATA_PARAMETERS, sampled_data_controller

        values = {k.split(".", 1)[1]: v for k, v in self.declare_schema(SAMPLED_DATA_PARAMETERS).items()}
        self.vehicle = values["vehicle"]
        seed = -1
        if self.vehicle == "f16":
            flight = self.declare_schema(F16_TRIM_PARAMETERS)
        else:
            flight = self.declare_schema(FLIGHT_CONDITION)
            seed = self.declare_spec(ASSUMED_MODEL_PARAMETERS[0])
        try:
            # T = period_ns / 1e9 (correctly rounded), as ghv sim computes it
            self.component = sampled_data_controller(values, self.law, self.period_ns / 1e9, flight, seed)
        except ValueError as exc:
            raise ConfigurationError(f"node 'velocity_ndi' ({self.law}, vehicle {self.vehicle}): {exc}") from None
        if self.vehicle == "f16":
            from ghv_ros.stages.f16_plant import SURFACE_NAMES as F16_SURFACES

            self.surface_names = F16_SURFACES
        else:
            self.surface_names = SURFACE_NAMES
        self.add_input("estimate/state", StateEstimate)
        self.add_input("reference/command", ReferenceCommand, check=reference_checker(BODY_RATES),
                       clip_to=declare_command_limits(self))
        self.pub = self.publisher(SurfaceCommand, "control/surface_command")
        self.diag_pub = self.publisher(AdaptiveDiagnostics, "control/velocity_diagnostics")
        self.start_timer()

    def _init_observer_based(self) -> None:
        """Chapters 4-6: the whole observer-based law (E5: θ loop + q loop; E7: Φ loop + rate
        loop; E9: BFSC position level on α̂, β̂ + rate loop) in this node, as the in-process
        loop runs it (``observer_loops.simulate``): the position level of E9 needs the rate
        level's assumed-model terms and α̂, β̂ of the same instant, so the two are one component
        (``ObserverBasedNdiComponent``) and the position_ndi node is not part of these runs.
        The experiment's command profile is the component's (``observer_based.case``)."""
        self.params, self.component = declare_observer_based_law(self)
        from ghv_ros.stages.observer_based_law import LAW_RATES_PARAMETER

        self.law_rates = self.declare_spec(LAW_RATES_PARAMETER)
        self.six = self.component.config.experiment != "E5"
        self.add_input("estimate/state", StateEstimate)
        self.add_input("sensors/measurement", Measurement)
        self.pub = self.publisher(SurfaceCommand, "control/surface_command")
        self.diag_pub = self.publisher(AdaptiveDiagnostics, "control/velocity_diagnostics")
        self.start_timer()

    def _compute_observer_based(self, t_ns: int, inputs: dict) -> None:
        from ghv_ros.stages.observer_based_law import RATE_ESTIMATORS, law_rates_mode
        from ghv_ros.models.ghv.longitudinal import GhvLongitudinal
        from ghv_ros.nodes.ndi_common import measurement_dict

        est, y = inputs["estimate/state"], measurement_dict(inputs["sensors/measurement"])
        x_meas = np.array([y["airspeed"], y["phi"], y["theta"], y["psi"], math.nan, math.nan,
                           y["p"], y["q"], y["r"], 0.0, 0.0, y["altitude"]])
        has_rates = est.estimator in RATE_ESTIMATORS
        rates_hat = None
        if has_rates:
            rates_hat = np.array([est.p, est.q, est.r]) if self.six else float(est.q)
        mode = law_rates_mode(self.law_rates, est.estimator)
        if mode == "estimated" and rates_hat is not None:
            x_meas[sx.BODY_RATES] = rates_hat if self.six else (0.0, rates_hat, 0.0)
        # k·T as the in-process loop computes it (t_ns·1e-9 differs from it in the last bit)
        t = (t_ns // self.period_ns) * self.component.period_s
        if self.six:
            out = self.component.step(t, x_meas, float(est.alpha), float(est.beta), rates_hat)
        else:
            out = self.component.step(t, GhvLongitudinal.from_six_dof_state(x_meas), float(est.alpha), 0.0,
                                      rates_hat)
        d = dict(out.diagnostics)
        for key in ("nu", "nu1", "nu2"):
            d[key] = np.atleast_1d(np.asarray(d.get(key, np.zeros(3 if self.six else 1)), float))
        d["tracking_error"] = d.get("e_r", d.get("e_q"))
        self._held = (list(SURFACE_NAMES), [float(v) for v in out.surfaces_rad], float(out.throttle),
                      "observer_based", d)
        self._publish(t_ns)

    def _compute_sampled_data(self, t_ns: int, inputs: dict) -> None:
        from ghv_ros.stages.sampled_data_velocity_ndi import law_state

        est = inputs["estimate/state"]
        x = law_state(self.vehicle, {f: getattr(est, f) for f in STATE_FIELDS if f not in ("north", "east")})
        ref = inputs["reference/command"]
        out = self.component.step(t_ns * 1e-9, x, [ref.p, ref.q, ref.r])
        d = dict(out.diagnostics)
        d["tracking_error"] = d.get("e_rad_s")
        d["nu"] = d.get("v", d.get("nu"))
        d["weight_column_norms"] = d.get("theta_norm", d.get("w_col_norm"))
        self._held = (list(self.surface_names), [float(v) for v in out.surfaces_rad], float(out.throttle),
                      self.law, d)
        self._publish(t_ns)

    stale_action = "holding the last surface command, adaptation frozen"

    def compute(self, t_ns: int, inputs: dict) -> None:
        if self.law == "observer_based":
            self._compute_observer_based(t_ns, inputs)
            return
        if self.law != "tracking":
            self._compute_sampled_data(t_ns, inputs)
            return
        x = state_vector(inputs["estimate/state"])
        rates = inputs["control/body_rate_command"]
        out = self.component.step(t_ns * 1e-9, x, [rates.p, rates.q, rates.r])
        self._held = (list(SURFACE_NAMES), [float(v) for v in out.surfaces_rad], float(out.throttle),
                      "tracking", out.diagnostics)
        self._publish(t_ns)

    def compute_stale(self, t_ns: int, inputs: dict, stale) -> None:
        if self._held is not None:
            self._publish(t_ns)  # the last command again; the law is not stepped

    def _publish(self, t_ns: int) -> None:
        names, deflection, throttle, law, diagnostics = self._held
        msg = SurfaceCommand()
        self.stamp(msg, t_ns)
        msg.names = names
        msg.deflection = deflection
        msg.throttle = throttle
        self.pub.publish(msg)
        self.diag_pub.publish(diagnostics_msg(law, "velocity", diagnostics, t_ns, self.stamp, self.input_health()))


def main(args=None) -> int:
    return run(VelocityNdiNode, args)


if __name__ == "__main__":
    raise SystemExit(main())
