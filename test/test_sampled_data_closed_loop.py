"""Closed loops of chapter 7: sampled-data NDI on the F-16 (E10, section 7.5) and the GHV
(E11, section 7.6) against the continuous baseline law (1.9)-(1.15) behind a sampler and
zero-order hold.

Qualitative checks from the text: E10 — the sampled-data law tracks at T = 0.1 s and
0.4 s (degraded at 0.4 s), the continuous law with ZOH is fine at 0.1 s and unstable at
0.4 s; E11 — the sampled-data law tracks at T = 0.01 s, its error grows with T
(0.05, 0.1, 0.15 s) and it stands a larger T than the continuous law.
"""

import dataclasses
import math

import numpy as np
import pytest

from ghv_ros.stages.sampled_data_velocity_ndi import (
    E11_TRAJECTORY, RateTrajectory, SampledDataVelocityNdi,
    e10_config, e11_config)
from ghv_ros.control.linear_multistep import ADAMS_BASHFORTH_2
from ghv_ros.sim.sampled_data_loop import (
    F16LoopPlant, f16_context, ghv_context, is_stable, largest_stable_period, run_e10, run_e11,
    run_sampled_data_loop)

DEG = math.pi / 180.0


@pytest.fixture(scope="module")
def f16():
    return f16_context()


@pytest.fixture(scope="module")
def ghv():
    return ghv_context()


@pytest.fixture(scope="module")
def e10_runs(f16):
    return {(law, T): run_e10(T, law, t_final=15.0, context=f16)
            for law in ("sampled_data", "continuous_zoh") for T in (0.1, 0.4)}


# ------------------------------------------------------------------------------ set-up
def test_rate_trajectory_is_the_7_5_2_profile():
    traj = RateTrajectory()
    amp_p, amp_q = traj.p_amplitude_rad_s, traj.q_amplitude_rad_s
    assert np.allclose(traj(0.5), 0.0)
    assert np.allclose(traj(2.0), [amp_p, 0.0, 0.0])          # doublet, first half
    assert np.allclose(traj(4.5), [-amp_p, amp_q, 0.0])       # q step starts before p ends
    assert np.allclose(traj(6.0), [0.0, amp_q, 0.0])          # q held
    assert np.allclose(traj(8.0), 0.0)                        # back to q = 0
    with pytest.raises(ValueError, match="q_start_s"):
        RateTrajectory(q_start_s=6.0)                         # after the doublet: not E10
    with pytest.raises(ValueError, match="p_width_s"):
        RateTrajectory(p_width_s=0.0)


def test_e10_e11_parameters_are_the_dissertations(f16):
    c10 = e10_config(0.4)
    assert c10.vehicle == "f16" and c10.lmm == "ab2" and c10.G == 10.0
    assert tuple(c10.gamma_theta) == (0.01, 1.0, 1.0)                     # (7.53)
    c11 = e11_config(0.01)
    assert c11.vehicle == "ghv" and c11.G == 1.0 and tuple(c11.gamma_theta) == (1.0, 1.0, 1.0)
    assert c11.K == 7.5 and c11.lambda0 == 1.1                            # E1/E2 baseline
    # F-16 flight condition and inertia-estimate errors of 7.5.1
    assert f16.trim.x[0] == pytest.approx(750.0) and f16.trim.x[11] == pytest.approx(20000.0)
    assert f16.model.xcg == 0.25
    J, Jh = f16.model.inertia, f16.adapter.assumed.inertia_hat
    assert [Jh[k] - J[k] for k in ("Jxx", "Jyy", "Jzz", "Jxz")] == pytest.approx([10, 20, 20, 5])
    ctrl = SampledDataVelocityNdi(c10, f16.adapter)
    assert ctrl.law.lmm is ADAMS_BASHFORTH_2
    assert ctrl.law.n_theta == 3 * 2 + 1 + 3 * 2 + 16 * 2      # φ of 7.5.1


@pytest.mark.parametrize("field, value, match", [
    ("period_s", 0.0, "period_s"), ("period_s", 2.0, "period_s"),
    ("gamma_theta", (1.0, 0.0, 1.0), "gamma_theta"), ("law", "pid", "law"),
    ("vehicle", "x15", "vehicle"), ("lmm", "rk4", "rk4"), ("eps_bar", 1.0, "eps_bar"),
    ("reference_bandwidth_rad_s", -1.0, "reference_bandwidth"), ("throttle_trim", 1.5, "throttle"),
    ("command_limits_rad", -0.1, "command_limits_rad"),
    ("command_limits_rad", (0.1, 0.2), "command_limits_rad"),
])
def test_config_validation_names_the_parameter(f16, field, value, match):
    cfg = dataclasses.replace(e10_config(0.1), **{field: value})
    with pytest.raises(ValueError, match=match):
        SampledDataVelocityNdi(cfg, f16.adapter)


def test_component_interface(f16):
    ctrl = SampledDataVelocityNdi(e10_config(0.1, throttle_trim=float(f16.trim.u[0])), f16.adapter,
                                  u_trim=f16.adapter.controls(f16.trim.u[1:4]))
    assert ctrl.period_s == 0.1
    out = ctrl.step(0.0, f16.trim.x, [0.0, 0.0, 0.0])
    assert out.surfaces_rad.shape == (3,) and out.throttle == pytest.approx(f16.trim.u[0])
    for key in ("y_rad_s", "y_star_rad_s", "e_rad_s", "v", "theta_norm", "a_n", "u"):
        assert key in out.diagnostics
    # surfaces are in F16Model input order [elevator, aileron, rudder]; u is [δa, δe, δr]
    u = out.diagnostics["u"]
    assert np.allclose(out.surfaces_rad, [u[1], u[0], u[2]])
    # at trim with a zero command the inversion asks for about the trim elevator
    assert out.surfaces_rad[0] == pytest.approx(f16.trim.u[1], abs=2.0 * DEG)
    with pytest.raises(ValueError, match="increase"):
        ctrl.step(0.0, f16.trim.x, [0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="adapter"):
        SampledDataVelocityNdi(e11_config(0.01), f16.adapter)


def test_command_limits_make_the_history_match_the_applied_input(f16):
    """A 2 rad/s roll-rate error asks for far more than the 21.5 deg aileron: the clipped
    command and the stored v_n satisfy (7.13) together, and φ_n carries that v_n."""
    ctrl = SampledDataVelocityNdi(e10_config(0.1), f16.adapter,
                                  u_trim=f16.adapter.controls(f16.trim.u[1:4]))
    x = f16.trim.x.copy()
    x[6] = 5.0
    out = ctrl.step(0.0, x, [0.0, 0.0, 0.0])
    u = out.diagnostics["u"]
    assert out.diagnostics["command_limited"] == 1.0
    assert abs(u[0]) == pytest.approx(21.5 * DEG)
    law = ctrl.law
    f_hat, g, _ = f16.adapter.law_inputs(x, 0.0)
    e = out.diagnostics["e_rad_s"]
    lhs = g @ u + f_hat
    rhs = (law.G @ e + out.diagnostics["v"]) / (0.1 * law.lmm.beta[0])
    assert np.allclose(lhs, rhs)
    assert np.allclose(law._phi_prev[:, :3], out.diagnostics["v"])
    assert np.allclose(law._hist["v"][0], out.diagnostics["v"])
    unlimited = SampledDataVelocityNdi(e10_config(0.1, command_limits_rad=None), f16.adapter,
                                       u_trim=f16.adapter.controls(f16.trim.u[1:4]))
    assert abs(unlimited.step(0.0, x, [0.0, 0.0, 0.0]).diagnostics["u"][0]) > 22.0 * DEG


def test_loop_latency_and_hold_semantics(f16):
    """The command changes only at the sample instants nT and is held in between; the fine
    reference model equals y*_n at the instants."""
    T = 0.1
    tr = f16.trim
    ctrl = SampledDataVelocityNdi(e10_config(T, throttle_trim=float(tr.u[0])), f16.adapter,
                                  u_trim=f16.adapter.controls(tr.u[1:4]))
    plant = F16LoopPlant(f16.model, tr.x, tr.u[1:4], float(tr.u[0]))
    res = run_sampled_data_loop(ctrl, plant, RateTrajectory(), 3.0)
    n_sub = 100
    assert len(res.t) == 30 * n_sub + 1 and res.t[-1] == pytest.approx(3.0)
    cmd = res.command[1:].reshape(30, n_sub, 3)
    assert np.all(cmd == cmd[:, :1, :])                       # held over each sample
    assert np.allclose(cmd[:, 0, :], res.u_samples[:, [1, 0, 2]])   # the sample's command
    assert np.allclose(res.ym[::n_sub][:-1], res.y_star, atol=1e-12)
    assert np.allclose(res.x[::n_sub][:-1, 6:9] - res.y_star, res.e_samples)


# ------------------------------------------------------------------------------ E10
@pytest.mark.parametrize("T", [0.1, 0.4])
def test_e10_sampled_data_law_tracks(e10_runs, T):
    res = e10_runs[("sampled_data", T)]
    amp = RateTrajectory().p_amplitude_rad_s
    assert not res.diverged
    peak = res.peak_error_rad_s()
    assert peak[0] < (0.35 if T == 0.1 else 1.0) * amp      # 20 deg/s doublet
    assert np.all(peak[1:] < 3.0 * DEG)
    assert np.all(res.rms_error_after(9.0) < 1.0 * DEG)       # settles after the manoeuvre
    assert np.max(np.abs(res.y[:, 0])) > 0.9 * amp             # it did roll


def test_e10_sampled_data_degrades_with_the_longer_period(e10_runs):
    ise_01 = e10_runs[("sampled_data", 0.1)].ise()
    ise_04 = e10_runs[("sampled_data", 0.4)].ise()
    assert ise_04[0] > 5.0 * ise_01[0]


def test_e10_continuous_law_fine_at_0p1_unstable_at_0p4(e10_runs):
    amp = RateTrajectory().p_amplitude_rad_s
    fine = e10_runs[("continuous_zoh", 0.1)]
    assert not fine.diverged and fine.peak_error_rad_s()[0] < 0.35 * amp
    assert np.all(fine.rms_error_after(9.0) < 1.0 * DEG)
    bad = e10_runs[("continuous_zoh", 0.4)]
    # diverged, or a growing lateral oscillation several times the command, still there
    # long after the last command change (7 s)
    assert bad.diverged or (bad.peak_error_rad_s()[0] > 4.0 * amp
                            and bad.rms_error_after(9.0)[0] > 10.0 * DEG)
    sd = e10_runs[("sampled_data", 0.4)]
    assert np.sum(bad.ise()) > 20.0 * np.sum(sd.ise())


def test_e10_continuous_law_at_0p4_is_stable_with_a_lower_gain(f16):
    """Deviation from the text ("no set of gains was found for which the system did not
    diverge" at 2.5 Hz): with this F-16 model and reference model the continuous law with
    ZOH is unstable at T = 0.4 s for K = 7.5·I3 (and above) but stable for K = 5·I3."""
    res = run_e10(0.4, "continuous_zoh", t_final=15.0, context=f16, K=5.0)
    assert not res.diverged
    assert res.peak_error_rad_s()[0] < 0.35 * RateTrajectory().p_amplitude_rad_s


# ------------------------------------------------------------------------------ E11
def test_e11_sampled_data_tracks_at_0p01_and_rejects_model_error_better(ghv):
    sd = run_e11(0.01, "sampled_data", t_final=10.0, context=ghv)
    ct = run_e11(0.01, "continuous_zoh", t_final=10.0, context=ghv)
    assert not sd.diverged and not ct.diverged
    amp = E11_TRAJECTORY.p_amplitude_rad_s
    assert sd.peak_error_rad_s()[0] < 0.2 * amp
    assert np.all(sd.peak_error_rad_s()[1:] < 0.5 * DEG)
    assert np.all(sd.rms_error_after(8.0) < 0.05 * DEG)
    # the perturbed assumed model (Table 5.1) biases the pitch moment at trim: the
    # one-step-ahead law corrects it within samples, the continuous law's slow adaptation not
    assert sd.ise()[1] < 0.1 * ct.ise()[1]
    # the GHV (c.g. at the moment reference: statically stable, short period −0.147 ± 2.15j
    # 1/s) stays near its flight condition
    assert np.max(np.abs(sd.x[:, 5] - ghv.trim.x[5])) < 2.0 * DEG
    assert np.max(np.abs(sd.x[:, 0] - ghv.trim.x[0])) < 10.0


def test_e11_largest_stable_period_sweep(ghv):
    """Section 7.6's sweep T = 0.05, 0.1, 0.15 s, extended to 0.2 and 0.5 s (measured on the
    vehicle with the c.g. at the moment reference, seed 0). Changed expectation: the old,
    pitch-unstable vehicle diverged at 0.5 s and 0.2 s was not in the sweep; now every T up to
    0.2 s is stable, and at 0.5 s the loop no longer diverges within 10 s but keeps a roll
    error oscillation after the last command (RMS 1.1 deg/s from 8 s, limit 0.5) and α leaves
    its trim by 5.3 deg. The continuous law with ZOH fails earlier: stable at 0.1 s, at 0.15 s
    its roll-error peak is 6.1 deg/s (limit 5)."""
    best, results = largest_stable_period(
        lambda T: run_e11(T, "sampled_data", t_final=10.0, context=ghv),
        (0.05, 0.1, 0.15, 0.2, 0.5))
    assert best == 0.2
    assert [ok for ok, _ in results.values()] == [True, True, True, True, False]
    slow = results[0.5][1]
    assert not slow.diverged
    assert slow.rms_error_after(8.0)[0] > 2.0 * 0.5 * DEG
    assert np.max(np.abs(slow.x[:, 5] - ghv.trim.x[5])) > 4.0 * DEG
    ise = [float(np.sum(results[T][1].ise())) for T in (0.05, 0.1, 0.15, 0.2)]
    assert ise[0] < ise[1] < ise[2] < ise[3]                # more oscillation as T grows
    best_ct, res_ct = largest_stable_period(
        lambda T: run_e11(T, "continuous_zoh", t_final=10.0, context=ghv), (0.1, 0.15))
    assert best_ct == 0.1                                   # the continuous law fails earlier
    assert res_ct[0.15][1].peak_error_rad_s()[0] > 5.0 * DEG


def test_e11_command_limits_keep_the_law_from_winding_up(ghv):
    """Uncertainty draw 1 biases the pitch moment so much that the law saturates the
    surfaces at 0.01 s: as printed (no limits) it winds up and stops tracking (roll-rate error
    peak 14.7 deg/s, measured); with the clipped command fed back into its history
    (``command_limits_rad``) it stays bounded (it keeps touching the limits: about 0.7 deg/s
    RMS roll chatter after 8 s, a weakness stated in the report). The clip includes the
    ruddervator differential limit (``differential_limit_rad``, 28.28 deg, where the truth's
    equivalent rudder is held); without it the law still tracks (peak 3.4 deg/s)."""
    printed = run_e11(0.01, "sampled_data", t_final=6.0, context=ghv, seed=1,
                      command_limits_rad=None)
    assert printed.diverged or printed.peak_error_rad_s()[0] > 10.0 * DEG
    limited = run_e11(0.01, "sampled_data", t_final=10.0, context=ghv, seed=1)
    assert not limited.diverged and limited.diag["command_limited"].sum() > 0
    assert np.all(limited.peak_error_rad_s() < 5.0 * DEG)
    assert np.all(limited.rms_error_after(8.0) < 1.5 * DEG)
    assert np.max(np.abs(limited.x[:, 5] - ghv.trim.x[5])) < 2.0 * DEG
    u = limited.u_samples
    assert np.abs(u[:, 2] - u[:, 3]).max() <= 28.28 * DEG + 1e-12
    no_diff = run_e11(0.01, "sampled_data", t_final=10.0, context=ghv, seed=1,
                      differential_limit_rad=None)
    assert not no_diff.diverged and np.all(no_diff.peak_error_rad_s() < 5.0 * DEG)
    for seed in (2, 3):
        res = run_e11(0.01, "sampled_data", t_final=10.0, context=ghv, seed=seed)
        assert not res.diverged and np.all(res.peak_error_rad_s() < 1.0 * DEG)


def test_e11_sampled_law_with_the_25hz_rate_limited_actuators_does_not_track(ghv):
    """Documented limitation: the law as specified has no actuator model and no saturation
    handling. Changed expectation (statically stable vehicle): behind the section 1.4.1
    actuators (25 Hz, 100 deg/s) at 0.01 s it no longer diverges within 6 s, but it does not
    track: the surfaces sit at their limits in 97 % of the samples and the roll-rate error
    peaks at 14.7 deg/s, three times the 5 deg/s command (measured)."""
    res = run_e11(0.01, "sampled_data", t_final=6.0, context=ghv, actuators="dissertation")
    assert not is_stable(res, 5 * DEG, 0.5 * DEG, 5.0)
    if not res.diverged:
        assert res.diag["command_limited"].mean() > 0.9
        assert res.peak_error_rad_s()[0] > 2.0 * E11_TRAJECTORY.p_amplitude_rad_s


def test_is_stable_and_sweep_validation(ghv):
    with pytest.raises(ValueError, match="periods"):
        largest_stable_period(lambda T: None, [])
    with pytest.raises(ValueError, match="actuators"):
        run_e11(0.01, context=ghv, actuators="magic")
    res = run_e11(0.05, "sampled_data", t_final=10.0, context=ghv)
    assert is_stable(res, 5 * DEG, 0.5 * DEG, 8.0)
    assert not is_stable(res, 0.1 * DEG, 0.5 * DEG, 8.0)     # the peak limit bites


def test_runs_are_deterministic(f16):
    a = run_e10(0.4, "sampled_data", t_final=3.0, context=f16)
    b = run_e10(0.4, "sampled_data", t_final=3.0, context=f16)
    assert np.array_equal(a.x, b.x) and np.array_equal(a.u_samples, b.u_samples)
