"""Assumed polynomial model of section 7.5.1: fit quality, Cf_hat and Cg structure."""

import numpy as np
import pytest

from ghv_ros.models.f16.assumed_model import (BASIS_NAMES, CL_TERMS, CM_TERMS, CN_TERMS,
                                              E10_INERTIA_ERRORS, F16AssumedModel,
                                              fit_assumed_coefficients, sample_envelope,
                                              E10_ENVELOPE)
from ghv_ros.models.f16.model import F16Model, moment_constants_from_inertia
from ghv_ros.models.f16.trim import trim_wings_level


@pytest.fixture(scope="module")
def e10():
    m = F16Model(xcg=0.25)
    fit = fit_assumed_coefficients(m, n_samples=8000, seed=1)
    tr = trim_wings_level(m, 750.0, 20000.0)
    return m, fit, tr


def test_fit_quality(e10):
    _, fit, _ = e10
    assert fit.theta_l.shape == (len(CL_TERMS),)
    assert fit.theta_m.shape == (len(CM_TERMS),)
    assert fit.theta_n.shape == (len(CN_TERMS),)
    # measured: R^2 0.993 (Cl), 0.994 (Cm), 0.998 (Cn); RMS 0.0029, 0.011, 0.0013
    assert fit.r2["Cl"] > 0.98 and fit.r2["Cm"] > 0.98 and fit.r2["Cn"] > 0.99
    assert fit.rms["Cl"] < 0.005 and fit.rms["Cm"] < 0.02 and fit.rms["Cn"] < 0.003


def test_fit_signs_are_physical(e10):
    _, fit, _ = e10
    tl, tm, tn = fit.theta_l, fit.theta_m, fit.theta_n
    assert tl[1] < 0.0          # roll damping Clp
    assert tl[3] < 0.0          # positive aileron gives negative rolling moment (book sign)
    assert tm[2] < 0.0          # pitch damping Cmq
    assert tm[7] < 0.0          # positive elevator gives negative pitching moment
    assert tn[0] > 0.0          # weathercock stability Cn_beta
    assert tn[2] < 0.0          # yaw damping Cnr
    assert tn[6] < 0.0          # rudder yawing moment (book sign)


def test_fit_recovers_a_polynomial_exactly():
    """The least squares is exact when the truth is itself of the assumed form."""
    class PolyTruth(F16Model):
        def aero_coefficients(self, x, u):
            from ghv_ros.models.f16 import assumed_model as am
            args = (x[1], x[2], x[6], x[7], x[8], x[0], u[1], u[2], u[3], self.b_ft, self.cbar_ft)
            return (0, 0, 0, float(am.cl_regressors(*args) @ TL), float(am.cm_regressors(*args) @ TM),
                    float(am.cn_regressors(*args) @ TN))

    rng = np.random.default_rng(3)
    TL, TM, TN = rng.normal(size=5), rng.normal(size=10), rng.normal(size=7)
    fit = fit_assumed_coefficients(PolyTruth(xcg=0.25), n_samples=400)
    assert np.allclose(fit.theta_l, TL, atol=1e-8) and np.allclose(fit.theta_n, TN, atol=1e-8)
    assert np.allclose(fit.theta_m, TM, rtol=1e-6, atol=1e-6)
    assert fit.r2["Cm"] == pytest.approx(1.0, abs=1e-12)


def test_cg_structure_and_inertia_errors(e10):
    m, fit, tr = e10
    am = F16AssumedModel(m, fit=fit)
    assert am.inertia_errors == E10_INERTIA_ERRORS
    J = m.inertia
    assert am.inertia_hat == {"Jxx": J["Jxx"] + 10, "Jyy": J["Jyy"] + 20, "Jzz": J["Jzz"] + 20,
                              "Jxz": J["Jxz"] + 5}
    g = am.Cg(tr.x)
    assert g.shape == (3, 3)
    # elevator only pitches; aileron and rudder only roll and yaw (Jxz couples them)
    assert g[0, 1] == 0.0 and g[2, 1] == 0.0 and g[1, 0] == 0.0 and g[1, 2] == 0.0
    assert np.linalg.matrix_rank(g) == 3
    # q-row entry: c7_hat qbar S cbar (TM8 + TM9 alpha^2 + TM10 alpha^3)
    c_hat = moment_constants_from_inertia(**am.inertia_hat)
    _, qbar = m.atmosphere.adc(750.0, 20000.0)
    a = tr.x[1]
    expect = c_hat[6] * qbar * m.S_ft2 * m.cbar_ft * (fit.theta_m[7] + fit.theta_m[8] * a ** 2
                                                       + fit.theta_m[9] * a ** 3)
    assert g[1, 1] == pytest.approx(expect, rel=1e-12)


def test_assumed_model_approximates_truth_rates(e10):
    """With exact inertias, Cf_hat + Cg u is close to the truth [pdot, qdot, rdot]."""
    m, fit, tr = e10
    am0 = F16AssumedModel(m, inertia_errors=(0.0, 0.0, 0.0, 0.0), fit=fit)
    rng = np.random.default_rng(7)
    errs, scale = [], []
    for _ in range(200):
        x = tr.x.copy()
        x[1] += np.radians(rng.uniform(-3, 8))
        x[2] = np.radians(rng.uniform(-3, 3))
        x[6:9] = rng.uniform([-1.0, -0.3, -0.3], [1.0, 0.3, 0.3])
        u = tr.u.copy()
        u[1:4] += np.radians(rng.uniform([-5, -10, -10], [5, 10, 10]))
        truth = m.derivatives(0.0, x, u)[6:9]
        hat = am0.Cf_hat(x) + am0.Cg(x) @ am0.surfaces(u)
        errs.append(hat - truth)
        scale.append(truth)
    errs, scale = np.array(errs), np.array(scale)
    rel = np.sqrt((errs ** 2).mean(axis=0)) / np.sqrt((scale ** 2).mean(axis=0))
    assert np.all(rel < 0.25), rel


def test_inertia_error_enters_only_through_constants(e10):
    m, fit, tr = e10
    am0 = F16AssumedModel(m, inertia_errors=(0, 0, 0, 0), fit=fit)
    am = F16AssumedModel(m, fit=fit)
    x = tr.x.copy()
    x[6:9] = [0.5, 0.1, 0.05]
    # with exact inertias the rotational kinematics equal the model's exact-constant form
    me = F16Model(xcg=0.25, moment_constants="exact")
    assert am0.c_hat == pytest.approx(me.c, rel=1e-15)
    assert not np.allclose(am.Cf_hat(x), am0.Cf_hat(x), rtol=1e-6, atol=0)


def test_basis_matches_section_7_5_1(e10):
    m, fit, tr = e10
    am = F16AssumedModel(m, fit=fit)
    x = tr.x.copy()
    x[2], x[6], x[7], x[8] = 0.01, 0.2, 0.1, -0.05
    b = am.basis(x)
    assert b.shape == (len(BASIS_NAMES),) == (16,)
    k = m.b_ft / (2 * 750.0)
    assert b[1] == pytest.approx(k * 0.2) and b[3] == 1.0
    assert b[15] == pytest.approx(0.05 ** 2 - 0.2 ** 2)


def test_validation():
    with pytest.raises(ValueError, match="n_samples"):
        fit_assumed_coefficients(F16Model(xcg=0.25), n_samples=10)
    env = dict(E10_ENVELOPE)
    env.pop("beta_rad")
    with pytest.raises(ValueError, match="beta_rad"):
        sample_envelope(env, 10)
    with pytest.raises(ValueError, match="inertia_errors"):
        F16AssumedModel(F16Model(xcg=0.25), inertia_errors=(1, 2), fit=None)
