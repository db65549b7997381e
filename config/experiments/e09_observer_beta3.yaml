# E9 (section 6.3): 3 deg beta doublet (tracking the unmeasured beta), the observer.
/**:
  ros__parameters:
    observer_based.preset: e9
    observer_based.case: beta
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
