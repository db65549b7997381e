"""Trim, linearisation and modes of the 6-DOF GHV (ghv_ros.models.ghv.trim)."""

import math

import numpy as np
import pytest

from ghv_ros.models.ghv.six_dof import Ghv6Dof
from ghv_ros.models.ghv.trim import (ACCEL_INDICES, STATE_INDEX, linearize, modes, trim_level,
                                     trim_report)


@pytest.fixture(scope="module")
def model():
    return Ghv6Dof()


@pytest.fixture(scope="module")
def trim(model):
    return trim_level(6.0, 80_000.0, model)


def test_trim_residual_below_1e_minus_6(trim, model):
    xdot = model.derivatives(0.0, trim.x, trim.u)
    # All twelve derivatives, not only the six solved ones: θ̇, φ̇, ψ̇ and ḣ vanish too.
    assert np.max(np.abs(xdot[list(ACCEL_INDICES)])) < 1e-6
    assert np.max(np.abs(trim.residual)) < 1e-6
    assert abs(xdot[STATE_INDEX["h"]]) < 1e-9
    assert np.max(np.abs(xdot[1:4])) == 0.0


def test_trim_is_level_at_mach_6_80000_ft(trim, model):
    x = trim.x
    fm = model.forces_and_moments(x, trim.u)
    assert fm.mach == pytest.approx(6.0, rel=1e-12)
    assert x[STATE_INDEX["theta"]] == x[STATE_INDEX["alpha"]]  # γ = 0
    for name in ("phi", "psi", "beta", "p", "q", "r"):
        assert x[STATE_INDEX[name]] == 0.0
    assert 0.0 < trim.throttle < 1.0
    assert 0.0 < trim.alpha_deg < 5.0


def test_trim_balances_forces_of_eqs_1_30_1_32_1_33(trim, model):
    """Independent of the derivative code: at γ = 0, T cos α = D, L + T sin α = m g, Cm = 0."""
    x, u = trim.x, trim.u
    fm = model.forces_and_moments(x, u)
    lift, drag, side = fm.lift_drag_side_lbf
    a = x[STATE_INDEX["alpha"]]
    m = model.vehicle.mass_slug
    g = fm.diag[4]
    t = fm.thrust_lbf
    assert t * math.cos(a) == pytest.approx(drag, rel=1e-10)
    assert lift + t * math.sin(a) == pytest.approx(m * g, rel=1e-10)
    assert abs(side) < 1e-6
    np.testing.assert_allclose(fm.coefficients[3:], 0.0, atol=1e-15)


def test_surfaces_are_minimum_norm_and_symmetric(trim, model):
    d = trim.u[:4]
    assert d[0] == pytest.approx(d[1], abs=1e-12)
    assert d[2] == pytest.approx(d[3], abs=1e-12)
    H = model.aero.moment_effectiveness(6.0, trim.x[5], 0, 0, 0, 0, trim.x[0], d)
    null = np.linalg.svd(H)[2][-1]
    assert abs(null @ d) < 1e-10 * np.linalg.norm(d)
    # Moving along the null space keeps the moments (first order) but grows the norm.
    for s in (-0.01, 0.01):
        assert np.linalg.norm(d + s * null) > np.linalg.norm(d)


@pytest.mark.parametrize("mach,h_ft", [(5.0, 70_000.0), (8.0, 100_000.0), (8.0, 70_000.0),
                                       (6.5, 95_000.0)])
def test_trim_across_the_envelope(model, mach, h_ft):
    tr = trim_level(mach, h_ft, model)
    assert tr.max_residual < 1e-6
    assert tr.x[0] == pytest.approx(mach * model.forces_and_moments(tr.x, tr.u).diag[3])


def test_trim_rejects_out_of_range_and_unreachable(model):
    with pytest.raises(ValueError, match="mach"):
        trim_level(4.9, 80_000.0, model)
    with pytest.raises(ValueError, match="h_ft"):
        trim_level(6.0, 110_000.0, model)
    with pytest.raises(ValueError, match="throttle"):
        trim_level(5.0, 100_000.0, model)  # needs more than full throttle


def test_held_trim_drifts_little_over_10_s(trim, model):
    """Open-loop (unstable) vehicle: only rounding errors grow; measured drift ~6e-12 rad."""
    x = trim.x.copy()
    for _ in range(10):
        x = model.rk4_steps(0.0, x, trim.u, 0.01, 100)
    d = x - trim.x
    assert abs(d[STATE_INDEX["VT"]]) < 1e-6
    assert abs(d[STATE_INDEX["h"]]) < 1e-6
    for name in ("phi", "theta", "psi", "beta", "alpha"):
        assert abs(d[STATE_INDEX[name]]) < 1e-8
    for name in ("p", "q", "r"):
        assert abs(d[STATE_INDEX[name]]) < 1e-8
    assert d[STATE_INDEX["north"]] == pytest.approx(10.0 * trim.x[0], rel=1e-9)


class _Linear:
    def __init__(self, a, b):
        self.a, self.b = a, b

    def derivatives(self, t, x, u):
        return self.a @ x + self.b @ u


def test_linearize_exact_on_a_linear_system():
    rng = np.random.default_rng(3)
    a, b = rng.normal(size=(12, 12)), rng.normal(size=(12, 5))
    A, B = linearize(_Linear(a, b), rng.normal(size=12), rng.normal(size=5))
    np.testing.assert_allclose(A, a, atol=1e-8)
    np.testing.assert_allclose(B, b, atol=1e-8)


def test_linearize_throttle_column_matches_thrust_model(trim, model):
    _, B = linearize(model, trim.x, trim.u)
    fm = model.forces_and_moments(trim.x, trim.u)
    expected = model.vehicle.ct_max_ft2 * fm.qbar_psf * math.cos(trim.x[5]) \
        / model.vehicle.mass_slug  # ∂V̇T/∂δth of (1.30)
    assert B[0, 4] == pytest.approx(expected, rel=1e-6)


def test_modes_recover_a_known_second_order_pair():
    a = np.zeros((12, 12))
    wn, zeta = 3.0, 0.4
    ia, iq = STATE_INDEX["alpha"], STATE_INDEX["q"]
    a[ia, iq] = 1.0
    a[iq, ia] = -wn ** 2
    a[iq, iq] = -2 * zeta * wn
    ib, ir = STATE_INDEX["beta"], STATE_INDEX["r"]
    a[ib, ir], a[ir, ib], a[ir, ir] = -1.0, 4.0, -0.2  # ωn = 2, ζ = 0.05
    md = modes(a)
    for est in ("approx", "full"):
        assert md["short_period"][est].wn_rad_s == pytest.approx(wn)
        assert md["short_period"][est].zeta == pytest.approx(zeta)
        assert md["dutch_roll"][est].wn_rad_s == pytest.approx(2.0)
        assert md["dutch_roll"][est].zeta == pytest.approx(0.05)
        assert md["dutch_roll"][est].oscillatory


def test_ghv_modes_at_trim_are_eigenvalues_of_a(trim, model):
    A, _ = linearize(model, trim.x, trim.u)
    eig = np.linalg.eigvals(A)
    md = modes(A)
    for name in ("short_period", "dutch_roll"):
        for lam in md[name]["full"].eigenvalues:
            assert np.min(np.abs(eig - lam)) < 1e-9
    # With the c.g. at the moment reference (GhvVehicle's default) the vehicle is statically
    # stable in pitch and yaw: both modes oscillatory, lightly damped (module notes of vehicle.py).
    sp, dr = md["short_period"]["full"], md["dutch_roll"]["full"]
    assert sp.oscillatory and dr.oscillatory
    assert -0.2 < max(z.real for z in sp.eigenvalues) < 0 and 1.5 < sp.wn_rad_s < 3.0
    assert -0.3 < max(z.real for z in dr.eigenvalues) < 0 and 1.0 < dr.wn_rad_s < 2.5


def test_winged_cone_cg_is_unstable_in_pitch(trim):
    """The c.g. of the winged cone itself (12.06 ft aft) gives a real positive short-period
    root: the reason the default moved the c.g. (vehicle.py)."""
    from ghv_ros.models.ghv.six_dof import Ghv6Dof
    from ghv_ros.models.ghv.vehicle import GhvVehicle, x_cg_from_weight
    aft = Ghv6Dof(GhvVehicle(x_cg_ft=x_cg_from_weight(200_000.0)))
    tr = trim_level(6.0, 80_000.0, aft)
    sp = modes(linearize(aft, tr.x, tr.u)[0])["short_period"]["full"].eigenvalues
    assert max(z.real for z in sp) > 1.0


def test_trim_report_text(model):
    text = trim_report(6.0, 80_000.0, model)
    for key in ("alpha", "throttle", "elevons", "ruddervators", "short period", "Dutch roll",
                "residual"):
        assert key in text
