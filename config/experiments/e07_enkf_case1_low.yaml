# E7 case 1 (section 5.6): the 6-DOF observer-based NDI law of chapter 5 with the EnKF
# (4.133)-(4.137), N = 100, Qf (5.145), Rf of VT and the rates the sensors' σ², on the GHV 6-DOF truth plant (unstart model on).
# φ ramp 15 deg over 3 s from t = 1 s, hold 10 s, back; then θ ramp 5 deg over 3 s from 19 s,
# hold 10 s, back; low noise σ(VT) = 7.07 ft/s, σ(p, q, r) = 0.1 deg/s; assumed model
# perturbed per Table 5.1 (seed 1), ΔC̄m,δ by the 20 %-of-trim rule; γ of Kr1 1e-4; the law
# uses the EnKF's rates (law_rates "auto"; at low noise ≈ the measured ones). The same run in
# process (its plant is the fused 6-DOF kernel, plant_loop.FusedGhvPlant):
# observer_loops.run_e7(estimator="enkf", noise="low", tf_s=40).
/**:
  ros__parameters:
    observer_based.preset: e7
    observer_based.case: case1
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
    duration_s: 40.0

sensors:
  ros__parameters:
    measured: [airspeed, attitude, rates, altitude]
    std_airspeed_fps: 7.07
    std_rates_dps: 0.1
    seed: 7

estimator:
  ros__parameters:
    estimator: enkf
    model: six_dof
    sigma_vt_fps: 7.07
    sigma_rate_dps: 0.1
    noise_case: low
    enkf_members: 100
    enkf_seed: 3

velocity_ndi:
  ros__parameters:
    law: observer_based
