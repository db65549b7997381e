"""Chapter 5 observer-based NDI Euler-angle law (5.24)-(5.67) and its E7 component.

Closed loops: see ``observer_based_loops`` (fused 6-DOF truth plant, VT and body-rate noise
σ = 7.07 ft/s, 0.1 deg/s, stand-in α̂, β̂ with decaying 0.5 / 0.1 deg errors).
"""

import math

import numpy as np
import pytest

from observer_based_loops import DEG, run_six_dof
from ghv_ros.stages.observer_based_ndi import ObserverBasedNdiComponent, e7_config
from ghv_ros.control.observer_based_ndi_6dof import (AeroAngleBound, EulerRateCommand,
                                                     attitude_kinematics,
                                                     largest_feasible_scale, rate_basis)
from ghv_ros.control.inversion import right_inverse
from ghv_ros.models.ghv.assumed_model import assumed_models_at_trim
from ghv_ros.scenarios.profiles import RampHoldReturn


@pytest.fixture(scope="module")
def models():
    return assumed_models_at_trim(6.0, 80_000.0)


def test_rate_basis_is_5_57():
    br = rate_basis([1, 2, 3], 1500.0, 6000.0, [0.1, 0.2, 0.3], 0.01, 0.03, 3603.0)
    qs = 1500.0 * 3603.0
    assert br.shape == (17,)
    np.testing.assert_allclose(br[:4], [1, 2, 3, qs])
    np.testing.assert_allclose(br[4:7], qs / 12000.0 * np.array([0.1, 0.2, 0.3]))
    np.testing.assert_allclose(br[7:11], [0.02, 0.06, 0.03, 0.01 - 0.09])          # frr (5.39)
    np.testing.assert_allclose(br[11:], qs * np.array([0.01, 0.03, 1e-4, 9e-4, 1e-6, 2.7e-5]))


def test_euler_rate_command_5_31_and_saturation_5_33_5_34():
    cmd = EulerRateCommand(5 * np.eye(3), np.full(3, 0.1), 0.01)
    Phi = np.array([0.3, 0.2, 0.0])
    a = attitude_kinematics(*Phi[:2])
    np.testing.assert_allclose(a @ [0.0, 0.0, 1.0], [math.tan(0.2) * math.cos(0.3),
                                                     -math.sin(0.3), math.cos(0.3) / math.cos(0.2)])
    star = Phi + np.array([0.001, -0.002, 0.0005])
    x_rd = cmd.step(star, [0.01, 0.0, 0.0], Phi)
    np.testing.assert_allclose(a @ x_rd, [0.01, 0, 0] + 5 * (star - Phi), rtol=1e-12)  # (5.31)
    assert np.all(cmd.offset == 0.0)                                    # Φd = Φ*d inside limits
    big = cmd.step(Phi + np.array([0.5, 0.0, 0.0]), np.zeros(3), Phi)
    assert abs(big[0]) == pytest.approx(0.1)                            # (5.34)
    assert cmd.offset[0] == pytest.approx(-0.01 * 5 * 0.5)              # Φ̇d = −KΦ eΦ (5.33)


def test_aero_angle_bound_grows_with_rates_and_starts_at_5_102(models):
    _, m6, _, _ = models
    v = m6.known.vehicle
    ab = AeroAngleBound(m6.coeffs, {"CL1": 0.22, "CY1": 0.06}, 5000.0, 1.2, v.mass_slug,
                        v.S_ft2, [0.1 * DEG, 2.3 * DEG], [0.5 * DEG, 1 * DEG], 0.01)
    np.testing.assert_allclose(ab.X, [0.6 * DEG, 3.3 * DEG])
    ab2 = AeroAngleBound(m6.coeffs, {"CL1": 0.22, "CY1": 0.06}, 5000.0, 1.2, v.mass_slug,
                         v.S_ft2, [0.1 * DEG, 2.3 * DEG], [0.5 * DEG, 1 * DEG], 0.01)
    for _ in range(100):
        ab.step(8.6e-5, 5866.0, 1480.0, 32.0, 5e4, [0.0, 0.0, 0.0])
        ab2.step(8.6e-5, 5866.0, 1480.0, 32.0, 5e4, [0.1, 0.0, 0.1])
    assert np.all(ab2.X > ab.X)


def test_aero_angle_bound_decays_at_the_slowest_rate_the_bounds_allow_5_103(models):
    """Aa,max of (5.103): −(1/dβ)|ĈY1 + ΔC̄Y1| and −|ĈL1 − ΔC̄L1| with ĈY1 < 0 < ĈL1, the
    smallest |CY1|, |CL1| within the bounds (the former code took |ĈY1| + ΔC̄Y1 for β, a
    faster decay than any CY1 the bounds allow: no longer a bound of |β|)."""
    _, m6, _, _ = models
    v = m6.known.vehicle
    cy1, cl1 = m6.coeffs.CY[1], m6.coeffs.CL[1]
    assert cl1 > 0.0 > cy1
    ab = AeroAngleBound(m6.coeffs, {"CL1": 0.22, "CY1": 0.06}, 5000.0, 1.2, v.mass_slug,
                        v.S_ft2, [0.0, 0.0], [0.5 * DEG, 1 * DEG], 0.01)
    assert ab.k_beta == pytest.approx((abs(cy1) - 0.06) / 1.2, rel=1e-12)
    assert ab.k_alpha == pytest.approx(cl1 - 0.22, rel=1e-12)
    flipped = m6.coeffs.with_scalars({"CY1": -cy1})
    with pytest.raises(ValueError, match="CY1"):
        AeroAngleBound(flipped, {}, 5000.0, 1.2, v.mass_slug, v.S_ft2, [0.0, 0.0],
                       [0.5 * DEG, 1 * DEG], 0.01)


def test_direction_preserving_scale():
    assert largest_feasible_scale(np.zeros(4), np.full(4, 0.1), 0.5) == 1.0
    lam = largest_feasible_scale(np.array([0.2, 0, 0, 0]), np.array([0.6, 0.1, 0, 0]), 0.5)
    assert lam == pytest.approx(0.5)
    assert largest_feasible_scale(np.array([0.6, 0, 0, 0]), np.ones(4), 0.5) == 0.0


def test_rate_law_is_5_41_inside_the_limits(models):
    """ĝr(xc) u = −f̂r(xc) + ẋr,m + (Kr + Kr1)er + eΦ + ν when no surface limit is reached."""
    comp = ObserverBasedNdiComponent(e7_config(seed=2), models)
    x = comp.trim.x.copy()
    x[6:9] = [0.01, -0.005, 0.002]
    out = comp.step(0.0, x, x[5] + 0.3 * DEG, x[4] + 0.1 * DEG)
    d = out.diagnostics
    assert d["allocation_scale"] == 1.0
    xc = x.copy()
    xc[4] += 0.1 * DEG
    xc[5] += 0.3 * DEG
    rl = comp.law.rate_law
    f_v, g_v = rl.assumed.velocity_level(xc, out.throttle)
    xm_dot = -15.0 * np.zeros(3) + 15.0 * d["x_rd"]                     # (5.24), xr,m(0) = 0
    v = -f_v + xm_dot + (15.0 + d["k_r1"]) * d["e_r"] + d["e_phi"] + d["nu"]
    np.testing.assert_allclose(g_v @ out.surfaces_rad, v, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(out.surfaces_rad, right_inverse(g_v, v), rtol=1e-10, atol=1e-14)
    assert d["k_r1"] == pytest.approx(5e-3 * d["eta_bar_r"] @ d["eta_bar_r"])   # (5.125)


#: (roll-hold, pitch-hold, peak φ, peak θ, peak ψ) limits in deg per ΔC̄m,δ rule (the printed
#: 0.018 leaves a pitch offset of up to ~1.3 deg: the law has no integral action)
LIMITS = {"table": (0.1, 1.6, 1.0, 1.6, 0.4), "20_percent_of_trim": (0.1, 0.2, 1.0, 0.6, 0.2)}


@pytest.mark.parametrize("rule", list(LIMITS))
@pytest.mark.parametrize("seed", [1, 2])
def test_e7_case1_roll_then_pitch_is_tracked(models, seed, rule):
    """E7 case 1: 15 deg roll ramp-hold-return, then 5 deg pitch ramp-hold-return (holds 3 s
    and 2 s instead of the text's ~10 s)."""
    cfg = e7_config(seed=seed, roll_profile=RampHoldReturn(15 * DEG, 1.0, 3.0, 3.0),
                    pitch_profile=RampHoldReturn(5 * DEG, 11.0, 2.0, 2.0), cm_delta_bar_rule=rule)
    comp = ObserverBasedNdiComponent(cfg, models)
    log = run_six_dof(comp, 18.0, (7.07, 0.1 * DEG),
                      lambda t, x, out: np.r_[t, comp.command(t)[0], x[1:4], x[4:6],
                                              out.diagnostics["k_r1"]], seed=seed)
    t, e = log[:, 0], log[:, 1:4] - log[:, 4:7]
    peak = np.abs(e).max(axis=0) / DEG
    ise = (e**2).sum(axis=0) * comp.period_s
    print(f"E7 case 1 {rule} seed {seed}: peak |e_phi, e_theta, e_psi| {np.round(peak, 3)} deg, "
          f"ISE {ise} rad^2 s, max Kr1 {log[:, 9].max():.3g}")
    roll_hold = (t > 5.0) & (t < 7.0)
    pitch_hold = (t > 13.5) & (t < 15.0)
    lim = LIMITS[rule]
    assert np.abs(e[roll_hold, 0]).max() < lim[0] * DEG
    assert np.abs(e[pitch_hold, 1]).max() < lim[1] * DEG
    assert peak[0] < lim[2] and peak[1] < lim[3] and peak[2] < lim[4]
    assert np.abs(log[:, 7]).max() < 1.0 * DEG                          # β stays small
    assert np.all(np.isfinite(log))
