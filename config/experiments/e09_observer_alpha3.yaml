# E9 (section 6.3): the observer-based BFSC law of chapter 6 (position level: BFSC (3.57) on the
# estimated α̂, β̂, box [−4, 13] x [−4, 4] deg, ρ = (2, 3); rate level of chapter 5 with
# Av,m = −10 I3, Kv = diag(5, 10, 5)) with the nonlinear observer (gains D.2), on the GHV 6-DOF
# truth plant (unstart model on). 3 deg α doublet about trim, +A on [1, 5) s, −A on [5, 9) s;
# noise σ(VT) = 3.16 ft/s, σ(p, q, r) = 0.1 deg/s; assumed model perturbed per Table 5.1
# (seed 1), ΔC̄m,δ by the 20 %-of-trim rule; γ 1e-4; the law uses the observer's x̂r. The
# position and rate levels are one component (ObserverBasedNdiComponent), run by velocity_ndi,
# as in process: observer_loops.run_e9(estimator="observer", case="alpha", tf_s=12).
/**:
  ros__parameters:
    observer_based.preset: e9
    observer_based.case: alpha
    observer_based.amplitude_deg: 3.0
    observer_based.doublet_about: trim
    observer_based.model_seed: 1
    observer_based.gamma_tv: 0.0001
    observer_based.cm_delta_bar_rule: 20_percent_of_trim

launcher:
  ros__parameters:
    nodes: [plant, sensors, estimator, velocity_ndi]

plant:
  ros__parameters:
    vehicle: ghv6dof
    unstart_enabled: true
    duration_s: 12.0

sensors:
  ros__parameters:
    measured: [airspeed, attitude, rates, altitude]
    std_airspeed_fps: 3.16
    std_rates_dps: 0.1
    seed: 7

estimator:
  ros__parameters:
    estimator: observer
    model: six_dof
    sigma_vt_fps: 3.16
    sigma_rate_dps: 0.1

velocity_ndi:
  ros__parameters:
    law: observer_based
