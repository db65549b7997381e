"""VT-hold PID on throttle (section 1.4): discrete law, anti-windup, limits, closed loop."""

import math

import numpy as np
import pytest
from scipy.linalg import solve_continuous_are

from ghv_ros.models.ghv.six_dof import Ghv6Dof
from ghv_ros.models.ghv.trim import linearize, trim_level
from ghv_ros.models.ghv.vt_pid import GHV_VT_PID_GAINS, VtPid, ghv_vt_pid, pi_gains


def test_parameter_validation_names_the_parameter():
    with pytest.raises(ValueError, match="kp"):
        VtPid(-1.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="sample_time_s"):
        VtPid(1.0, 0.0, 0.0, sample_time_s=0.0)
    with pytest.raises(ValueError, match="throttle_max"):
        VtPid(1.0, 0.0, 0.0, throttle_min=0.5, throttle_max=0.4)
    with pytest.raises(ValueError, match="throttle_trim"):
        VtPid(1.0, 0.0, 0.0, throttle_trim=1.5)


def test_discrete_pi_arithmetic():
    pid = VtPid(kp=0.1, ki=0.5, kd=0.0, sample_time_s=0.1, throttle_trim=0.3)
    # Sample 1: P only (I starts at 0); then I grows by Ki·Ts·e each sample.
    assert pid.step(101.0, 100.0) == pytest.approx(0.3 + 0.1)
    assert pid.step(101.0, 100.0) == pytest.approx(0.3 + 0.1 + 0.05)
    assert pid.step(101.0, 100.0) == pytest.approx(0.3 + 0.1 + 0.10)
    assert pid.integral == pytest.approx(0.15)


def test_derivative_on_measurement_filtered():
    pid = VtPid(kp=0.0, ki=0.0, kd=0.2, sample_time_s=0.1, throttle_trim=0.5,
                derivative_filter_s=0.0)
    pid.step(100.0, 100.0)
    # VT rises 1 ft/s in one sample: D = −Kd·ΔVT/Ts = −2 → saturates at the lower limit.
    assert pid.step(100.0, 101.0) == 0.0
    pid2 = VtPid(kp=0.0, ki=0.0, kd=0.02, sample_time_s=0.1, throttle_trim=0.5,
                 derivative_filter_s=0.1)
    pid2.step(100.0, 100.0)
    # Filtered: D = (τ·0 − Kd·1)/(τ + Ts) = −0.1; a command step gives no kick.
    assert pid2.step(100.0, 101.0) == pytest.approx(0.4)
    pid2.reset()
    pid2.step(100.0, 100.0)
    assert pid2.step(200.0, 100.0) == pytest.approx(0.5)


def test_limits_and_anti_windup():
    pid = VtPid(kp=0.01, ki=0.01, kd=0.0, sample_time_s=0.01, throttle_trim=0.4)
    for _ in range(10_000):  # 100 s of a 100 ft/s deficit
        out = pid.step(100.0, 0.0)
    assert out == 1.0
    # Conditional integration: saturated from the first sample with the error pushing
    # outward, so the integral never moved (unclamped it would be Ki·100 s·100 ft/s = 100).
    assert pid.integral == 0.0
    # Once VT overshoots, the throttle leaves the limit at the first sample.
    assert pid.step(100.0, 101.0) == pytest.approx(0.4 - 0.01)
    # A small persistent deficit: the integral runs until the output reaches the limit
    # (0.4 + 0.01·1 + I = 1) and then stops, instead of winding up further.
    for _ in range(100_000):
        out = pid.step(100.0, 99.0)
    assert out == 1.0
    assert pid.integral == pytest.approx(0.59, abs=2e-4)
    low = VtPid(kp=0.01, ki=0.01, kd=0.0, throttle_min=0.2, throttle_trim=0.4)
    assert low.step(0.0, 100.0) == 0.2


def test_update_holds_between_samples():
    pid = VtPid(kp=0.01, ki=0.1, kd=0.0, sample_time_s=0.01, throttle_trim=0.4)
    outs = [pid.update(k * 0.001, 101.0, 100.0) for k in range(50)]
    changes = sum(1 for a, b in zip(outs, outs[1:]) if a != b)
    assert changes == 4  # samples at 0, 10, 20, 30, 40 ms
    assert len(set(outs[:10])) == 1


def test_pi_gains_place_the_poles():
    kp, ki = pi_gains(20.0, 0.5, 0.8)
    poles = np.roots([1.0, 20.0 * kp, 20.0 * ki])
    np.testing.assert_allclose(sorted(abs(poles)), [0.5, 0.5])
    assert -poles[0].real / abs(poles[0]) == pytest.approx(0.8)
    assert GHV_VT_PID_GAINS["kd"] == 0.0


def _closed_loop(drag_increase: float, use_pid: bool, t_end: float = 40.0):
    """6-DOF GHV at Mach 6, 80,000 ft; surfaces on an LQR attitude/rate stabiliser (the
    open-loop vehicle is unstable), throttle on the VT PID (or frozen); extra drag
    ``drag_increase`` × trim drag from t = 1 s, applied along −V as an exogenous force."""
    six = Ghv6Dof()
    tr = trim_level(6.0, 80_000.0, six)
    a_mat, b_mat = linearize(six, tr.x, tr.u)
    idx = [1, 2, 4, 5, 6, 7, 8]  # φ, θ, β, α, p, q, r
    ar, br = a_mat[np.ix_(idx, idx)], b_mat[np.ix_(idx, range(4))]
    k = br.T @ solve_continuous_are(ar, br, np.eye(7), np.eye(4))
    drag0 = six.forces_and_moments(tr.x, tr.u).lift_drag_side_lbf[1]
    pid = ghv_vt_pid(tr.u[4], sample_time_s=0.01)
    dt, x = 0.01, tr.x.copy()
    vt_err, throttle = [], []
    for n in range(int(round(t_end / dt))):
        t = n * dt
        extra = drag_increase * drag0 if t >= 1.0 else 0.0
        al, be = x[5], x[4]
        six.force_ext_lbf = -extra * np.array([math.cos(al) * math.cos(be), math.sin(be),
                                               math.sin(al) * math.cos(be)])
        u = tr.u.copy()
        u[:4] -= k @ (x[idx] - tr.x[idx])
        if use_pid:
            u[4] = pid.update(t, tr.x[0], x[0])
        x = six.rk4_steps(t, x, u, dt, 1)
        vt_err.append(x[0] - tr.x[0])
        throttle.append(u[4])
    return tr, np.array(vt_err), np.array(throttle)


def test_pid_holds_vt_after_a_drag_increase():
    tr, err, thr = _closed_loop(0.10, use_pid=True)
    # Measured: largest deficit 1.04 ft/s near t = 5 s, |error| < 0.01 ft/s after 30 s.
    assert 0.3 < -err.min() < 2.0
    assert np.max(np.abs(err[-1000:])) < 0.05
    # Thrust ∝ throttle and the extra drag is 10 %: the throttle settles ~10 % higher.
    assert thr[-1] == pytest.approx(1.10 * tr.u[4], rel=0.01)
    _, err_open, _ = _closed_loop(0.10, use_pid=False)
    assert err_open[-1] < -20.0  # without the PID the speed keeps falling (~0.86 ft/s²)


def test_tuning_plant_gain_matches_the_model():
    """The gains assume ∂V̇T/∂δth = 23.8 ft/s² and ∂V̇T/∂VT ≈ 0 at Mach 6, 80,000 ft; if the
    vehicle or engine model changes, this flags that the PID needs re-tuning."""
    from ghv_ros.models.ghv.vt_pid import GHV_VT_PID_B_FPS2, GHV_VT_PID_BANDWIDTH_RAD_S

    six = Ghv6Dof()
    tr = trim_level(6.0, 80_000.0, six)
    a_mat, b_mat = linearize(six, tr.x, tr.u)
    assert b_mat[0, 4] == pytest.approx(GHV_VT_PID_B_FPS2, rel=0.02)
    assert abs(a_mat[0, 0]) < 0.05 * GHV_VT_PID_BANDWIDTH_RAD_S
