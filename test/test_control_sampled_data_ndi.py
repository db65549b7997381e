"""Sampled-data NDI (7.13), (7.18), (7.31)-(7.34) and the sampler/ZOH comparison of E10/E11,
on toy plants written here.
"""

import numpy as np
import pytest

from ghv_ros.control.adaptive_estimates import AdaptiveEstimates
from ghv_ros.control.linear_multistep import ADAMS_BASHFORTH_2, EULER, method
from ghv_ros.control.reference_model import ReferenceModel
from ghv_ros.control.sampled_data_ndi import SampledDataNDI
from ghv_ros.control.tracking_ndi import TrackingNDI
from ghv_ros.control.zoh import SampleAndHold
from ghv_ros.models.integrators import rk4_step

# toy nonlinear plant: ẋ = f(x) + Λ g u, y = x
A_TRUE = np.array([[-2.0, 0.5], [-0.3, -1.0]])
A_HAT = np.array([[-1.5, 0.3], [-0.5, -1.2]])
LAM = np.diag([0.8, 1.3])
G = np.eye(2)


def basis(x):
    return np.array([x[0], x[1], x[0] * x[1]])


def f_true(x):
    return A_TRUE @ x + np.array([0.0, 0.3 * x[0] * x[1]])


def f_hat(x):
    return A_HAT @ x


def plant(t, x, u):
    return f_true(x) + LAM @ G @ u


def command(t):
    """p-doublet-like square wave on y1 and a step-and-hold on y2 (shape of E10)."""
    return np.array([0.3 * np.sign(np.sin(2 * np.pi * t / 8.0)), 0.2 if 3.0 < t < 12.0 else 0.0])


def run_sampled_data(T, lmm=ADAMS_BASHFORTH_2, tf=20.0, dt_sim=0.005):
    law = SampledDataNDI(np.eye(2), np.eye(2), [1.0, 1.0], 3, T, lmm)
    ref = ReferenceModel(-5 * np.eye(2), 5 * np.eye(2), T)      # y*_n = reference samples
    x, t, errs, thetas = np.zeros(2), 0.0, [], []
    for _ in range(int(round(tf / T))):
        r = command(t)
        y_star = ref.ym.copy()
        y_star_next = ref.Phi @ y_star + ref.Gamma_d @ r
        ref.step(r)
        u = law.step(x, f_hat(x), G, basis(x), y_star, y_star_next)
        errs.append(np.abs(x - y_star).max())
        thetas.append(np.linalg.norm(law.theta_hat))
        for _ in range(int(round(T / dt_sim))):
            x = rk4_step(plant, t, x, u, dt_sim)
            t += dt_sim
        if not np.all(np.isfinite(x)) or np.abs(x).max() > 1e3:
            return np.inf, np.array(thetas), law
    return max(errs[len(errs) // 2:]), np.array(thetas), law


def run_continuous_with_zoh(T, tf=20.0, dt_sim=0.005):
    ref = ReferenceModel(-5 * np.eye(2), 5 * np.eye(2), T)
    est = AdaptiveEstimates(3, 2, 2, np.eye(3), 5.0, gamma_lambda=0.1 * np.eye(2))
    law = TrackingNDI(np.eye(2), 7.5 * np.eye(2), ref, est, T)   # Kv of E2
    held = SampleAndHold(law.step, T, law_dt=law.dt)
    x, t, errs = np.zeros(2), 0.0, []
    for _ in range(int(round(tf / dt_sim))):
        u = held(t, command(t), x, f_hat(x), G, basis(x))
        errs.append(np.abs(law.last["e"]).max())
        x = rk4_step(plant, t, x, u, dt_sim)
        t += dt_sim
        if not np.all(np.isfinite(x)) or np.abs(x).max() > 1e3:
            return np.inf
    return max(errs[len(errs) // 2:])


def test_regressor_layout_matches_section_7_5_1():
    """AB2: φ = [vn, vn−1, yi(nT), Ge(nT), Ge((n−1)T), b(x(nT)), b(x((n−1)T))]."""
    ell = 16
    law = SampledDataNDI(np.eye(3), 10 * np.eye(3), [0.01, 1, 1], ell, 0.1)
    assert law.n_theta == 3 + 3 + 1 + 3 + 3 + 2 * ell
    th = law.theta_nominal[1]                 # output q
    np.testing.assert_allclose(th[0:3], [0, 1, 0])          # β0/β0 Λ̄_q, Λ̄ = I
    np.testing.assert_allclose(th[3:6], [0, -1 / 3, 0])     # β−1/β0 Λ̄_q
    assert th[6] == 1.0                                      # −α0 (coefficient of y_q(nT))
    np.testing.assert_allclose(th[7:13], th[0:6])            # Ge coefficients
    np.testing.assert_allclose(th[13:], 0.0)                 # βk W_qᵀ, W = 0 nominal


def test_pseudo_control_solves_7_31_exactly():
    law = SampledDataNDI(np.eye(2), np.eye(2), [1.0, 1.0], 3, 0.05)
    rng = np.random.default_rng(0)
    x = np.zeros(2)
    for n in range(30):
        ys, ysn = rng.normal(size=2) * 0.1, rng.normal(size=2) * 0.1
        u = law.step(x, f_hat(x), G, basis(x), ys, ysn)
        np.testing.assert_allclose(np.einsum("ij,ij->i", law.last["phi"], law.theta_hat), ysn,
                                   atol=1e-12)
        x = x + 0.05 * plant(0.0, x, u)
        if n > 0:
            assert law.last["a"] == 1.0                      # a_n = 1 almost always (7.33)


def test_lemma_7_4_3_parameter_error_non_increasing_on_exact_model():
    """Integrator ẏ = Λu under ZOH is exactly Euler: y_{n+1} = y_n + Λ(Ge_n + v_n), so Θ is
    known in closed form and ‖Θ̃_{n,i}‖ must never increase (7.35); ẽ → 0 (7.42)."""
    T, lam = 0.1, np.diag([0.7, 1.4])
    law = SampledDataNDI(np.eye(2), 0.5 * np.eye(2), [1.0, 1.0], 0, T, EULER)
    theta_true = np.array([np.r_[lam[i], 1.0, lam[i]] for i in range(2)])
    y, errs = np.zeros(2), []
    prev = np.linalg.norm(law.theta_hat - theta_true, axis=1)
    for n in range(300):
        ys = np.array([np.sin(0.05 * n), np.cos(0.03 * n)])
        ysn = np.array([np.sin(0.05 * (n + 1)), np.cos(0.03 * (n + 1))])
        u = law.step(y, np.zeros(2), np.eye(2), np.zeros(0), ys, ysn)
        now = np.linalg.norm(law.theta_hat - theta_true, axis=1)
        assert np.all(now <= prev + 1e-12)
        prev = now
        y = y + T * lam @ u                                  # exact ZOH solution
        errs.append(np.abs(y - ysn).max())
    assert max(errs[-50:]) < 0.1 * max(errs[:5])              # ẽ decays (slowly: normalised gradient)


@pytest.mark.parametrize("name", ["euler", "ab2", "ab3"])
def test_tracks_at_t_0_1_with_each_method(name):
    err, thetas, _ = run_sampled_data(0.1, method(name))
    assert err < 0.15                                        # command amplitude 0.3
    assert np.all(np.isfinite(thetas)) and thetas.max() < 10 * thetas[0]


def test_sampled_data_law_survives_where_continuous_law_with_zoh_diverges():
    """E10 in miniature: at T = 0.4 s the continuous law (K T = 3 > 2) diverges behind a
    sampler and ZOH, the sampled-data law keeps tracking; both work at T = 0.01 s."""
    assert run_continuous_with_zoh(0.01) < 0.05
    assert run_continuous_with_zoh(0.4) == np.inf
    err, _, _ = run_sampled_data(0.4)
    assert err < 0.3


def test_choose_a_avoids_singular_coefficient_matrix():
    law = SampledDataNDI(np.eye(2), np.eye(2), [1.0, 1.0], 0, 0.1, EULER)
    R = np.eye(2)
    Q = -np.eye(2)                                           # R + 1·Q = 0: a_n = 1 forbidden
    a = law._choose_a(R, Q)
    assert law.eps_bar < a < 2 - law.eps_bar and a != 1.0
    assert np.linalg.svd(R + a * Q, compute_uv=False)[-1] > 1e-3


def test_validation():
    with pytest.raises(ValueError, match="gamma_theta"):
        SampledDataNDI(np.eye(2), np.eye(2), [1.0, 0.0], 3, 0.1)
    with pytest.raises(ValueError, match="eps_bar"):
        SampledDataNDI(np.eye(2), np.eye(2), [1.0, 1.0], 3, 0.1, eps_bar=1.0)
    with pytest.raises(ValueError, match="lmm"):
        SampledDataNDI(np.eye(2), np.eye(2), [1.0, 1.0], 3, 0.1, lmm="ab2")
    with pytest.raises(ValueError, match="theta0"):
        SampledDataNDI(np.eye(2), np.eye(2), [1.0, 1.0], 3, 0.1, theta0=np.zeros((2, 3)))
