# E5 (section 4.6): theta sinusoid of 8.5 deg amplitude, high noise, the observer; as e05_observer_ramp_high.yaml
# with observer_based.case sinusoid.
/**:
  ros__parameters:
    observer_based.preset: e5
    observer_based.case: sinusoid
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
    std_airspeed_fps: 10.0
    std_rates_dps: 0.5
    seed: 7

estimator:
  ros__parameters:
    estimator: observer
    model: longitudinal
    sigma_vt_fps: 10.0
    sigma_rate_dps: 0.5

velocity_ndi:
  ros__parameters:
    law: observer_based
