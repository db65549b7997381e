"""Reference model (1.3) discretised by exact zero-order hold."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from ghv_ros.control.reference_model import ReferenceModel


def test_matches_continuous_solution_with_held_input():
    Am = np.array([[-1.0, 0.5], [-0.2, -3.0]])
    Bm = np.array([[1.0, 0.0], [0.3, 3.0]])
    T = 0.05
    ref = ReferenceModel(Am, Bm, T, ym0=[0.1, -0.2])
    rs = [np.array([np.sin(0.3 * k), np.cos(0.2 * k)]) for k in range(40)]
    y = np.array([0.1, -0.2])
    for r in rs:
        ym, ymdot = ref.step(r)
        np.testing.assert_allclose(ym, y, atol=1e-10)
        np.testing.assert_allclose(ymdot, Am @ y + Bm @ r, atol=1e-12)
        sol = solve_ivp(lambda t, z: Am @ z + Bm @ r, (0, T), y, rtol=1e-11, atol=1e-13)
        y = sol.y[:, -1]
    np.testing.assert_allclose(ref.ym, y, atol=1e-9)


def test_e2_outer_model_first_order_step_response_and_steady_state():
    """ẏm = −ym + r (2.56): ym(t) = r(1 − e^(−t)); steady state −Am⁻¹Bm r (Theorem 4)."""
    T = 0.01
    ref = ReferenceModel(-np.eye(2), np.eye(2), T)
    r = np.deg2rad([6.0, -6.0])
    for _ in range(100):
        ref.step(r)
    np.testing.assert_allclose(ref.ym, r * (1 - np.exp(-1.0)), rtol=1e-12)
    np.testing.assert_allclose(ref.steady_state(r), r)


def test_validation():
    with pytest.raises(ValueError, match="Am"):
        ReferenceModel(np.eye(2), np.eye(2), 0.01)          # not Hurwitz
    with pytest.raises(ValueError, match="Bm"):
        ReferenceModel(-np.eye(2), np.eye(3), 0.01)
    with pytest.raises(ValueError, match="dt"):
        ReferenceModel(-np.eye(2), np.eye(2), 0.0)
    with pytest.raises(ValueError, match="ym0"):
        ReferenceModel(-np.eye(2), np.eye(2), 0.01, ym0=[1.0, 2.0, 3.0])
