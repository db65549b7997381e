"""Closed loops shared by the observer-based NDI tests (E5, E7, E9); not a test module.

Truth plants: ``GhvLongitudinal`` with the dissertation's actuators (ζ 0.7, 25 Hz, ±30 deg,
100 deg/s) and 0.01 s input delay for chapter 4; the fused 6-DOF plant (same actuators and
delay, RK4 at 1 ms) for chapters 5-6. The controller runs every 10 ms.

Estimator stand-in (the observers and EnKF are another module's job):
α̂ = α + 0.5 deg·exp(−t/1 s) + n_α, β̂ = β + 0.1 deg·exp(−t/1 s) + n_β — the initial errors
of E5/E7 decaying as an observer's would — with n_α, n_β white noise (σ = 0.05 / 0.02 deg)
drawn like the sensor noise below.

Sensor noise on VT and the body rates: white, σ = 7.07 ft/s, 0.1 deg/s (E5/E7 low noise) or
3.16 ft/s, 0.1 deg/s (E9), one draw per controller sample (NOISE_HOLD = 1; a larger value
holds each draw for that many samples, a band-limited noise).
"""

from __future__ import annotations

import math

import numpy as np

from ghv_ros.models.actuators import SecondOrderActuators
from ghv_ros.models.delay import InputDelay
from ghv_ros.models.ghv.longitudinal import GhvLongitudinal
from ghv_ros.models.ghv.plant_loop import FusedGhvPlant
from ghv_ros.models.integrators import rk4_step

DEG = math.pi / 180.0
PLANT_DT = 1e-3
NOISE_HOLD = 1
EST_SIGMA = np.array([0.05, 0.02]) * DEG


def estimates(noise, t, alpha, beta):
    """Stand-in estimator output (α̂, β̂), rad: decaying initial error + ``noise`` (2,)."""
    decay = math.exp(-t / 1.0)
    return alpha + 0.5 * DEG * decay + noise[0], beta + 0.1 * DEG * decay + noise[1]


def run_longitudinal(comp, tf, sigma=(7.07, 0.1 * DEG), seed=0):
    """E5 loop; rows [t, θcmd, θ, α, Kq1, a(t), surfaces (4)] at the controller samples."""
    tr = comp.trim
    plant = GhvLongitudinal()
    x = GhvLongitudinal.from_six_dof_state(tr.x)
    act = SecondOrderActuators(n=4, initial_position_rad=tr.u[:4])
    delay = InputDelay(0.01, PLANT_DT, initial=tr.u[:4])
    rng = np.random.default_rng(100 + seed)
    n_sub = int(round(comp.period_s / PLANT_DT))
    log = []
    for k in range(int(round(tf / comp.period_s))):
        t = k * comp.period_s
        if k % NOISE_HOLD == 0:
            noise = rng.normal(0.0, 1.0, 2) * np.asarray(sigma)
            est_noise = rng.normal(0.0, 1.0, 2) * EST_SIGMA
        meas = x.copy()
        meas[0] += noise[0]
        meas[3] += noise[1]
        a_hat, _ = estimates(est_noise, t, x[2], 0.0)
        out = comp.step(t, meas, a_hat)
        theta_cmd = comp.command(t)[0]
        for j in range(n_sub):
            cmd = delay.push(out.surfaces_rad)
            x = rk4_step(plant.derivatives, t + j * PLANT_DT, x,
                         np.r_[act.position, out.throttle], PLANT_DT)
            act.step(cmd, PLANT_DT)
        log.append([t, theta_cmd, x[1], x[2], out.diagnostics["k_q1"],
                    out.diagnostics["alpha_bound"], *out.surfaces_rad])
    return np.array(log)


def run_six_dof(comp, tf, sigma, record, seed=0, log=None):
    """E7/E9 loop; ``record(t, x, out)`` gives one row per controller sample (x after it)."""
    tr = comp.trim
    plant = FusedGhvPlant(tr.x, tr.u[:4], tr.u[4], PLANT_DT)
    rng = np.random.default_rng(200 + seed)
    n_sub = int(round(comp.period_s / PLANT_DT))
    x = plant.x.copy()
    log = [] if log is None else log
    for k in range(int(round(tf / comp.period_s))):
        t = k * comp.period_s
        if k % NOISE_HOLD == 0:
            noise = rng.normal(0.0, 1.0, 4) * np.r_[sigma[0], sigma[1], sigma[1], sigma[1]]
            est_noise = rng.normal(0.0, 1.0, 2) * EST_SIGMA
        meas = x.copy()
        meas[0] += noise[0]
        meas[6:9] += noise[1:]
        a_hat, b_hat = estimates(est_noise, t, x[5], x[4])
        out = comp.step(t, meas, a_hat, b_hat)
        plant.set_command(out.surfaces_rad, out.throttle)
        x = plant.advance(n_sub)
        log.append(record(t, x, out))
    return np.array(log)
