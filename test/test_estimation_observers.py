"""Nonlinear observers of sections 4.4 and 5.4: gains of Appendix D, HO check, equations."""

import math

import numpy as np
import pytest

from ghv_ros.estimation.longitudinal_observer import (LongitudinalObserver,
                                                      LongitudinalObserverConfig,
                                                      PitchControllerTerms)
from ghv_ros.estimation.observer_gains import D1_GAINS, d2_gains, n_rk4_substeps
from ghv_ros.estimation.six_dof_observer import (RateControllerTerms, SixDofObserver,
                                                 SixDofObserverConfig)
from ghv_ros.estimation.truth import TruthEstimator
from ghv_ros.models.ghv.assumed_model import AssumedModelLongitudinal, assumed_models_at_trim

D2R = math.pi / 180.0


@pytest.fixture(scope="module")
def trim_models():
    tr, m6, ml, _ = assumed_models_at_trim()
    return tr, m6, ml


def _meas(x12):
    names = ("airspeed", "phi", "theta", "psi", "beta", "alpha", "p", "q", "r", None, None,
             "altitude")
    return {n: float(x12[i]) for i, n in enumerate(names) if n}


def test_appendix_d1_matrix_is_reproduced(trim_models):
    tr, _, ml = trim_models
    obs = LongitudinalObserver(LongitudinalObserverConfig(gains="D1"), ml)
    ho = obs.error_matrix(tr.x[0], tr.x[11])
    # Appendix D.1, entries that do not depend on the model
    printed = {(0, 0): -15, (0, 1): -0.01, (0, 3): 0, (1, 0): -1e-4, (1, 1): -20,
               (1, 2): 0, (1, 3): 0, (2, 0): -0.001, (2, 1): -0.5, (2, 3): 0.25,
               (3, 0): -5e-5, (3, 1): -0.1, (3, 3): -10}
    for (i, j), v in printed.items():
        assert ho[i, j] == pytest.approx(v, abs=1e-15)
    c = ml.coeffs
    qbar, _ = ml.known.condition(tr.x[0], tr.x[11])
    qs = qbar * ml.known.vehicle.S_ft2
    m = ml.known.vehicle.mass_slug
    assert ho[0, 2] == pytest.approx(-qs / m * c.CD[1])
    assert ho[2, 2] == pytest.approx(-qs / (m * tr.x[0]) * c.CL[1])
    assert ho[3, 2] == pytest.approx(qs * ml.known.vehicle.c_ft / c.Iy * c.Cm[1])


def test_printed_gains_hurwitz_here_and_the_default(trim_models):
    """With the c.g. at the moment reference centre the fitted Ĉm1 < 0 and Ĉn1 > 0 (measured
    −0.063 and +0.035 per rad; they were +0.0185 and < 0 with the 12 ft aft c.g., when the
    printed D.1/D.2 couplings had the destabilising sign). HO of (4.91)/(5.93) at the Mach 6
    trim is now Hurwitz with the printed gains (measured max Re λ −0.238 and −0.226 1/s), so
    they are the default; the sign-adapted gains equal them here."""
    tr, m6, ml = trim_models
    assert ml.coeffs.Cm[1] == pytest.approx(-0.063, abs=0.003)
    assert m6.coeffs.Cn[1] == pytest.approx(0.035, abs=0.003)
    assert LongitudinalObserverConfig().gains == "D1" and SixDofObserverConfig().gains == "D2"
    meas = _meas(tr.x)
    out = LongitudinalObserver(LongitudinalObserverConfig(alpha0_rad=tr.x[5]), ml).step(
        0.0, meas, tr.u)
    assert out.diagnostics["HO_hurwitz"] == 1.0
    assert out.diagnostics["HO_max_real_eig"] == pytest.approx(-0.238, abs=0.01)
    out = SixDofObserver(SixDofObserverConfig(xa0_rad=(0.0, tr.x[5])), m6).step(0.0, meas,
                                                                                tr.u)
    assert out.diagnostics["HO_hurwitz"] == 1.0
    assert out.diagnostics["HO_max_real_eig"] == pytest.approx(-0.226, abs=0.01)
    adapted = LongitudinalObserver(LongitudinalObserverConfig(gains="D1_sign_adapted"), ml)
    np.testing.assert_array_equal(adapted.gains, D1_GAINS)
    cfg = SixDofObserverConfig(gains="D2_sign_adapted", xa0_rad=(0.0, tr.x[5]))
    np.testing.assert_allclose(SixDofObserver(cfg, m6).gains, d2_gains(), atol=1e-12)


def test_sign_adaptation_still_fixes_a_destabilising_coupling(trim_models):
    """A model with Ĉm1 = +0.1 per rad (statically unstable; the rest of this model's lift
    decay −ĈL1 q̄S/(m VT) ≈ −0.12 1/s keeps the printed D.1 Hurwitz up to Ĉm1 ≈ +0.07,
    measured: −0.086 1/s at +0.0185, +0.062 1/s at +0.1): the printed D.1 gives a positive
    eigenvalue, reported not raised; the adapted gains flip only the α̃-q̃ entry and are
    Hurwitz (−0.31 1/s)."""
    tr, _, ml = trim_models
    unstable = AssumedModelLongitudinal(ml.coeffs.with_scalars({"Cm1": 0.1}),
                                        ml.known.vehicle)
    meas = _meas(tr.x)
    out = LongitudinalObserver(LongitudinalObserverConfig(gains="D1", alpha0_rad=tr.x[5]),
                               unstable).step(0.0, meas, tr.u)
    assert out.diagnostics["HO_hurwitz"] == 0.0 and out.diagnostics["HO_max_real_eig"] > 0.0
    obs = LongitudinalObserver(LongitudinalObserverConfig(gains="D1_sign_adapted",
                                                          alpha0_rad=tr.x[5]), unstable)
    out = obs.step(0.0, meas, tr.u)
    assert out.diagnostics["HO_hurwitz"] == 1.0
    assert [tuple(i) for i in np.argwhere(obs.gains != D1_GAINS)] == [(2, 2)]


def test_d2_gain_blocks():
    h = d2_gains()
    assert h[0, 0] == 15 and list(h[0, 1:4]) == [1e-4, 1e-2, 1e-4]
    np.testing.assert_array_equal(np.diag(h[1:4, 1:4]), [10, 20, 10])
    np.testing.assert_array_equal(np.diag(h[6:9, 4:7]), [20, 10, 20])
    assert h[5, 5] == 0.75 and h[4, 6] == 0.01 and h[5, 0] == 1e-3 and h[7, 0] == 5e-5
    np.testing.assert_array_equal(D1_GAINS[:, 2], [0.0, 1.0, 0.75, 10.0])


def test_pitch_rate_prediction_4_86_equals_model_form_under_law_4_48(trim_models):
    """(4.86) with the controller's signals = f̂q + ĝq u when u is the law (4.48), ν = 0."""
    tr, _, ml = trim_models
    obs = LongitudinalObserver(LongitudinalObserverConfig(alpha0_rad=tr.x[5] + 0.01), ml)
    y = np.array([tr.x[0] + 3.0, tr.x[2] + 0.01, 0.02])
    z = np.array([tr.x[0], tr.x[2], tr.x[5] + 0.01, 0.015, 0.05])
    h, thr = tr.x[11], tr.u[4]
    _, (_, _, _, _, k_q1, _) = obs._rhs(z, y, tr.u[:4], thr, h, None, 0.0, 0.0)
    ctrl = PitchControllerTerms(qm_dot=0.3, e_q=0.01, e_theta=-0.02, k_q=20.0)
    xc = np.array([y[0], y[1], z[2], y[2], h])
    gq = ml.g_q(xc)
    v = ctrl.qm_dot + (ctrl.k_q + k_q1) * ctrl.e_q + ctrl.e_theta - ml.f_q(xc, thr)
    u = gq * v / (gq @ gq)  # ĝq⁺ [...] of (4.48)
    d_model, _ = obs._rhs(z, y, u, thr, h, None, 0.0, 0.0)
    d_ctrl, _ = obs._rhs(z, y, u, thr, h, ctrl, 0.0, 0.0)
    np.testing.assert_allclose(d_model, d_ctrl, rtol=1e-10, atol=1e-12)


def test_rate_prediction_5_87_equals_model_form_under_law_5_41(trim_models):
    tr, m6, _ = trim_models
    obs = SixDofObserver(SixDofObserverConfig(xa0_rad=(0.002, tr.x[5] + 0.01)), m6)
    y = np.array([tr.x[0] + 2.0, 0.1, tr.x[2], 0.0, 0.01, 0.02, -0.01])
    z = np.r_[tr.x[0], 0.1, tr.x[2], 0.0, 0.002, tr.x[5] + 0.01, 0.012, 0.018, -0.011,
              0.1, 0.1]
    h, thr = tr.x[11], tr.u[4]
    _, (_, _, _, _, k_r1, xc) = obs._rhs(z, y, tr.u[:4], thr, h, None, np.zeros(3),
                                         np.zeros(3))
    ctrl = RateControllerTerms(np.array([0.1, -0.2, 0.05]), np.array([0.01, 0.0, -0.01]),
                               np.array([0.001, 0.002, 0.0]), 15.0 * np.eye(3))
    fv, gv = m6.velocity_level(xc, thr)
    v = ctrl.xr_m_dot + (ctrl.k_r + k_r1 * np.eye(3)) @ ctrl.e_r + ctrl.e_phi - fv
    u = np.linalg.pinv(gv) @ v  # (5.41) with ν = 0
    d_model, _ = obs._rhs(z, y, u, thr, h, None, np.zeros(3), np.zeros(3))
    d_ctrl, _ = obs._rhs(z, y, u, thr, h, ctrl, np.zeros(3), np.zeros(3))
    np.testing.assert_allclose(d_model, d_ctrl, rtol=1e-9, atol=1e-12)


def test_time_varying_gains_4_113_to_4_115(trim_models):
    tr, _, ml = trim_models
    meas = _meas(tr.x)
    for gamma in (0.0, 0.01, 0.05):
        obs = LongitudinalObserver(LongitudinalObserverConfig(gamma=gamma,
                                                              alpha0_rad=tr.x[5]), ml)
        d = obs.step(0.0, meas, tr.u).diagnostics
        assert d["H_vt1"] == pytest.approx(-gamma * d["eta_bar_vt"] ** 2)
        assert d["H_q1"] == pytest.approx(-2.5 * gamma * d["eta_bar_q"] ** 2)
        assert d["K_q1"] == pytest.approx(5.0 * gamma * d["eta_bar_q"] ** 2)
        # (4.98): a(0) = |α̂(0)| + α̃0,max
        assert d["alpha_bound_a_rad"] == pytest.approx(tr.x[5] + D2R)
    assert d["eta_bar_vt"] > 0 and d["eta_bar_q"] > 0


def test_observer_at_trim_stays_at_trim_with_exact_model(trim_models):
    """Zero measurement and model error: the observer state is an equilibrium (to the fit
    residual of the assumed model)."""
    tr, _, ml = trim_models
    obs = LongitudinalObserver(LongitudinalObserverConfig(alpha0_rad=tr.x[5]), ml)
    meas = _meas(tr.x)
    for k in range(200):
        out = obs.step(0.01 * k, meas, tr.u)
    assert abs(out.x_hat[5] - tr.x[5]) < 0.02 * D2R
    assert abs(out.x_hat[0] - tr.x[0]) < 0.5


def test_validation_and_interface_errors(trim_models):
    tr, m6, ml = trim_models
    with pytest.raises(ValueError, match="gamma"):
        LongitudinalObserver(LongitudinalObserverConfig(gamma=-1.0), ml)
    with pytest.raises(ValueError, match="gains"):
        LongitudinalObserver(LongitudinalObserverConfig(gains=np.zeros((3, 3))), ml)
    with pytest.raises(ValueError, match="d_beta"):
        SixDofObserver(SixDofObserverConfig(d_beta=1.0), m6)
    with pytest.raises(ValueError, match="assumed"):
        SixDofObserver(SixDofObserverConfig(), ml)
    obs = LongitudinalObserver(LongitudinalObserverConfig(), ml)
    with pytest.raises(ValueError, match="first measurement"):
        obs.step(0.0, {"airspeed": 5000.0}, tr.u)
    with pytest.raises(ValueError, match="u_applied"):
        obs.step(0.0, _meas(tr.x), np.zeros(3))
    out = obs.step(0.0, _meas(tr.x), tr.u)
    assert out.std.shape == (0,) and out.innovation.shape == (3,)
    # Lateral states are filled from the measurement and flagged.
    assert out.diagnostics["passthrough_mask"][[0, 2, 5, 7]].sum() == 0.0
    assert out.diagnostics["passthrough_mask"][[1, 3, 4, 6, 8]].sum() == 5.0
    assert n_rk4_substeps(0.01, 1, 20.0) == 1 and n_rk4_substeps(0.01, 1, 950.0) == 10
    # A channel missing at a sample: no correction from it, NaN innovation, no exception.
    partial = dict(_meas(tr.x), q=math.nan)
    out = obs.step(0.01, partial, tr.u)
    assert math.isnan(out.innovation[2]) and np.all(np.isfinite(out.x_hat))
    obs6 = SixDofObserver(SixDofObserverConfig(xa0_rad=(0.0, tr.x[5])), m6)
    obs6.step(0.0, _meas(tr.x), tr.u)
    out = obs6.step(0.01, dict(_meas(tr.x), p=math.nan), tr.u)
    assert math.isnan(out.innovation[4]) and np.all(np.isfinite(out.x_hat))


def test_truth_pass_through(trim_models):
    tr, _, _ = trim_models
    est = TruthEstimator()
    x = tr.x.copy()
    x[9] = 1234.0
    out = est.step(0.0, _meas(tr.x), tr.u, truth_x=x)
    np.testing.assert_array_equal(out.x_hat, x)
    assert out.diagnostics["from_truth_state"] == 1.0
    out = est.step(0.01, _meas(tr.x), tr.u)
    np.testing.assert_allclose(out.x_hat[:9], tr.x[:9])
    assert out.x_hat[9] == 0.0
    with pytest.raises(ValueError, match="alpha"):
        est.step(0.02, {k: v for k, v in _meas(tr.x).items() if k != "alpha"}, tr.u)
