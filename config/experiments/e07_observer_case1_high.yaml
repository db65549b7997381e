# E7 (section 5.6) case 1 (15 deg roll, then 5 deg pitch), high noise (VT 10 ft/s, p q r 0.5 deg/s), the observer.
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
    std_airspeed_fps: 10.0
    std_rates_dps: 0.5
    seed: 7

estimator:
  ros__parameters:
    estimator: observer
    model: six_dof
    sigma_vt_fps: 10.0
    sigma_rate_dps: 0.5

velocity_ndi:
  ros__parameters:
    law: observer_based
