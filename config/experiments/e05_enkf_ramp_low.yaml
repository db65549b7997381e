# E5 (section 4.6): the longitudinal observer-based NDI law of chapter 4 with the EnKF
# (4.133)-(4.137), N = 100, Qf of (5.145) ('consistent' variant, enkf.experiment_noise), Rf of VT
# and q the sensors' σ², on the GHV longitudinal truth plant (4.1)-(4.14).
# θ ramp +8.5 deg over 8 s from t = 1 s, hold 20 s, ramp back (the text gives no ramp time);
# low noise σ(VT, q) = (7.07 ft/s, 0.1 deg/s); assumed model perturbed per Table 4.1 (seed 1),
# ΔC̄m,δ by the 20 %-of-trim rule; γ of Kq1 1e-4; the law uses the EnKF's q̂
# (observer_loops.LoopParams: law_rates "auto"; at low noise ≈ the measured q). The same run in process:
# observer_loops.run_e5(estimator="enkf", noise="low", tf_s=40) (sensor seed 7).
/**:
  ros__parameters:
    observer_based.preset: e5
    observer_based.case: ramp
    observer_based.model_seed: 1
    observer_based.gamma_tv: 0.0001
    observer_based.cm_delta_bar_rule: 20_percent_of_trim

launcher:
  ros__parameters:
    nodes: [plant, sensors, estimator, velocity_ndi]

plant:
  ros__parameters:
    vehicle: ghv_longitudinal
    unstart_enabled: false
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
    model: longitudinal
    sigma_vt_fps: 7.07
    sigma_rate_dps: 0.1
    noise_case: low
    enkf_members: 100
    enkf_seed: 3

velocity_ndi:
  ros__parameters:
    law: observer_based
