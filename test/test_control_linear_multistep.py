"""Explicit linear multistep methods (7.2), (7.6): order conditions and observed order."""

import numpy as np
import pytest

from ghv_ros.control.linear_multistep import (ADAMS_BASHFORTH_2, ADAMS_BASHFORTH_3, EULER,
                                              LinearMultistep, method)


@pytest.mark.parametrize("lmm,order,c_next", [(EULER, 1, 1.0), (ADAMS_BASHFORTH_2, 2, 2.5),
                                              (ADAMS_BASHFORTH_3, 3, 9.0)])
def test_order_conditions(lmm, order, c_next):
    c = lmm.error_constants()
    np.testing.assert_allclose(c[:order + 1], 0.0, atol=1e-13)
    assert c[order + 1] == pytest.approx(c_next)    # leading error constant ≠ 0
    assert lmm.order() == order


def test_ab2_coefficients_of_section_7_5_1():
    """α1 = 1, α0 = −1, αk = 0 (k < 0); β0 = 3/2, β−1 = −1/2."""
    assert ADAMS_BASHFORTH_2.alpha == (-1.0, 0.0) and ADAMS_BASHFORTH_2.beta == (1.5, -0.5)
    assert method("ab2") is ADAMS_BASHFORTH_2


@pytest.mark.parametrize("lmm", [EULER, ADAMS_BASHFORTH_2, ADAMS_BASHFORTH_3])
def test_observed_convergence_order(lmm):
    """ż = −z + sin t, z(0) = 1: global error at t = 2 shrinks like h^order."""
    def exact(t):
        return 1.5 * np.exp(-t) + 0.5 * (np.sin(t) - np.cos(t))

    def f(t, z):
        return -z + np.sin(t)

    errors = []
    for h in (0.02, 0.01, 0.005):
        K = lmm.steps_back
        start = np.array([[exact(j * h)] for j in range(K + 1)])
        n = int(round(2.0 / h)) - K
        z = lmm.integrate(f, 0.0, start, h, n)
        errors.append(abs(z[-1, 0] - exact(2.0)))
    ratios = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    np.testing.assert_allclose(ratios, lmm.order(), atol=0.15)


def test_validation():
    with pytest.raises(ValueError, match="beta"):
        LinearMultistep("bad", (-1.0,), (0.0,))
    with pytest.raises(ValueError, match="C0"):
        LinearMultistep("bad", (-0.5,), (1.0,))
    with pytest.raises(ValueError, match="same length"):
        LinearMultistep("bad", (-1.0, 0.0), (1.0,))
    with pytest.raises(ValueError, match="not known"):
        method("rk4")
