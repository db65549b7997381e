"""Closed loops of experiments E1-E4: two-loop NDI (position -> velocity -> plant) on the 6-DOF GHV.

Each scenario runs once per module (fixtures); the spans are the shortest that show the point.
Numbers quoted in the assertions' messages are reported by ``ClosedLoopResult.summary``.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from ghv_ros.components.position_ndi import PositionNdiComponent, PositionNdiConfig
from ghv_ros.components.velocity_ndi import VelocityNdiConfig, DirectionPreservingTrackingNDI
from ghv_ros.control.adaptive_estimates import AdaptiveEstimates
from ghv_ros.control.reference_model import ReferenceModel
from ghv_ros.models.ghv.unstart import InletUnstartModel
from ghv_ros.scenarios.profiles import Step
from ghv_ros.sim.closed_loop import (DivergedError, build_assumed, e1_config, e2_config, e3_config,
                                     e4_config, run)

D2R = math.pi / 180.0


def _max_actuator_deg(r):
    return float(np.degrees(np.abs(r.actuator_position).max()))


def _window(r, t0, t1):
    return (r.t >= t0) & (r.t < t1)


# ---------------------------------------------------------------------------------------------
# Config validation and small unit checks
# ---------------------------------------------------------------------------------------------

def test_configs_reject_out_of_range_parameters():
    with pytest.raises(ValueError, match="law"):
        PositionNdiConfig(law="pid")
    with pytest.raises(ValueError, match="eps_m"):
        PositionNdiConfig(law="smsc", eps_m=1.5)
    with pytest.raises(ValueError, match="constraints_deg"):
        PositionNdiConfig(law="bfsc", constraints_deg=(13, 4, 0.5, 4, -4, 0.5))
    with pytest.raises(ValueError, match="recovery"):
        PositionNdiConfig(law="smsc", recovery=True)
    with pytest.raises(ValueError, match="dlambda_bound"):
        VelocityNdiConfig(dlambda_bound=0.3)     # 1/m = 0.25 (Lemma B.0.1)
    with pytest.raises(ValueError, match="kv_diag"):
        VelocityNdiConfig(kv_diag=(7.5, 0.0, 7.5))
    with pytest.raises(ValueError, match="law"):
        e2_config(law="bfsc")


def test_experiment_configs_carry_dissertation_parameters():
    e2 = e2_config("smsc")
    assert e2.position.k_diag == (1.0, 4.0) and e2.position.k2_diag == (1.0, 4.0)   # (2.57)
    assert e2.position.gamma_w == 1e-4 and e2.position.eps_th_deg == 0.05             # 2.5
    assert e2.position.eps_m == 0.2
    assert tuple(e2.position.constraints_deg) == (13.0, -4.0, 0.5, 4.0, -4.0, 0.5)    # (2.52)
    assert e2.velocity.kv_diag == (7.5, 7.5, 7.5) and e2.velocity.ref_pole == 10.0     # (2.53-54)
    assert e2.velocity.gamma_w_blocks == (1e-5, 1e-3) and e2.velocity.gamma_lambda == 1e-5
    assert e2.velocity.lambda0 == 1.1                                                 # (1.54)
    e3 = e3_config()
    assert e3.position.k_diag == (1.0, 2.0)
    assert (e3.position.rho_alpha, e3.position.rho_beta) == (2.0, 3.0)                # 3.6
    e4 = e4_config(recovery=True)
    assert e4.position.recovery and e4.plant.unstart_enabled
    assert tuple(e4.position.recovery_constraints_deg) == (3.4, -1.0, 0.5, 1.0, -1.0, 0.5)
    assert tuple(e4.position.recovery_rho) == (2.0, 2.0, 2.35, 2.35)                  # (3.59)
    # E4 pulses: pitch moments in place of the text's 2500 / 500 lbf forces (see e4_config)
    assert e4.plant.disturbance(11.0)[1][1] == -1.0e7
    assert e4_config(False).plant.disturbance(11.0)[1][1] == -5.0e6
    text = e4_config(True, 2500.0, disturbance_axis="z", disturbance_kind="force")
    assert text.plant.disturbance(11.0)[0][2] == 2500.0                               # 3.7.4
    assert e4.plant.delay_s == 0.01 and e4.plant.rate_limit_dps == 100.0
    # our additions (not in the text): β̇ limit of the position level, ruddervator differential
    assert e2.position.output_rate_limit_dps == (0.0, 2.0)
    assert e2.velocity.ruddervator_differential_limit_deg == 28.28


def test_perturbed_model_uses_table_5_1_with_20_percent_floor():
    from ghv_ros.models.ghv.assumed_model import perturbation_bounds
    cfg = e1_config(seed=3)
    _, nominal = build_assumed(type(cfg)(**{**cfg.__dict__, "uncertainty_seed": None}))
    _, pert = build_assumed(cfg)
    a, b = nominal.coeffs.scalar_items(), pert.coeffs.scalar_items()
    bounds = perturbation_bounds(nominal.coeffs)
    for k, half_width in bounds.items():
        if not k.startswith("I"):
            assert half_width >= 0.2 * abs(a[k]) - 1e-15          # "at least 20 %"
        assert abs(b[k] - a[k]) <= half_width + 1e-15
    moved = [abs(b[k] - a[k]) / abs(a[k]) for k in ("CL1", "Cm1", "Cn1", "Cl1")]
    assert max(moved) > 0.1                                       # a real perturbation
    _, again = build_assumed(cfg)
    assert again.coeffs.scalar_items() == b                       # seeded: reproducible


def test_position_level_minimum_norm_rates_have_no_stability_roll():
    """φ is not fed back: the pseudo-inverse of C gp gives p cos α + r sin α = 0 (1.51)."""
    cfg = e1_config()
    tr, assumed = build_assumed(cfg)
    comp = PositionNdiComponent(PositionNdiConfig(law="tracking"), assumed)
    x = tr.x.copy()
    out = None
    for k in range(5):
        out = comp.step(0.01 * k, x, [x[5] + 2 * D2R, 1.0 * D2R], False, throttle=tr.u[4])
    p, q, r = out.body_rate_cmd
    a = x[5]
    assert abs(p * math.cos(a) + r * math.sin(a)) < 1e-12
    assert q > 0.0 and abs(r) > 0.0


def test_direction_preserving_allocation_keeps_limits_and_ratio():
    est = AdaptiveEstimates(1, 3, 4, np.eye(1) * 1e-9, 1.0, gamma_lambda=None)
    law = DirectionPreservingTrackingNDI(np.eye(3), 7.5 * np.eye(3), ReferenceModel(-10 * np.eye(3),
                             10 * np.eye(3), 0.01), est, 0.01, limit=30 * D2R)
    g = np.array([[-1.0, 1.0, -1.2, 1.2], [-80.0, -80.0, -56.0, -56.0], [0.2, -0.2, 1.5, -1.5]])
    f_hat = np.zeros(3)
    u = law.step([0.0, 0.0, 2.0], np.zeros(3), f_hat, g, np.zeros(1))   # huge yaw demand
    assert np.all(np.abs(u) <= 30 * D2R + 1e-12)
    assert 0.0 < law.scale < 1.0
    acc = g @ u
    assert abs(acc[1]) < 1e-9 * np.abs(acc).max()                        # no spurious pitch
    assert acc[2] > 0.0


def test_direction_preserving_allocation_keeps_the_ruddervator_differential_limit():
    """|δt,r − δt,l| ≤ differential_limit with the demanded ṗ : q̇ : ṙ ratio kept; the extra
    limit scales the yaw demand back further than the ±30 deg limits alone."""
    g = np.array([[-1.0, 1.0, -1.2, 1.2], [-80.0, -80.0, -56.0, -56.0], [0.2, -0.2, 1.5, -1.5]])

    def make(diff):
        est = AdaptiveEstimates(1, 3, 4, np.eye(1) * 1e-9, 1.0, gamma_lambda=None)
        ref = ReferenceModel(-10 * np.eye(3), 10 * np.eye(3), 0.01)
        return DirectionPreservingTrackingNDI(np.eye(3), 7.5 * np.eye(3), ref, est, 0.01,
                                              limit=30 * D2R, differential_limit=diff)

    free, lim = make(None), make(20 * D2R)
    u_free = free.step([0.0, 0.0, 2.0], np.zeros(3), np.zeros(3), g, np.zeros(1))
    u = lim.step([0.0, 0.0, 2.0], np.zeros(3), np.zeros(3), g, np.zeros(1))
    assert abs(u_free[2] - u_free[3]) > 20 * D2R                  # the case needs the limit
    assert abs(u[2] - u[3]) <= 20 * D2R + 1e-12
    assert np.all(np.abs(u) <= 30 * D2R + 1e-12)
    assert 0.0 < lim.scale < free.scale
    acc = g @ u
    assert abs(acc[1]) < 1e-9 * np.abs(acc).max() and acc[2] > 0.0
    # a rate-holding part outside the limits: clipped, the pair moved about its mean
    held = lim._clip(np.array([0.1, -0.1, 0.5, -0.4]))
    assert held[2] - held[3] == pytest.approx(20 * D2R)
    assert held[2] + held[3] == pytest.approx(0.1)
    with pytest.raises(ValueError, match="m = 4"):
        DirectionPreservingTrackingNDI(np.eye(3), 7.5 * np.eye(3),
                                       ReferenceModel(-10 * np.eye(3), 10 * np.eye(3), 0.01),
                                       AdaptiveEstimates(1, 3, 3, np.eye(1), 1.0), 0.01,
                                       limit=0.5, differential_limit=0.3)
    with pytest.raises(ValueError, match="ruddervator_differential_limit_deg"):
        VelocityNdiConfig(ruddervator_differential_limit_deg=61.0)


def test_direction_preserving_law_equals_printed_law_inside_limits():
    """λ = 1: the same u, Ŵ and δΛ̂ as TrackingNDI (1.9), (1.14)-(1.15)."""
    from ghv_ros.control.tracking_ndi import TrackingNDI
    rng = np.random.default_rng(0)
    g = np.array([[-1.0, 1.0, -1.2, 1.2], [-8.0, -8.0, -5.6, -5.6], [0.2, -0.2, 1.5, -1.5]])

    def make(cls, **kw):
        est = AdaptiveEstimates(4, 3, 4, 1e-2 * np.eye(4), 1.0, gamma_lambda=1e-2 * np.eye(4),
                                dlambda_bound=0.24, dlambda0=0.1 * np.eye(4))
        ref = ReferenceModel(-10 * np.eye(3), 10 * np.eye(3), 0.01)
        return cls(np.eye(3), 7.5 * np.eye(3), ref, est, 0.01, **kw)

    a, b = make(TrackingNDI), make(DirectionPreservingTrackingNDI, limit=30 * D2R)
    for _ in range(20):
        x, f, bb, r = (0.01 * rng.standard_normal(3), 0.05 * rng.standard_normal(3),
                       rng.standard_normal(4), 0.02 * rng.standard_normal(3))
        ua, ub = a.step(r, x, f, g, bb), b.step(r, x, f, g, bb)
        assert b.scale == 1.0
        np.testing.assert_allclose(ub, ua, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(b.estimates.W_hat, a.estimates.W_hat, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(b.estimates.dLambda_hat, a.estimates.dLambda_hat, rtol=1e-12)


# ---------------------------------------------------------------------------------------------
# E1: tracking NDI on both levels
# ---------------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def e1():
    return run(e1_config(seed=2))


def test_e1_tracks_alpha_then_beta_doublet(e1):
    r = e1
    e_alpha = np.degrees(np.abs(r.diagnostics["position/tracking_error"][:, 0]))
    e_beta = np.degrees(np.abs(r.diagnostics["position/tracking_error"][:, 1]))
    # α doublet: at the end of each 4-s half α is at the command (trim ± 4 deg) within 0.5 deg.
    for t_end, sign in ((4.99, 1.0), (8.99, -1.0)):
        k = int(round(t_end / 0.01))
        assert abs(r.alpha_deg[k] - (np.degrees(r.alpha_trim_rad) + sign * 4.0)) < 0.5
    assert np.sqrt(np.mean(e_alpha[_window(r, 1.0, 10.0)] ** 2)) < 1.0
    # β doublet (+2 on [11, 15), −2 on [15, 19)): β follows its reference model.
    for t_end, sign in ((14.99, 1.0), (18.99, -1.0)):
        k = int(round(t_end / 0.01))
        assert abs(r.beta_deg[k] - sign * 2.0) < 0.3
    assert np.sqrt(np.mean(e_beta[_window(r, 11.0, 21.0)] ** 2)) < 0.5
    # The +2 -> -2 deg switch saturates the surfaces on this truth model (the yaw demand of
    # the printed gains exceeds ±30 deg); the transient stays bounded and dies out.
    assert e_beta.max() < 2.0
    k_end = r.t.size - 1
    assert abs(r.alpha_deg[k_end] - np.degrees(r.alpha_trim_rad)) < 0.5
    assert abs(r.beta_deg[k_end]) < 0.3
    assert _max_actuator_deg(r) <= 30.0 + 1e-9
    assert np.all(r.diagnostics["velocity/euler_loop_gain"] < 2.0)


# ---------------------------------------------------------------------------------------------
# E2/E3: 10 deg α doublet (the α constraint αmin = −4 deg, δ = 0.5 deg)
# ---------------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def alpha10():
    return {law: run(f(law, "alpha", 10.0, t_final_s=13.0))
            for law, f in (("tracking", e2_config), ("smsc", e2_config), ("bfsc", e3_config))}


def test_state_constraints_hold_alpha_where_tracking_is_stopped_by_the_surfaces(alpha10):
    """10 deg α doublet: the reference model goes to α_trim − 10 ≈ −7.5 deg on the negative half.

    Changed expectation (c.g. at the moment reference): the tracking law no longer reaches
    αmin − δα = −4.5 deg. At α ≈ −4.47 deg the moment balance takes +30 deg of surface (the
    database's pitch moment at negative α), so the unconstrained law is stopped there by the
    surface limits (measured: α ≥ −4.47 deg, the velocity level's unlimited command beyond
    30 deg for 2.4 s of [8, 11) s). What still tells the laws apart: the tracking law violates
    αmin = −4 deg and sits at the authority floor with saturated surfaces; SMSC holds
    yth = αmin − δα within 2 εth (α ≥ −4.42 deg); BFSC holds α by its bounding function with
    margin (α ≥ −4.23 deg) and almost no saturation (0.05 s)."""
    trk, smsc, bfsc = alpha10["tracking"], alpha10["smsc"], alpha10["bfsc"]
    lo = -4.0 - 0.5                      # αmin − δα
    neg = _window(trk, 8.0, 11.0)
    saturated = {law: 0.01 * np.sum(r.diagnostics["velocity/saturated"][neg] > 0.5)
                 for law, r in alpha10.items()}
    # tracking: below αmin = −4 deg for over 2 s, down to the authority floor, surfaces saturated
    assert np.sum(trk.alpha_deg < -4.0) * 0.01 > 2.0
    assert trk.alpha_deg.min() < -4.4
    assert saturated["tracking"] > 2.0
    # the reference is far outside the box: all three laws leave a large error to it
    k = int(round(10.99 / 0.01))
    for r in (trk, smsc, bfsc):
        assert np.degrees(r.diagnostics["position/tracking_error"][k, 0]) < -2.5
    # SMSC tracks yth = αmin − δ inside a boundary layer εth = 0.05 deg (2.18)-(2.19).
    assert smsc.alpha_deg.min() > lo - 2 * 0.05
    assert smsc.diagnostics["position/modulation"][neg, 0].max() == 1.0
    # BFSC: inside [−4.5, 13.5] with more margin than SMSC and tracking (3.6.2), F′ > 0,
    # held by the law rather than by the surface limits.
    assert bfsc.alpha_deg.min() > lo
    assert bfsc.alpha_deg.min() > smsc.alpha_deg.min() + 0.1
    assert bfsc.alpha_deg.min() > trk.alpha_deg.min() + 0.2
    assert bfsc.diagnostics["position/f_prime"][neg, 0].max() > 0.0
    assert saturated["bfsc"] < 0.2
    for r in (trk, smsc, bfsc):
        assert r.alpha_deg.max() < 13.0 + 0.5
        assert _max_actuator_deg(r) <= 30.0 + 1e-9
        assert np.all(np.isfinite(r.x))
    # Positive half (trim + 10 ≈ 12.4 deg < αmax): all three laws track it alike.
    k = int(round(5.99 / 0.01))
    for r in (smsc, bfsc):
        assert abs(r.alpha_deg[k] - trk.alpha_deg[k]) < 0.5


@pytest.fixture(scope="module")
def beta6():
    """6 deg β doublet: BFSC as printed, BFSC with the β band widened (same Y), SMSC."""
    base = e3_config("bfsc", "beta", 6.0)
    wide = replace(base, position=replace(base.position, constraints_deg=WIDE_BETA_BAND))
    return {"bfsc": run(base), "bfsc_wide": run(wide), "smsc": run(e2_config("smsc", "beta", 6.0))}


#: [αmax αmin δα βmax βmin δβ] deg with the β transition band widened from 0.5 to 1.5 deg and
#: βmax lowered to 3 deg, so that Y = βmax + δβ = ±4.5 deg is unchanged. Not the text's (3.57):
#: used to show that the band's loop gain is the cause of the limit cycle.
WIDE_BETA_BAND = (13.0, -4.0, 0.5, 3.0, -3.0, 1.5)


def _dominant_hz(t, y, t0, t1):
    w = (t >= t0) & (t < t1)
    yy = y[w] - y[w].mean()
    p = np.abs(np.fft.rfft(yy))
    return float(np.fft.rfftfreq(yy.size, t[1] - t[0])[1 + np.argmax(p[1:])])


def test_bfsc_beta_limit_cycle_is_the_loop_gain_of_its_transition_band(beta6):
    """Why BFSC is not smoother than SMSC on the β doublets (section 3.6.1 says it is).

    The law is (3.16) as printed; in the band [4, 4.5] deg it presents the output feedback gain
    g = Kβ + (ẏm + Kβ ym) ∂F′*/∂β (``BFSC.loop_gain``), 35-41 1/s in the hold of the 6 deg
    doublet with Kβ = 2, ρβ = 3, δβ = 0.5 deg. The inner loop cannot carry that: the plain
    tracking law with Kβ = 40 and β held at 4.2 deg limit-cycles exactly like BFSC (measured:
    0.61 vs 0.59 deg peak to peak, 1.29 vs 1.25 Hz, surfaces at ±30 deg), with Kβ = 16 it does
    not (0.01 deg). Widening the β band to δβ = 1.5 deg (βmax = 3, the same Y = ±4.5 deg) brings
    the band's gain to ≤ 14 1/s: no cycle (0.006 deg in the hold) and a surface activity of 776
    deg against SMSC's 1050 (BFSC as printed: 4159)."""
    bfsc, wide, smsc = beta6["bfsc"], beta6["bfsc_wide"], beta6["smsc"]
    hold = _window(bfsc, 5.0, 9.0)                       # β held at the + limit
    g = bfsc.diagnostics["position/loop_gain"][:, 1]
    assert g[hold].max() > 35.0 and np.all(g[~_window(bfsc, 3.0, 18.0)] == 2.0)
    ptp = np.ptp(bfsc.beta_deg[hold])
    f_cycle = _dominant_hz(bfsc.t, bfsc.beta_deg, 5.0, 9.0)
    assert 0.3 < ptp < 1.0 and 1.0 < f_cycle < 1.6
    # the same gain in a linear law on the same loop
    tr = e2_config("tracking", "beta", 6.0, t_final_s=14.0)
    cycles = {}
    for k_beta in (16.0, 40.0):
        r = run(replace(tr, beta_profile=Step(4.2 * D2R, 1.0),
                        position=replace(tr.position, k_diag=(1.0, k_beta))))
        w = _window(r, 7.0, 14.0)
        cycles[k_beta] = (np.ptp(r.beta_deg[w]), _dominant_hz(r.t, r.beta_deg, 7.0, 14.0),
                          np.degrees(np.abs(r.surfaces_cmd[w]).max()))
    assert cycles[16.0][0] < 0.05
    ptp40, f40, surf40 = cycles[40.0]
    assert abs(ptp40 - ptp) < 0.2 and abs(f40 - f_cycle) < 0.3 and surf40 > 29.9
    # a wider band, lower gain: smooth, and smoother than SMSC, inside Y
    g_wide = wide.diagnostics["position/loop_gain"][:, 1]
    assert g_wide.max() < 20.0
    assert np.ptp(wide.beta_deg[hold]) < 0.05
    assert wide.surface_activity()[0] < smsc.surface_activity()[0] < bfsc.surface_activity()[0]
    assert np.abs(wide.beta_deg).max() < 4.5 and wide.beta_deg.max() > 3.0


def test_beta_doublets_need_the_beta_rate_and_ruddervator_differential_limits(beta6):
    """Why the β cases use the two additions (measured, seed 1, with the truth's equivalent
    rudder held at the fitted ±20 deg, aero.py "Deflection range").

    β̇ unlimited: the SMSC 10 deg β doublet asks for more yaw acceleration than the surfaces
    give; the lateral axes saturate and the loop departs (diverged at 4.7 s). Differential
    limit off (60 deg = 2 × 30): the differential beyond 28.3 deg adds no yaw, and BFSC's limit
    cycle in its transition band drives it there: the 6 deg doublet reaches β = −4.69 / +4.67
    deg against −4.34 / +4.35 deg with the limit."""
    base = e2_config("smsc", "beta", 10.0, t_final_s=12.0)
    with pytest.raises(DivergedError):
        run(replace(base, position=replace(base.position, output_rate_limit_dps=(0.0, 0.0))))
    base = e3_config("bfsc", "beta", 6.0)
    limited = beta6["bfsc"]
    wide = run(replace(base, velocity=replace(base.velocity, ruddervator_differential_limit_deg=60.0)))
    assert np.abs(limited.beta_deg).max() < 4.5
    assert np.abs(wide.beta_deg).max() > np.abs(limited.beta_deg).max() + 0.2
    d = np.degrees(wide.surfaces_cmd[:, 2] - wide.surfaces_cmd[:, 3])
    assert np.abs(d).max() > 28.3


# ---------------------------------------------------------------------------------------------
# E4: BFSC with the inlet unstart model
# ---------------------------------------------------------------------------------------------

def _ellipse_max(r):
    um = InletUnstartModel()
    return max(um.ellipse_value(6.0, a, b) for a, b in zip(r.x[:, 5], r.x[:, 4]))


@pytest.fixture(scope="module")
def e4_prevention():
    return run(e4_config(recovery=False, t_final_s=14.0))


def test_e4_prevention_no_unstart(e4_prevention):
    """Hold point α ≈ −3.4, β = 2.5 deg (outer-ellipse value 0.81); the −5e6 lbf·ft pitch-moment
    pulse at 10.8 s (our equivalent, see ``e4_config``) brings it to 0.94, no unstart."""
    r = e4_prevention
    assert not r.unstarted.any()
    assert 0.9 < _ellipse_max(r) < 1.0          # near the outer ellipse, never outside it
    assert r.alpha_deg.min() > -4.5             # inside the BFSC box
    assert abs(r.beta_deg[int(round(10.0 / 0.01))] - 2.5) < 0.1
    assert _max_actuator_deg(r) <= 30.0 + 1e-9


@pytest.fixture(scope="module")
def e4_text_force():
    return run(e4_config(recovery=True, disturbance_lbf=2500.0, disturbance_axis="z",
                         disturbance_kind="force", t_final_s=14.0))


def test_e4_text_disturbance_is_too_small_for_this_vehicle(e4_text_force):
    """2500 lbf at the c.g. of a 200,000 lb vehicle: Δα̇ = F/(m VT) ≈ 7e-5 rad/s - no unstart
    (documented deviation; the E4 runs use pitch-moment pulses)."""
    r = e4_text_force
    assert not r.unstarted.any()
    undisturbed = run(replace(e4_config(recovery=True, disturbance_lbf=0.0, t_final_s=14.0)))
    assert np.abs(r.alpha_deg - undisturbed.alpha_deg).max() < 0.05


@pytest.fixture(scope="module")
def e4_recovery():
    return run(e4_config(recovery=True, t_final_s=17.0))


def test_e4_recovery_unstart_restart_and_resume(e4_recovery):
    """Unstart forced by the −1e7 ft·lbf pitch-moment pulse (10.8 s, 1 s) in place of the
    text's force (see above): unstart at 11.00 s, recovery bounding functions, restart at
    12.08 s (1.08 s; the text: 0.83 s), tracking resumes. Measured: the recovery set pushes α
    up to +0.04 deg; back on the nominal set α returns to the held −3.4 deg with Kα = 1 and
    the model error of the faster, descending flight (VT +150 ft/s): error 0.8 deg at 14.5 s,
    0.2 deg at 17 s."""
    r = e4_recovery
    s = r.summary()
    assert s["unstart_time_s"] is not None and 10.8 <= s["unstart_time_s"] < 11.5
    assert s["restart_time_s"] is not None
    assert 0.5 < s["restart_time_s"] - s["unstart_time_s"] < 1.5
    uns = r.unstarted
    # The recovery bounding functions are in force exactly while unstarted.
    assert np.array_equal(r.diagnostics["position/recovery_active"] > 0.5, uns)
    # After the restart the inlet stays started and α, β track the reference model again.
    k_restart = int(round(s["restart_time_s"] / 0.01))
    assert not uns[k_restart:].any()
    e = np.degrees(np.abs(r.diagnostics["position/tracking_error"]))
    assert e[_window(r, 14.5, 17.0), 0].max() < 1.0
    assert e[_window(r, 16.5, 17.0), 0].max() < 0.3          # converging
    assert e[_window(r, 16.5, 17.0), 0].max() < 0.5 * e[_window(r, 14.5, 15.0), 0].max()
    assert e[_window(r, 14.5, 17.0), 1].max() < 0.1          # β held at 2.5 deg
    assert _max_actuator_deg(r) <= 30.0 + 1e-9


@pytest.fixture(scope="module")
def e4_forced():
    """Inlet switched to unstarted at 10.8 s at the E4 hold point (α ≈ −3.4, β ≈ 2.5 deg), no
    disturbance: isolates what the recovery bounding functions do (section 3.7.2)."""
    base = e4_config(recovery=True, disturbance_lbf=0.0, t_final_s=14.0)
    rec = run(replace(base, forced_unstart_s=10.8))
    nom = run(replace(base, forced_unstart_s=10.8,
                      position=replace(base.position, recovery=False)))
    return rec, nom


def test_e4_recovery_functions_drive_toward_the_recovery_box(e4_forced):
    rec, nom = e4_forced
    late = _window(rec, 13.0, 14.0)
    assert rec.unstarted[late].all() and nom.unstarted[late].all()
    # Recovery set (3.58): α* ∈ [−1, 3.4] deg, β* ∈ [−1, 1] deg, δ* = 0.5 deg. BFSC settles at
    # y = ym/(1 + F′(y)) (ẏm = 0 in (3.16)), inside the transition bands [−1.5, −1], [1, 1.5]
    # (measured α −1.8 to −1.5, |β| ≤ 1.25 deg).
    assert np.all(rec.alpha_deg[late] > -2.2) and np.all(np.abs(rec.beta_deg[late]) < 1.5)
    # With the nominal set only, the state stays at the hold point outside the recovery box.
    assert np.all(nom.alpha_deg[late] < -3.2) and np.all(nom.beta_deg[late] > 2.4)
    assert np.all(rec.diagnostics["position/recovery_active"][late] == 1.0)
    assert np.all(nom.diagnostics["position/recovery_active"][late] == 0.0)
    assert _max_actuator_deg(rec) <= 30.0 + 1e-9
