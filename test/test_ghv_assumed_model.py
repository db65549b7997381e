"""The controller's assumed GHV model: fit (4.18)-(4.20), (5.4)-(5.9), f̂/ĝ, split, perturbation."""

import math

import numpy as np
import pytest

from ghv_ros.models.atmosphere import us76
from ghv_ros.models.ghv.aero import AeroCoefficients
from ghv_ros.models.ghv.assumed_model import (TABLE_4_1, TABLE_5_1, AssumedModel6Dof,
                                              AssumedModelLongitudinal,
                                              assumed_models_at_trim,
                                              fit_assumed_coefficients, perturbation_bounds,
                                              perturbed)
from ghv_ros.models.ghv.longitudinal import GhvLongitudinal
from ghv_ros.models.ghv.vehicle import GhvVehicle


@pytest.fixture(scope="module")
def built():
    return assumed_models_at_trim(6.0, 80_000.0)


# ---------------------------------------------------------------- fitting machinery -------

class _PolyAero:
    """Aero whose coefficients have exactly the assumed forms (plus a δ² pitch term)."""

    b, c = 60.0, 80.0
    CL = (0.01, 0.9)
    CD = (0.006, 0.05, 0.8)
    CY = (0.0, -0.5)
    Cl = (0.0, -0.04, 0.0, 0.3)
    Cm = (0.0015, 0.07, -0.3, 1.0)
    Cn = (0.0, -0.07, 0.0, -0.2)
    rates = (-0.08, -0.3, -0.7)
    Hnd = np.array([[-0.007, 0.007, -0.009, 0.009], [-0.012, -0.012, -0.008, -0.008],
                    [0.002, -0.002, 0.015, -0.015]])
    k2 = 0.05  # Cm += k2·δf,r²  (so that C̄m,δ = −k2·δ̄f,r²)

    def coefficients(self, mach, a, bt, p, q, r, v, d):
        d = np.asarray(d, float)
        ph, qh, rh = p * self.b / (2 * v), q * self.c / (2 * v), r * self.b / (2 * v)
        pv = np.polynomial.polynomial.polyval
        mom = self.Hnd @ d
        return AeroCoefficients(
            pv(a, self.CL), pv(a, self.CD), pv(bt, self.CY),
            pv(bt, self.Cl) + self.rates[0] * ph + mom[0],
            pv(a, self.Cm) + self.rates[1] * qh + mom[1] + self.k2 * d[0] ** 2,
            pv(bt, self.Cn) + self.rates[2] * rh + mom[2])

    def moment_effectiveness(self, mach, a, bt, p, q, r, v, d):
        jac = self.Hnd.copy()
        jac[1, 0] += 2 * self.k2 * d[0]
        return np.diag([self.b, self.c, self.b]) @ jac


def test_fit_recovers_exact_polynomials():
    aero = _PolyAero()
    d_trim = np.radians([5.0, 5.0, 3.0, 3.0])
    co, rep = fit_assumed_coefficients(6.0, 5865.0, 80_000.0, math.radians(2.0), d_trim,
                                       vehicle=GhvVehicle(), aero=aero)
    for name in ("CL", "CD", "CY", "Cl", "Cm", "Cn"):
        np.testing.assert_allclose(getattr(co, name), getattr(aero, name), atol=1e-10)
    np.testing.assert_allclose([co.Clp, co.Cmq, co.Cnr], aero.rates, rtol=1e-7)
    np.testing.assert_allclose(co.H[1], aero.c * (aero.Hnd[1] + [2 * aero.k2 * d_trim[0], 0,
                                                                 0, 0]), rtol=1e-12)
    assert co.Cm_delta_bar == pytest.approx(-aero.k2 * d_trim[0] ** 2, rel=1e-9)
    assert max(rep.eps_max.values()) < 1e-12


def test_fit_rejects_bad_grids():
    with pytest.raises(ValueError, match="alpha_range_deg"):
        fit_assumed_coefficients(6, 5865, 8e4, 0.03, np.zeros(4), aero=_PolyAero(),
                                 alpha_range_deg=(5, 1))
    with pytest.raises(ValueError, match="n_alpha"):
        fit_assumed_coefficients(6, 5865, 8e4, 0.03, np.zeros(4), aero=_PolyAero(), n_alpha=3)


# ---------------------------------------------------------------- fit to the truth --------

def test_fit_residuals_small_near_the_condition(built):
    tr, m6, _, rep = built
    # ε of (5.10) within ±2 deg α, ±1 deg β of trim (measured: CL 1.7e-3, CD 1.3e-3,
    # CY 3.9e-4, Cl 6.6e-5, Cm 3.0e-4, Cn 1.6e-4).
    limits = {"L": 3e-3, "D": 2e-3, "Y": 1e-3, "l": 2e-4, "m": 5e-4, "n": 5e-4}
    for k, lim in limits.items():
        assert rep.eps_max_near[k] < lim, k
        assert rep.eps_rms[k] <= rep.eps_max[k]
    # Relative to the trim lift coefficient the CL error is a few percent.
    cl_trim = m6.coeffs.CL_of(tr.x[5])
    assert rep.eps_max_near["L"] < 0.05 * cl_trim
    # Symmetric trim: the lateral analogues of C̄m,δ vanish.
    assert max(abs(v) for v in rep.lateral_delta_bar) < 1e-12


def test_fitted_signs_of_assumption_5_2_1(built):
    co = built[1].coeffs
    assert co.CL[1] > 0 > co.CY[1]  # CL1 > 0 > CY1
    assert co.Cmq < 0 and co.Clp < 0 and co.Cnr < 0  # damping
    # The even/odd symmetry of the vehicle: no CY0, Cl0, Cn0 and no even β terms.
    np.testing.assert_allclose([co.CY[0], co.Cl[0], co.Cl[2], co.Cn[0], co.Cn[2]], 0,
                               atol=1e-12)


def test_assumed_derivatives_close_to_truth_at_trim(built):
    tr, m6, m4, _ = built
    from ghv_ros.models.ghv.six_dof import Ghv6Dof

    truth = Ghv6Dof().derivatives(0.0, tr.x, tr.u)[:9]
    est = m6.xdot(tr.x, tr.u)
    # Fit errors only (the truth is trimmed). Measured: V̇T 0.68 ft/s² (the quadratic CD of
    # (5.5) is 7.9e-4, 8 %, off at trim; q̄S/m = 858 ft/s² per unit CD), α̇ 3.0e-5 rad/s,
    # q̇ 7.8e-3 rad/s² (q̄Sc̄/Iy ≈ 74 rad/s² per unit Cm), ṗ, ṙ, β̇ ~ 0.
    assert abs(est[0] - truth[0]) < 1.0
    np.testing.assert_allclose(est[1:4], truth[1:4], atol=1e-15)
    np.testing.assert_allclose(est[4:6], truth[4:6], atol=1e-4)
    np.testing.assert_allclose(est[6:9], truth[6:9], atol=0.02)


def test_g_hat_equals_truth_control_effectiveness_at_trim(built):
    tr, m6, _, _ = built
    from ghv_ros.models.ghv.six_dof import Ghv6Dof

    six = Ghv6Dof()
    fd = np.empty((3, 4))
    for j in range(4):
        up, um = tr.u.copy(), tr.u.copy()
        up[j] += 1e-6
        um[j] -= 1e-6
        fd[:, j] = (six.derivatives(0, tr.x, up) - six.derivatives(0, tr.x, um))[6:9] / 2e-6
    np.testing.assert_allclose(m6.g_v(tr.x), fd, rtol=1e-5, atol=1e-9)


# ---------------------------------------------------------------- vector fields -----------

def test_shapes_split_and_full_row_rank(built):
    tr, m6, _, _ = built
    x = tr.x.copy()
    x[[1, 4, 6, 7, 8]] = [0.1, 0.02, 0.05, -0.03, 0.01]  # bank, sideslip, rates
    th = tr.u[4]
    f, g = m6.f_hat(x, th), m6.g_hat(x)
    assert f.shape == (9,) and g.shape == (9, 4)
    np.testing.assert_array_equal(g[:6], 0.0)
    fp, gp = m6.position_level(x, th)
    fv, gv = m6.velocity_level(x, th)
    assert fp.shape == (5,) and gp.shape == (5, 3) and fv.shape == (3,) and gv.shape == (3, 4)
    np.testing.assert_array_equal(fp[:3], 0.0)  # (1.50)
    # ẋp = fp + gp xr reproduces rows [φ, θ, ψ, β, α] of f̂ (xp in the (1.50) row order).
    np.testing.assert_allclose(fp + gp @ x[6:9], f[1:6], rtol=1e-13)
    np.testing.assert_allclose(fv, f[6:9], rtol=1e-13)
    np.testing.assert_array_equal(gv, g[6:9])
    # (5.80)-(5.81): the linear CY1 β, CL1 α parts plus f̂′a give the force terms back.
    qs = m6.aero_forces(x)[3] * m6.known.vehicle.S_ft2
    mv = m6.known.vehicle.mass_slug * x[0]
    lin = qs * np.array([m6.coeffs.CY[1] * math.cos(x[4]) / mv * x[4],
                         -m6.coeffs.CL[1] / (mv * math.cos(x[4])) * x[5]])
    np.testing.assert_allclose(lin + m6.f_a_prime(x, th), fp[3:], rtol=1e-12)
    # Assumption 5.2.3: gr (and its estimate) has full row rank.
    sv = np.linalg.svd(gv, compute_uv=False)
    assert np.linalg.matrix_rank(gv) == 3 and sv[-1] > 1e-3 * sv[0]
    # (1.51): Euler kinematics rows and the aero-angle kinematics.
    phi, beta, alpha = x[1], x[4], x[5]
    assert gp[1, 2] == pytest.approx(-math.sin(phi))
    assert gp[3, 0] == pytest.approx(math.sin(alpha)) and gp[3, 2] == pytest.approx(
        -math.cos(alpha))
    assert gp[4, 0] == pytest.approx(-math.tan(beta) * math.cos(alpha))


def test_longitudinal_assumed_model_matches_6dof_assumed_for_symmetric_flight(built):
    tr, m6, m4, _ = built
    x12 = tr.x.copy()
    x12[[2, 5, 7]] = [0.05, 0.03, 0.02]
    x5 = GhvLongitudinal.from_six_dof_state(x12)
    f4, g4 = m4.f_hat(x5, tr.u[4]), m4.g_hat(x5)
    f9, g9 = m6.f_hat(x12, tr.u[4]), m6.g_hat(x12)
    assert f4.shape == (4,) and g4.shape == (4, 4)
    np.testing.assert_allclose(f4, f9[[0, 2, 5, 7]], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(g4, g9[[0, 2, 5, 7]], rtol=1e-12)
    assert m4.f_q(x5, tr.u[4]) == pytest.approx(f4[3], rel=1e-13)
    # (4.79)-(4.80): α̇ = −ĈL1 q̄S/(m VT) α + f̂′α + q.
    qs = 0.5 * us76(x5[4]).rho * x5[0] ** 2 * m4.known.vehicle.S_ft2
    lin = -m4.coeffs.CL[1] * qs / (m4.known.vehicle.mass_slug * x5[0]) * x5[2]
    assert lin + m4.f_alpha_prime(x5, tr.u[4]) + x5[3] == pytest.approx(f4[2], rel=1e-12)


# ---------------------------------------------------------------- perturbation ------------

def test_perturbed_is_deterministic_per_seed(built):
    m6 = built[1]
    a, b, c = perturbed(m6, 11), perturbed(m6, 11), perturbed(m6, 12)
    assert isinstance(a, AssumedModel6Dof)
    assert a.coeffs.scalar_items() == b.coeffs.scalar_items()
    np.testing.assert_array_equal(a.coeffs.H, b.coeffs.H)
    diff = [k for k, v in a.coeffs.scalar_items().items() if v != c.coeffs.scalar_items()[k]]
    assert len(diff) >= 20
    assert not np.array_equal(a.coeffs.H, c.coeffs.H)


def test_perturbation_within_table_5_1_and_at_least_20_percent(built):
    co = built[1].coeffs
    bounds = perturbation_bounds(co)
    vals = co.scalar_items()
    for name, bnd in bounds.items():
        if name in ("Ix", "Iy", "Iz", "Ixz"):
            assert bnd == pytest.approx(TABLE_5_1[f"{name}_lbm_ft2"] / 32.174049)
        else:
            assert bnd >= TABLE_5_1[name] and bnd >= 0.2 * abs(vals[name]) - 1e-18
    draws = np.array([[perturbed(co, s).scalar_items()[k] - vals[k] for k in sorted(bounds)]
                      for s in range(200)])
    lim = np.array([bounds[k] for k in sorted(bounds)])
    assert np.all(np.abs(draws) <= lim)
    assert np.all(np.abs(draws).max(axis=0) > 0.8 * lim)  # spread over the whole interval
    # Assumption 5.2.3 / (5.18): gr ĝr⁺ stays within [1 − Δḡr, 1 + Δḡr] for Δḡr = 0.2.
    for s in range(20):
        ratio = co.H @ np.linalg.pinv(perturbed(co, s).H)
        ev = np.linalg.eigvals(0.5 * (ratio + ratio.T))
        assert np.all(ev >= 0.8 - 1e-12) and np.all(ev <= 1.2 + 1e-12)


def test_perturbed_longitudinal_table_4_1(built):
    m4 = built[2]
    p = perturbed(m4, 3, magnitudes=TABLE_4_1, delta_g_bar=0.1)
    assert isinstance(p, AssumedModelLongitudinal)
    orig, new = m4.coeffs.scalar_items(), p.coeffs.scalar_items()
    for k in ("CY1", "Cl1", "Cn1", "Ix", "Iz"):  # not in Table 4.1: untouched
        assert new[k] == orig[k]
    assert new["CL1"] != orig["CL1"]
    with pytest.raises(ValueError, match="unknown coefficient"):
        perturbed(m4, 3, magnitudes={"CX9": 0.1})
    # Optional relative inertia bound (the text's own bounds are ~1e-6 of the inertias).
    q = perturbed(m4, 3, inertia_relative=0.1)
    assert 0 < abs(q.coeffs.Iy - orig["Iy"]) <= 0.1 * orig["Iy"]
    assert abs(perturbed(m4, 3).coeffs.Iy - orig["Iy"]) <= 20 / 32.174049
    with pytest.raises(ValueError, match="delta_g_bar"):
        perturbed(m4, 3, delta_g_bar=1.5)


def test_vector_fields_reproduce_truth_equations_when_coefficients_match():
    """With coefficients chosen to equal the truth's at one (asymmetric, rotating, banked)
    state, f̂ + ĝδ must equal the 6-DOF truth ẋ there: checks (1.30)-(1.36), (1.45), (5.42)
    including gravity, kinematics, gyroscopic and Ixz coupling against Ghv6Dof's code."""
    from ghv_ros.models.ghv.assumed_model import AssumedCoefficients
    from ghv_ros.models.ghv.six_dof import Ghv6Dof

    veh = GhvVehicle(Ixz=2.0e5, thrust_point_ft=np.array([0.0, 0.0, 1.5]))
    six = Ghv6Dof(veh)
    x = np.zeros(12)
    x[:9] = [5900.0, 0.3, 0.08, 0.2, 0.03, 0.05, 0.04, -0.02, 0.03]
    x[11] = 82_000.0
    u = np.array([0.05, 0.08, 0.02, -0.01, 0.4])
    fm = six.forces_and_moments(x, u)
    cl, cd, cy, cll, cm, cn = fm.coefficients
    H = six.aero.moment_effectiveness(fm.mach, x[5], x[4], *x[6:9], x[0], u[:4])
    hd = H @ u[:4]
    z3 = np.zeros(3)
    co = AssumedCoefficients(
        CL=np.array([cl, 0.0]), CD=np.array([cd, 0.0, 0.0]), CY=np.array([cy, 0.0]),
        Cl=np.r_[cll - hd[0] / veh.b_ft, z3], Cm=np.r_[cm - hd[1] / veh.c_ft, z3],
        Cn=np.r_[cn - hd[2] / veh.b_ft, z3], Clp=0.0, Cmq=0.0, Cnr=0.0, Cm_delta_bar=0.0,
        H=H, Ix=veh.Ixx, Iy=veh.Iyy, Iz=veh.Izz, Ixz=veh.Ixz)
    m6 = AssumedModel6Dof(co, veh)
    truth = six.derivatives(0.0, x, u)[:9]
    np.testing.assert_allclose(m6.xdot(x, u), truth, rtol=1e-11, atol=1e-13)
    # Same for the longitudinal assumed model at a symmetric state.
    xs = x.copy()
    xs[[1, 3, 4, 6, 8]] = 0.0
    us = np.array([0.05, 0.05, 0.02, 0.02, 0.4])
    fm = six.forces_and_moments(xs, us)
    cl, cd, _, _, cm, _ = fm.coefficients
    H = six.aero.moment_effectiveness(fm.mach, xs[5], 0, 0, xs[7], 0, xs[0], us[:4])
    co_l = co.with_scalars({"CL0": cl, "CD0": cd, "Cm0": cm - (H @ us[:4])[1] / veh.c_ft},
                           H=H)
    m4 = AssumedModelLongitudinal(co_l, veh)
    x5 = GhvLongitudinal.from_six_dof_state(xs)
    est = m4.f_hat(x5, us[4]) + m4.g_hat(x5) @ us[:4]
    np.testing.assert_allclose(est, six.derivatives(0.0, xs, us)[[0, 2, 5, 7]], rtol=1e-11,
                               atol=1e-13)
