"""Bounding functions (3.7)-(3.15) for the E3 and E4 parameter sets (SEED_GUIDE E3/E4).

E3: [αmax αmin δα βmax βmin δβ] = [13 −4 0.5 4 −4 0.5] deg, ρα = 2, ρβ = 3 (3.57).
E4 recovery: [3.4 −1 0.5 1 −1 0.5] deg, ρ* = [2 2 2.35 2.35] (3.58)-(3.59).
"""

import numpy as np
import pytest

from ghv_ros.control.bounding_function import (BoundingFunction, BoundingFunctionSet,
                                               OutputBoundingFunction)

E3 = BoundingFunctionSet.from_table_deg([13, -4, 0.5, 4, -4, 0.5], rho_min=[2, 3], rho_max=[2, 3])
E4_RECOVERY = BoundingFunctionSet.from_table_deg([3.4, -1, 0.5, 1, -1, 0.5],
                                                 rho_min=[2, 2.35], rho_max=[2, 2.35])
SIDES = [(name, i, side, getattr(o, side))
         for name, s in (("E3", E3), ("E4", E4_RECOVERY))
         for i, o in enumerate(s.outputs) for side in ("max_side", "min_side")]
IDS = [f"{n}-{'alpha' if i == 0 else 'beta'}-{side}" for n, i, side, _ in SIDES]


def test_sets_hold_the_published_limits():
    np.testing.assert_allclose(np.rad2deg(E3.outputs[0].max_side.y_th), 13.5)
    np.testing.assert_allclose(np.rad2deg(E3.outputs[0].min_side.y_th), -4.5)
    np.testing.assert_allclose(np.rad2deg(E4_RECOVERY.outputs[1].max_side.y_j), 1.0)
    assert E4_RECOVERY.outputs[1].min_side.rho == 2.35 and E3.outputs[1].max_side.rho == 3.0


@pytest.mark.parametrize("name,i,side,f", SIDES, ids=IDS)
def test_c2_at_both_junctions(name, i, side, f):
    """(3.10)-(3.13): value, f′ and f″ agree from both sides to 1e-9."""
    for d in range(3):
        # at a_j: left side is identically zero
        assert abs(f.transition(f.a_j, d)) < 1e-9
        # at a_th: transition meets exp(ρa) − φ0
        left, right = f.transition(f.a_th, d), f.exponential(f.a_th, d)
        assert abs(left - right) < 1e-9 * max(1.0, abs(right))
    # and the public piecewise function is continuous through both junctions
    for a0 in (f.a_j, f.a_th):
        h = 1e-12 * a0
        for fun in (f.value, f.d1):
            assert abs(fun(a0 + h) - fun(a0 - h)) < 1e-8


@pytest.mark.parametrize("name,i,side,f", SIDES, ids=IDS)
def test_zero_inside_positive_and_exponential_outside(name, i, side, f):
    inside = np.linspace(0.0, f.a_j, 50)
    assert np.all(f.value(inside) == 0.0) and np.all(f.d1(inside) == 0.0)
    trans = np.linspace(f.a_j, f.a_th, 102)[1:]
    assert np.all(f.value(trans) > 0.0) and np.all(f.d1(trans) > 0.0)
    assert np.all(np.diff(f.d1(trans)) > 0.0)                     # f′ increasing (Def. 3.3.1)
    out = f.a_th + np.linspace(0.0, 1.0, 50)[1:]
    np.testing.assert_allclose(f.value(out) + f.phi[0], np.exp(f.rho * out), rtol=1e-13)
    np.testing.assert_allclose(f.d1(out[1:]) / f.d1(out[:-1]),
                               np.exp(f.rho * np.diff(out)), rtol=1e-12)
    assert f.value(f.a_th + 10.0) > 1e7                           # fb → ∞


def test_f_prime_star_identities_used_in_3_28():
    rng = np.random.default_rng(0)
    for _ in range(100):
        y = np.deg2rad(rng.uniform(-8, 16, 2))
        fp = np.diag(E3.f_prime(y))
        fps = np.diag(E3.f_prime_star(y))
        np.testing.assert_allclose(fps - fp + fps @ fp, 0.0, atol=1e-12)
        np.testing.assert_allclose(fp - fp @ fps, fps, atol=1e-12)
        assert np.all((np.diag(fps) >= 0.0) & (np.diag(fps) < 1.0))


def test_side_follows_sign_of_y():
    """α = 4.2 deg is nearer αmin than αmax by (2.8), and 4.2² > 4² activates the literal
    f_min(y²); selecting by sign(y) keeps the function off far from both limits."""
    alpha = E3.outputs[0]
    y = np.deg2rad(4.2)
    assert alpha.min_side.value(y**2) > 0.0        # what the literal (3.7)+(2.8) would use
    assert alpha.value(y) == 0.0 and alpha.d1(y) == 0.0
    assert alpha.value(np.deg2rad(-4.2)) > 0.0      # the real αmin side
    assert alpha.value(np.deg2rad(13.2)) > 0.0 and alpha.value(np.deg2rad(12.9)) == 0.0


def test_validation():
    with pytest.raises(ValueError, match="y_min < 0 < y_max"):
        OutputBoundingFunction(0.2, 0.01, 0.01, 2.0, 2.0)
    with pytest.raises(ValueError, match="rho"):
        BoundingFunction(0.2, 0.21, -1.0)
    with pytest.raises(ValueError, match="rho"):
        BoundingFunction(0.2, 0.21, 1e4)             # f′ not monotone on the narrow band
    with pytest.raises(ValueError, match="y_th"):
        BoundingFunction(0.2, 0.19, 2.0)
    with pytest.raises(ValueError, match="delta"):
        OutputBoundingFunction(0.2, -0.1, 0.0, 2.0, 2.0)


def test_f_prime_star_slope_is_the_derivative_of_3_17_in_y():
    """∂F′*/∂y = 2y f″/(1 + f′)² (1/rad) against a central difference of F′*(y), on both sides of
    both outputs, in and beyond the transition bands; zero inside the constraints."""
    h = 1e-8
    for y_deg in ([-4.3, 4.2], [13.2, -4.45], [-4.6, 4.49], [14.0, -6.0], [5.0, 1.0]):
        y = np.deg2rad(np.array(y_deg, dtype=float))
        num = np.array([(E3.f_prime_star(y + h * np.eye(2)[i])[i]
                         - E3.f_prime_star(y - h * np.eye(2)[i])[i]) / (2 * h) for i in range(2)])
        np.testing.assert_allclose(E3.f_prime_star_slope(y), num, rtol=1e-5, atol=1e-9)
    assert np.all(E3.f_prime_star_slope(np.deg2rad([5.0, 1.0])) == 0.0)
    # in the β band F′* climbs by f′/(1 + f′) = 3.06/4.06 = 0.75 over δ = 0.5 deg: a mean slope
    # of 86 1/rad, peaking at 188 1/rad near β = 4.1 deg (times K ym, this is the loop gain of
    # BFSC.loop_gain)
    band = np.deg2rad(np.linspace(4.0, 4.5, 201))
    slope = np.array([E3.outputs[1].f_prime_star_slope(b) for b in band])
    mean = E3.f_prime_star(np.array([0.0, band[-1]]))[1] / (band[-1] - band[0])
    assert 80.0 < mean < 90.0
    assert 2.0 * mean < slope.max() < 2.4 * mean
