"""Projection operator (1.16)-(1.17), Lemmas 1.3.1-1.3.2 and Appendix B, as property tests.

Plain numpy random loops with fixed seeds; adversarial inputs push every column outward.
"""

import numpy as np
import pytest

from ghv_ros.control.adaptive_estimates import AdaptiveEstimates
from ghv_ros.control.projection import (NormBound, clip_to_omega1, euler_projection_step,
                                        make_bounds, proj, proj_matrix)


def random_spd(rng, n):
    A = rng.normal(size=(n, n))
    return A @ A.T + 0.1 * np.eye(n)


def test_bound_function_levels():
    b = NormBound(2.0, 0.2)
    assert b.h(np.array([2.0, 0.0])) == pytest.approx(1.0)              # ∂Ω1 at θmax
    assert b.h(np.array([0.0, 2.0 / np.sqrt(1.2)])) == pytest.approx(0.0)  # ∂Ω0
    g = b.grad(np.array([1.0, -0.5]))
    eps = 1e-6
    num = [(b.h(np.array([1.0 + eps, -0.5])) - b.h(np.array([1.0 - eps, -0.5]))) / (2 * eps),
           (b.h(np.array([1.0, -0.5 + eps])) - b.h(np.array([1.0, -0.5 - eps]))) / (2 * eps)]
    np.testing.assert_allclose(g, num, rtol=1e-7)


def test_identity_inside_omega0_and_inward():
    rng = np.random.default_rng(0)
    b = NormBound(1.0)
    for _ in range(200):
        th = rng.normal(size=4)
        th *= 0.9 / np.linalg.norm(th) * rng.uniform()   # inside Ω0 (radius 1/√1.1 ≈ 0.953)
        y = rng.normal(size=4)
        np.testing.assert_array_equal(proj(th, y, b), y)
        th_edge = th / np.linalg.norm(th) * 0.99           # in the layer, inward y unchanged
        y_in = -th_edge * rng.uniform(0.1, 2.0)
        np.testing.assert_array_equal(proj(th_edge, y_in, b), y_in)


def test_tangent_on_boundary_of_omega1():
    """On ∂Ω1 (h = 1) ḣ = ∇hᵀ Proj ≤ 0 (A.9)-(A.10): an outward y loses its normal component."""
    rng = np.random.default_rng(1)
    b = NormBound(0.5)
    for _ in range(200):
        th = rng.normal(size=3)
        th *= 0.5 / np.linalg.norm(th)
        y = rng.normal(size=3) + 3.0 * th
        gam = random_spd(rng, 3)
        out = proj(th, y, b, gam)
        scale = np.linalg.norm(gam @ y) * np.linalg.norm(b.grad(th))
        assert b.grad(th) @ out <= 1e-10 * scale
        if b.grad(th) @ (gam @ y) > 0.0:       # outward: tangential exactly
            assert abs(b.grad(th) @ out) <= 1e-10 * scale


def test_lemma_1_3_1_trace_inequality():
    """(θ̂ − θ)ᵀΓ⁻¹(Proj_Γ(θ̂, y) − Γy) ≤ 0 for θ ∈ Ω0 (1.18), matrix form (1.19)."""
    rng = np.random.default_rng(2)
    a, ncol = 5, 3
    bounds = make_bounds("w", [1.0, 2.0, 0.5], ncol)
    for _ in range(300):
        gam = random_spd(rng, a)
        theta_true = np.column_stack([
            v / np.linalg.norm(v) * bd.theta_max / np.sqrt(1.0 + bd.epsilon) * rng.uniform()
            for v, bd in zip(rng.normal(size=(ncol, a)), bounds)])
        theta_hat = clip_to_omega1(rng.normal(size=(a, ncol)) * 1.5, bounds)
        Y = rng.normal(size=(a, ncol)) * 10.0
        P = proj_matrix(theta_hat, Y, bounds, gam)
        val = np.trace((theta_hat - theta_true).T @ np.linalg.solve(gam, P - gam @ Y))
        assert val <= 1e-9


@pytest.mark.parametrize("dt", [1e-3, 1e-2, 0.1])
def test_estimates_never_leave_omega1_with_the_integration_step(dt):
    """Lemma 1.3.2 for the discrete law actually used: Euler at the sample time plus Π_Ω1."""
    rng = np.random.default_rng(3)
    a, ncol = 6, 4
    bounds = make_bounds("w", rng.uniform(0.1, 3.0, ncol), ncol)
    for trial in range(20):
        gam = random_spd(rng, a) * 10.0 ** rng.uniform(-2, 2)
        theta = clip_to_omega1(rng.normal(size=(a, ncol)), bounds)
        for k in range(200):
            # adversarial: large, mostly outward, occasionally huge spikes
            Y = theta * rng.uniform(1.0, 50.0) + rng.normal(size=(a, ncol)) * 10.0
            if k % 37 == 0:
                Y *= 1e6
            theta = euler_projection_step(theta, Y, bounds, gam, dt)
            norms = np.linalg.norm(theta, axis=0)
            assert np.all(norms <= np.array([bd.theta_max for bd in bounds]) * (1 + 1e-12))


def test_lambda_hat_stays_invertible_appendix_b():
    """Columns of δΛ̂ bounded below 1/m keep Λ̂ = I + δΛ̂ non-singular (Lemma B.0.1)."""
    rng = np.random.default_rng(4)
    m = 4
    est = AdaptiveEstimates(3, 3, m, np.eye(3), 1.0, gamma_lambda=np.eye(m),
                            dlambda_bound=0.999 / m, dlambda0=0.1 * np.eye(m))
    smallest = np.inf
    for _ in range(3000):
        # push δΛ̂ toward −I/m·(ones) directions, the singular direction of Λ̂
        y_l = -np.ones((m, m)) * rng.uniform(0, 100) + rng.normal(size=(m, m)) * 5.0
        est.advance(np.zeros((3, 3)), y_l, 0.05)
        smallest = min(smallest, np.linalg.svd(est.Lambda_hat, compute_uv=False)[-1])
        assert np.all(np.abs(est.dLambda_hat) < 1.0 / m)
    assert smallest > 1e-3


def test_dlambda_bound_must_be_below_one_over_m():
    with pytest.raises(ValueError, match="dlambda_bound"):
        AdaptiveEstimates(2, 2, 4, np.eye(2), 1.0, gamma_lambda=np.eye(4), dlambda_bound=0.25)
    with pytest.raises(ValueError, match="dlambda0"):
        AdaptiveEstimates(2, 2, 4, np.eye(2), 1.0, gamma_lambda=np.eye(4), dlambda_bound=0.2,
                          dlambda0=0.21 * np.eye(4))
    with pytest.raises(ValueError, match="gamma_w"):
        AdaptiveEstimates(2, 2, 2, -np.eye(2), 1.0)
    with pytest.raises(ValueError, match="epsilon"):
        NormBound(1.0, 0.0)
