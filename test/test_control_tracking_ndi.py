"""Baseline tracking NDI adaptive law (1.9)-(1.15) on toy plants written here.

Toy plant: ẋ = f(x) + gΛu, y = Cx with f unknown through Cf̂ − Cf = Wᵀb(x) (1.11) and Λ ≠ I.
"""

import numpy as np
import pytest

from ghv_ros.control.adaptive_estimates import AdaptiveEstimates
from ghv_ros.control.reference_model import ReferenceModel
from ghv_ros.control.tracking_ndi import TrackingNDI
from ghv_ros.models.integrators import rk4_step

LAM = np.array([[0.8, 0.05], [0.0, 1.2]])
W_TRUE = np.array([[0.5, 0.1], [0.2, -0.3], [0.1, 0.0], [0.0, 0.4], [0.02, -0.01]])
G = np.eye(2)


def basis(x):
    return np.array([x[0], x[1], np.sin(x[0]), x[0] * x[1], 1.0])


def f_hat(x):
    return np.array([-0.5 * x[0] + 0.3 * x[1], 0.4 * x[0] - 1.0 * x[1]])


def f_true(x):
    return f_hat(x) - W_TRUE.T @ basis(x)          # so that C f̂ − C f = Wᵀ b  (1.11)


def plant(t, x, u):
    return f_true(x) + G @ LAM @ u


def make_law(T, gamma_w=5.0, gamma_l=0.5, w0=None, dl0=None):
    ref = ReferenceModel(-np.eye(2), np.eye(2), T)
    est = AdaptiveEstimates(5, 2, 2, gamma_w * np.eye(5), 2.0, gamma_lambda=gamma_l * np.eye(2),
                            dlambda_bound=0.45, w0=w0, dlambda0=dl0)
    return TrackingNDI(np.eye(2), np.diag([1.0, 4.0]), ref, est, T)


def simulate(law, r_fn, tf, T):
    x, t, E, X = np.zeros(2), 0.0, [], []
    for _ in range(int(round(tf / T))):
        u = law.step(r_fn(t), x, f_hat(x), G, basis(x))
        E.append(law.last["e"].copy())
        X.append(x.copy())
        x = rk4_step(plant, t, x, u, T)
        t += T
    return np.array(E), np.array(X)


def square(t):
    return np.deg2rad([3.0, 2.0]) * (1.0 if (t % 20.0) < 10.0 else -1.0)


def test_exact_parameters_give_the_error_dynamics_1_13():
    """With Ŵ = W and Λ̂ = Λ the command makes ẏ = ẏm + K e exactly (ė = −Ke): this fixes
    the sign of ν (the printed '−ν' of (1.9) would give ė = −Ke + 2Wᵀb)."""
    law = make_law(0.01, gamma_w=1e-12, gamma_l=1e-12, w0=W_TRUE, dl0=LAM - np.eye(2))
    rng = np.random.default_rng(0)
    for _ in range(20):
        x = rng.normal(size=2) * 0.1
        r = rng.normal(size=2) * 0.1
        u = law.step(r, x, f_hat(x), G, basis(x))
        L = law.last
        ydot = f_true(x) + G @ LAM @ u
        np.testing.assert_allclose(ydot, L["ymdot"] + law.K @ L["e"], atol=1e-12)


def test_tracks_reference_with_unknown_f_and_lambda():
    T = 0.01
    law = make_law(T, gamma_w=20.0, gamma_l=2.0)
    E, _ = simulate(law, square, 40.0, T)
    hold = np.abs(E[3500:4000]).max(axis=0)         # 5-10 s after the switch at 30 s
    switch = np.abs(E[3000:4000]).max(axis=0)       # including the switch transient
    frozen, _ = simulate(make_law(T, gamma_w=1e-12, gamma_l=1e-12), square, 40.0, T)
    assert np.all(hold < np.deg2rad(0.05))
    assert switch.max() < np.deg2rad(0.5)
    assert switch.max() < 0.5 * np.abs(frozen[3000:4000]).max()
    # adaptive state in its sets and Λ̂ invertible
    assert np.all(np.linalg.norm(law.estimates.W_hat, axis=0) <= 2.0 + 1e-12)
    assert np.all(np.linalg.norm(law.estimates.dLambda_hat, axis=0) <= 0.45 + 1e-12)
    assert abs(np.linalg.det(law.estimates.Lambda_hat)) > 0.1


def test_adaptation_beats_frozen_estimates():
    T = 0.01
    adaptive, _ = simulate(make_law(T), square, 30.0, T)
    frozen_law = make_law(T, gamma_w=1e-12, gamma_l=1e-12)
    frozen, _ = simulate(frozen_law, square, 30.0, T)
    assert np.abs(adaptive[-500:]).max() < 0.2 * np.abs(frozen[-500:]).max()


def test_pseudo_inverse_for_m_greater_than_p_position_level_shape():
    """Position level of section 1.4.1: x = [φ θ ψ α β], y = [α β], u = [pd qd rd], Λp = I3."""
    phi, theta, alpha, beta = 0.1, 0.05, 0.04, -0.02
    x = np.array([phi, theta, 0.0, alpha, beta])
    gp = np.array([
        [1.0, np.tan(theta) * np.sin(phi), np.tan(theta) * np.cos(phi)],
        [0.0, np.cos(phi), -np.sin(phi)],
        [0.0, np.sin(phi) / np.cos(theta), np.cos(phi) / np.cos(theta)],
        [np.sin(alpha), 0.0, -np.cos(alpha)],        # (1.51) as printed
        [-np.tan(beta) * np.cos(alpha), 1.0, -np.tan(beta) * np.sin(alpha)],
    ])
    C = np.zeros((2, 5))
    C[0, 3] = C[1, 4] = 1.0
    T = 0.01
    ref = ReferenceModel(-np.eye(2), np.eye(2), T)
    est = AdaptiveEstimates(5, 2, 3, 1e-4 * np.eye(5), 1.0, gamma_lambda=None)
    law = TrackingNDI(C, np.diag([1.0, 4.0]), ref, est, T)
    fp = np.array([0.0, 0.0, 0.0, 0.01, -0.02])
    b = np.ones(5)
    u = law.step(np.deg2rad([4.0, 0.0]), x, fp, gp, b)
    L = law.last
    v = L["ymdot"] - C @ fp + law.K @ L["e"] + L["nu"]
    np.testing.assert_allclose(C @ gp @ u, v, atol=1e-14)           # exact inversion
    A = C @ gp
    np.testing.assert_allclose(u, A.T @ np.linalg.solve(A @ A.T, v))  # minimum-norm (right) †
    np.testing.assert_array_equal(est.dLambda_hat, np.zeros((3, 3)))   # Λp known: not adapted


def test_validation_names_parameter():
    T = 0.01
    ref = ReferenceModel(-np.eye(2), np.eye(2), T)
    est = AdaptiveEstimates(5, 2, 2, np.eye(5), 1.0)
    with pytest.raises(ValueError, match="K"):
        TrackingNDI(np.eye(2), -np.eye(2), ref, est, T)
    with pytest.raises(ValueError, match="reference.dt"):
        TrackingNDI(np.eye(2), np.eye(2), ReferenceModel(-np.eye(2), np.eye(2), 0.02), est, T)
    with pytest.raises(ValueError, match="C"):
        TrackingNDI(np.zeros((2, 2)), np.eye(2), ref, est, T)
    law = TrackingNDI(np.eye(2), np.eye(2), ref, est, T)
    with pytest.raises(ValueError, match="g must have shape"):
        law.step([0, 0], [0, 0], [0, 0], np.eye(3), np.ones(5))


def test_velocity_level_shape_three_rates_four_surfaces():
    """Velocity level of section 1.4.1: xv = [p q r], four surfaces (m = 4 > ns = p = 3),
    ΓΛ,v = 1e-5·I4, Λ̂v(0) = 1.1·I4 (1.54), ΓW,v of (2.55), Kv = 7.5·I3 (2.54)."""
    T = 0.01
    rng = np.random.default_rng(5)
    gamma_wv = np.diag(np.r_[np.full(7, 1e-5), np.full(10, 1e-3)])
    est = AdaptiveEstimates(17, 3, 4, gamma_wv, 10.0, gamma_lambda=1e-5 * np.eye(4),
                            dlambda0=0.1 * np.eye(4))
    np.testing.assert_allclose(est.Lambda_hat, 1.1 * np.eye(4))
    law = TrackingNDI(np.eye(3), 7.5 * np.eye(3),
                      ReferenceModel(-10 * np.eye(3), 10 * np.eye(3), T), est, T)
    for _ in range(10):
        x, f, g, b = rng.normal(size=3), rng.normal(size=3), rng.normal(size=(3, 4)), rng.normal(size=17)
        lam_hat = est.Lambda_hat.copy()
        u = law.step(rng.normal(size=3), x, f, g, b)
        L = law.last
        np.testing.assert_allclose(g @ lam_hat @ u, L["ymdot"] - f + law.K @ L["e"] + L["nu"],
                                   atol=1e-12)


def test_euler_loop_gain_predicts_discrete_instability():
    """T·λmax(ΓW)·‖b‖² ≫ 2 (constant basis entry, ΓW = 500, T = 0.01) breaks the Euler update;
    the gain used in the tracking test is well below 2 and tracks."""
    T = 0.01
    x = np.deg2rad([3.0, 2.0])
    assert make_law(T, gamma_w=20.0).estimates.euler_loop_gain(basis(x), T) < 0.5
    bad = make_law(T, gamma_w=500.0, gamma_l=50.0)
    assert bad.estimates.euler_loop_gain(basis(x), T) > 4.0
    E, _ = simulate(bad, square, 40.0, T)
    good, _ = simulate(make_law(T, gamma_w=20.0, gamma_l=2.0), square, 40.0, T)
    assert np.abs(E[3000:]).max() > 10 * np.abs(good[3000:]).max()


def test_output_rate_limit_clips_the_desired_output_rate_only_where_it_is_exceeded():
    """``set_output_rate_limit``: the desired ẏd = v + C f̂ is clipped per output before the
    inversion (our addition, off by default); inside the limit the command is the law's."""
    x = np.array([0.02, -0.01])
    a, b = make_law(0.01), make_law(0.01)
    b.set_output_rate_limit([0.0, 0.05])          # output 1 unlimited, output 2 at 0.05 1/s
    r = np.deg2rad([10.0, 10.0])                  # large steps: ẏd ≈ r − ym + K e
    lam_hat = b.estimates.Lambda_hat.copy()       # the Λ̂ the command is computed with
    ua = a.step(r, x, f_hat(x), G, basis(x))
    ub = b.step(r, x, f_hat(x), G, basis(x))
    ydot_a = G @ lam_hat @ ua + f_hat(x)          # the rates the command asks for (C = I)
    ydot_b = G @ lam_hat @ ub + f_hat(x)
    assert ydot_a[1] > 0.05
    assert ydot_b[1] == pytest.approx(0.05)
    assert ydot_b[0] == pytest.approx(ydot_a[0])
    c = make_law(0.01)
    c.set_output_rate_limit([1.0, 1.0])           # far above the demand: unchanged
    np.testing.assert_allclose(c.step(r, x, f_hat(x), G, basis(x)), ua, rtol=1e-12)
    c.set_output_rate_limit(None)
    assert c.output_rate_limit is None
    for bad in ([0.1], [-0.1, 0.1], [np.nan, 0.1]):
        with pytest.raises(ValueError, match="output rate limit"):
            c.set_output_rate_limit(bad)
