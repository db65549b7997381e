# E9 (section 6.3): the 6 deg sideslip doublet that the β constraint must limit, with the
# observer-based BFSC law of chapter 6 on the estimated α̂, β̂ (box [−4, 13] x [−4, 4] deg,
# δ 0.5 deg, ρ = (2, 3); rate level of chapter 5 with Av,m = −10 I3, Kv = diag(5, 10, 5)) and
# the nonlinear observer (gains D.2), on the GHV 6-DOF truth plant (unstart model on).
# Doublet about trim: +6 deg on [1, 9) s, −6 deg on [9, 17) s (8 s halves, as the E2/E3 β
# doublets); noise σ(VT) = 3.16 ft/s, σ(p, q, r) = 0.1 deg/s; Table 5.1 (seed 1), ΔC̄m,δ by the
# 20 %-of-trim rule; γ 1e-4; the law uses the observer's x̂r.
# Two options of ours on the position level (not in the text, whose (6.8) is the minimum-norm
# command with φ free; with it this doublet is lost here): the E2/E3 β̇ limit of 2 deg/s and a
# roll-angle hold kφ = 1 1/s in the null space of Cp gp (control/observer_based_bfsc.py).
# In process: observer_loops.run_e9(estimator="observer", case="beta", amplitude_deg=6,
# e9_doublet_width_s=8, beta_rate_limit_dps=2, roll_hold_gain=1, tf_s=20).
/**:
  ros__parameters:
    observer_based.preset: e9
    observer_based.case: beta
    observer_based.amplitude_deg: 6.0
    observer_based.doublet_about: trim
    observer_based.doublet_width_s: 8.0
    observer_based.beta_rate_limit_dps: 2.0
    observer_based.roll_hold_gain: 1.0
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
    duration_s: 20.0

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
