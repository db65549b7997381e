"""Chapter 4 observer-based NDI pitch-attitude law (4.32)-(4.66) and its E5 component.

Closed loops: see ``observer_based_loops`` (truth ``GhvLongitudinal``, actuators, delay, VT and
q noise σ = 7.07 ft/s, 0.1 deg/s, stand-in α̂ with a decaying 0.5 deg error).
"""

import math

import numpy as np
import pytest

from observer_based_loops import DEG, run_longitudinal
from ghv_ros.stages.observer_based_ndi import (ObserverBasedNdiComponent,
                                                   cm_delta_bar_bound_20_percent, e5_config)
from ghv_ros.control.observer_based_ndi_longitudinal import (AlphaBound,
                                                             ObserverBasedNDILongitudinal,
                                                             pitch_basis)
from ghv_ros.models.ghv.assumed_model import TABLE_4_1, assumed_models_at_trim
from ghv_ros.models.ghv.longitudinal import GhvLongitudinal
from ghv_ros.scenarios.profiles import RampHoldReturn


@pytest.fixture(scope="module")
def models():
    return assumed_models_at_trim(6.0, 80_000.0)


def test_pitch_basis_is_4_57_over_iy():
    b = pitch_basis(10.0, 1500.0, 6000.0, 0.02, 0.03, 3603.0, 80.0, 5.8e6)
    qsc = 1500.0 * 3603.0 * 80.0
    np.testing.assert_allclose(b * 5.8e6, [10.0, qsc, qsc * 80 * 0.02 / 12000.0, qsc * 0.03,
                                           qsc * 0.03**2, qsc * 0.03**3])


def test_alpha_bound_follows_4_97_exactly():
    """a(t) of (4.97)-(4.98): exact ZOH solution of the linear ODE; a(0) = |α̂(0)| + α̃0,max."""
    ab = AlphaBound(0.01, 0.85, 0.005, 0.22, 5000.0, 6216.0, 3603.0, 0.5 * DEG, 1.0 * DEG, 0.01)
    assert ab.a == pytest.approx(1.5 * DEG)
    rho, vt, qbar, g, ft, q = 8.6e-5, 5866.0, 1480.0, 32.0, 5.0e4, 0.01
    k = (0.85 - 0.22) * 0.5 * rho * 5000.0**2 * 3603.0 / (6216.0 * 5000.0)
    v = ((0.01 + 0.005) * qbar * 3603.0 + 6216.0 * g + ft) / (6216.0 * vt) + q
    a = ab.a
    for _ in range(500):
        ab.step(rho, vt, qbar, g, ft, q)
    expected = v / k + (a - v / k) * math.exp(-k * 5.0)
    assert ab.a == pytest.approx(expected, rel=1e-9)
    with pytest.raises(ValueError, match="CL1"):
        AlphaBound(0.01, 0.2, 0.0, 0.2, 5000.0, 6216.0, 3603.0, 0.0, 0.0, 0.01)


def test_law_validates_parameters(models):
    _, _, ml, _ = models
    args = dict(assumed=ml, bounds=TABLE_4_1, a_q=-15.0, b_q=15.0, k_q=20.0, k_theta=2.0,
                q_limit=0.2, gamma_w=np.ones(6), w_bound=1.0, gamma_tv=1e-3, delta_g_bar=0.1,
                vt_min_fps=5000.0, alpha_hat0=0.0, alpha_err0_max=0.01, dt=0.01)
    ObserverBasedNDILongitudinal(**args)
    for name, bad in (("a_q", 1.0), ("k_q", 0.0), ("gamma_w", np.ones(5)), ("delta_g_bar", 1.0),
                      ("dt", 0.0)):
        with pytest.raises(ValueError, match=name):
            ObserverBasedNDILongitudinal(**{**args, name: bad})


def test_e5_control_law_inverts_assumed_pitch_dynamics_at_alpha_hat(models):
    """ĝq(xc) u = −f̂q(xc) + q̇m + (Kq + Kq1)eq + eθ + ν (4.48), evaluated at α̂ (4.29)."""
    comp = ObserverBasedNdiComponent(e5_config(seed=3), models)
    x = GhvLongitudinal.from_six_dof_state(comp.trim.x)
    x[3] = 0.01
    out = comp.step(0.0, x, x[2] + 0.4 * DEG)
    d = out.diagnostics
    xc = x.copy()
    xc[2] += 0.4 * DEG
    law = comp.law
    assert law.assumed.g_q(xc) @ out.surfaces_rad == pytest.approx(d["pseudo_control"], rel=1e-12)
    qm_dot = -15.0 * 0.0 + 15.0 * d["q_d"]                               # (4.32), qm(0) = 0
    assert d["pseudo_control"] == pytest.approx(
        -law.assumed.f_q(xc, out.throttle) + qm_dot + (20.0 + d["k_q1"]) * d["e_q"]
        + d["e_theta"] + d["nu"], rel=1e-12)
    assert d["k_q1"] == pytest.approx(5 * 1e-3 * d["eta_bar_q"] ** 2)    # (4.115)


def test_adaptive_law_4_64_direction(models):
    """Ŵ̇ = ΓW b(xc)(eq + 2(q̂ − q)): one Euler step of the (unprojected) law."""
    comp = ObserverBasedNdiComponent(e5_config(seed=None), models)
    law = comp.law
    x = GhvLongitudinal.from_six_dof_state(comp.trim.x)
    law.step(x[1], 0.0, x[0], x[1], 0.0, x[4], x[2], 0.36, q_hat=0.001)
    w1 = law.estimates.W_hat[:, 0].copy()
    qbar, _ = law.assumed.known.condition(x[0], x[4])
    v = law.vehicle
    b = pitch_basis(0.0, qbar, x[0], 0.0, x[2], v.S_ft2, v.c_ft, law.assumed.coeffs.Iy)
    e_q = law.last["e_q"]
    np.testing.assert_allclose(w1, 0.01 * np.array(law.estimates.gamma_w).diagonal() * b
                               * (e_q + 2 * 0.001), rtol=1e-12)


def test_printed_cm_delta_bound_is_20_deg_of_elevon_here(models):
    """Why the loops use ΔC̄m,δ = 20 % of |Ĥδ̄|/c̄: the printed 0.018 is a pitch acceleration the
    surfaces can only cancel with ~20 deg of collective deflection on this truth vehicle.
    (Measured with the c.g. at the moment reference centre: 19.8 deg; 28 deg with the former
    12 ft aft c.g. The 20 % rule gives 3.5e-4 = 0.2 × |Ĥδ̄|/c̄ with |Ĥδ̄|/c̄ = 1.75e-3 at the
    new trim, δ̄ = −2.2 / −1.55 deg; it was 7.1e-4 before.)"""
    tr, _, ml, _ = models
    x = GhvLongitudinal.from_six_dof_state(tr.x)
    v = ml.known.vehicle
    qbar, _ = ml.known.condition(x[0], x[4])
    accel = 0.018 * qbar * v.S_ft2 * v.c_ft / ml.coeffs.Iy            # rad/s²
    gq = ml.g_q(x)
    collective = accel / np.abs(gq).sum()                                 # same δ on all four
    assert 18.0 < math.degrees(collective) < 22.0
    assert cm_delta_bar_bound_20_percent(ml, tr.u[:4]) == pytest.approx(3.51e-4, rel=0.01)


def test_e5_alpha_bound_contains_alpha(models):
    comp = ObserverBasedNdiComponent(e5_config(seed=1), models)
    log = run_longitudinal(comp, 8.0, seed=1)
    assert np.all(np.abs(log[:, 3]) <= log[:, 5])                        # Lemma 4.5.1, (4.96)
    assert np.all(log[:, 4] > 0) and np.all(np.isfinite(log))


#: (peak, hold peak, final) error limits in deg per ΔC̄m,δ rule: the printed 0.018 is a constant
#: pitch-moment error the law (no integral action) leaves as an offset of up to ~1.6 deg
LIMITS = {"table": (2.0, 0.3, 1.7), "20_percent_of_trim": (0.5, 0.15, 0.3)}


@pytest.mark.parametrize("rule", list(LIMITS))
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_e5_theta_ramp_hold_return_is_tracked(models, seed, rule):
    """E5: θ ramp to +8.5 deg over 8 s, hold 6 s (the text: ~20 s), ramp back over 8 s."""
    cfg = e5_config(seed=seed, theta_profile=RampHoldReturn(8.5 * DEG, 1.0, 8.0, 6.0),
                    cm_delta_bar_rule=rule)
    comp = ObserverBasedNdiComponent(cfg, models)
    log = run_longitudinal(comp, 26.0, seed=seed)
    t, e = log[:, 0], log[:, 1] - log[:, 2]
    hold = (t > 11.0) & (t < 15.0)
    ise = float(np.sum(e**2) * comp.period_s)                            # (4.138) form
    print(f"E5 {rule} seed {seed}: peak |e_theta| {np.abs(e).max() / DEG:.3f} deg, ISE {ise:.3e} "
          f"rad^2 s, hold peak {np.abs(e[hold]).max() / DEG:.3f} deg, "
          f"max Kq1 {log[:, 4].max():.3g}")
    peak, hold_peak, final = LIMITS[rule]
    assert np.abs(e).max() < peak * DEG
    assert np.abs(e[hold]).max() < hold_peak * DEG
    assert np.abs(e[t > 25.0]).max() < final * DEG
    assert np.all(np.isfinite(log))


def test_e5_adaptive_weights_stay_within_projection_bound(models):
    """The printed ΓW with a 10 ms Euler update stays bounded: ‖Ŵ‖ within its projection bound."""
    cfg = e5_config(seed=2, theta_profile=RampHoldReturn(8.5 * DEG, 1.0, 8.0, 2.0))
    comp = ObserverBasedNdiComponent(cfg, models)
    run_longitudinal(comp, 12.0, seed=2)
    assert np.linalg.norm(comp.law.estimates.W_hat) <= 1.0 + 1e-12
