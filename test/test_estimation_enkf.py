"""EnKF (4.133)-(4.137) and its vectorised model: equations, validation, seeding."""

import copy
import math

import numpy as np
import pytest

from ghv_ros.estimation.batch_model import LongitudinalBatch, SixDofBatch
from ghv_ros.estimation.enkf import (HIGH_NOISE_RATE_QF_DPS2, EnkfConfig, EnsembleKalmanFilter,
                                      experiment_noise)
from ghv_ros.models.ghv.assumed_model import (TABLE_4_1, assumed_models_at_trim, perturbed)

D2R = math.pi / 180.0


@pytest.fixture(scope="module")
def models():
    tr, m6, ml, _ = assumed_models_at_trim()
    return tr, perturbed(m6, 5), perturbed(ml, 5, TABLE_4_1, delta_g_bar=0.1)


def test_batch_six_dof_equals_scalar_assumed_model(models):
    tr, m6, _ = models
    rng = np.random.default_rng(0)
    spread = np.array([200.0, 0.5, 0.3, 1.0, 0.05, 0.08, 0.5, 0.2, 0.3])
    x = tr.x[:9] + rng.standard_normal((20, 9)) * spread
    u = tr.u + np.r_[rng.standard_normal(4) * 0.05, 0.1]
    batch = SixDofBatch(m6.coeffs, m6.known.vehicle).xdot(x, u[:4], u[4], 83_000.0)
    for i in range(x.shape[0]):
        ref = m6.xdot(np.r_[x[i], 0.0, 0.0, 83_000.0], u)
        np.testing.assert_allclose(batch[i], ref, rtol=1e-12, atol=1e-15)


def test_batch_longitudinal_equals_scalar_assumed_model(models):
    tr, _, ml = models
    rng = np.random.default_rng(1)
    x = tr.x[[0, 2, 5, 7]] + rng.standard_normal((20, 4)) * [200.0, 0.2, 0.08, 0.2]
    u = tr.u + np.r_[rng.standard_normal(4) * 0.05, -0.05]
    batch = LongitudinalBatch(ml.coeffs, ml.known.vehicle).xdot(x, u[:4], u[4], 79_000.0)
    for i in range(x.shape[0]):
        x5 = np.r_[x[i], 79_000.0]
        ref = ml.f_hat(x5, u[4]) + ml.g_hat(x5) @ u[:4]
        np.testing.assert_allclose(batch[i], ref, rtol=1e-12, atol=1e-15)


def test_experiment_noise_reads_the_printed_matrices():
    qf, rf = experiment_noise("E5", "low")
    np.testing.assert_allclose(qf, [50.0, 1e-5 * D2R**2, 0.01 * D2R**2, 4.0 * D2R**2])
    np.testing.assert_allclose(rf, [7.07**2, 1e-6 * D2R**2, (0.1 * D2R) ** 2])
    qf, rf = experiment_noise("E7", "high")
    assert qf.shape == (9,) and rf.shape == (7,)
    assert qf[0] == 1.0 and qf[2] == pytest.approx(0.1 * D2R**2)
    np.testing.assert_allclose(rf[4:], (0.5 * D2R) ** 2)
    qf, rf = experiment_noise("E9")
    assert qf[0] == 30.0 and rf[0] == pytest.approx(3.16**2)
    _, rf_rad = experiment_noise("E5", "low", angle_unit="rad")
    assert rf_rad[1] == 1e-6
    with pytest.raises(ValueError, match="experiment"):
        experiment_noise("E6")


def test_consistent_qf_filters_the_rates_at_high_noise_only():
    """The "consistent" Qf: (5.145) everywhere, and in E7 at high noise rate entries of
    0.02 (deg/s)² instead of the printed 4 (reasons in ``experiment_noise``); E5, E9 and
    "printed" keep 4."""
    assert HIGH_NOISE_RATE_QF_DPS2 == 0.02
    low, _ = experiment_noise("E7", "low", qf_variant="consistent")
    high, _ = experiment_noise("E7", "high", qf_variant="consistent")
    np.testing.assert_allclose(low[6:9], 4.0 * D2R**2)
    np.testing.assert_allclose(high[6:9], 0.02 * D2R**2)
    np.testing.assert_array_equal(low[:6], high[:6])
    np.testing.assert_allclose(experiment_noise("E7", "high")[0][6:9], 4.0 * D2R**2)  # printed
    np.testing.assert_allclose(experiment_noise("E5", "high", qf_variant="consistent")[0][3],
                               4.0 * D2R**2)
    np.testing.assert_allclose(experiment_noise("E9", "high", qf_variant="consistent")[0][6:9],
                               4.0 * D2R**2)                      # E9: one noise case


def _config(tr, **kw):
    qf, rf = experiment_noise("E5", "low")
    base = dict(model="longitudinal", qf=qf, rf=rf, x0=tr.x[[0, 2, 5, 7]],
                p0_std=np.array([7.0, 1e-4, D2R, 0.1 * D2R]), seed=11)
    base.update(kw)
    return EnkfConfig(**base)


def test_singular_or_non_symmetric_rf_is_refused(models):
    tr, _, ml = models
    with pytest.raises(ValueError, match="rf must be positive definite"):
        EnsembleKalmanFilter(_config(tr, rf=np.array([50.0, 0.0, 1e-6])), ml.coeffs)
    bad = np.diag([50.0, 1e-6, 1e-6])
    bad[0, 2] = 1.0
    with pytest.raises(ValueError, match="rf must be symmetric"):
        EnsembleKalmanFilter(_config(tr, rf=bad), ml.coeffs)
    with pytest.raises(ValueError, match="rf"):
        EnsembleKalmanFilter(_config(tr, rf=np.ones(4)), ml.coeffs)
    with pytest.raises(ValueError, match="qf must be positive semi-definite"):
        EnsembleKalmanFilter(_config(tr, qf=np.array([1.0, -1.0, 1.0, 1.0])), ml.coeffs)
    with pytest.raises(ValueError, match="n_members"):
        EnsembleKalmanFilter(_config(tr, n_members=1), ml.coeffs)
    with pytest.raises(ValueError, match="model"):
        EnsembleKalmanFilter(_config(tr, model="lateral"), ml.coeffs)


def _meas(tr, vt_off=0.0):
    return {"airspeed": tr.x[0] + vt_off, "theta": tr.x[2], "q": 0.0, "phi": 0.0,
            "psi": 0.0, "p": 0.0, "r": 0.0, "alpha": math.nan, "beta": math.nan,
            "altitude": math.nan}


def test_one_step_matches_equations_4_133_to_4_137(models):
    """Re-derive one forecast/update step with the filter's own random stream."""
    tr, _, ml = models
    f = EnsembleKalmanFilter(_config(tr, n_members=50, integrator="euler"), ml.coeffs,
                             ml.known.vehicle)
    f.step(0.0, _meas(tr), tr.u)
    x_prev = f.ensemble.copy()
    rng = copy.deepcopy(f.rng)
    meas = _meas(tr, vt_off=3.0)
    out = f.step(0.01, meas, tr.u)
    # forecast (4.135): Euler step of f̂ + ĝu, plus N(0, Qf)
    qf, rf = np.diag(experiment_noise("E5", "low")[0]), np.diag(experiment_noise("E5", "low")[1])
    model = LongitudinalBatch(ml.coeffs, ml.known.vehicle)
    xf = x_prev + 0.01 * model.xdot(x_prev, tr.u[:4], tr.u[4], 80_000.0)
    w, v = np.linalg.eigh(qf)
    xf = xf + rng.standard_normal(xf.shape) @ (v * np.sqrt(w)).T
    # (4.134) sample covariance of the forecast, (4.136) perturbed measurements
    p = np.cov(xf.T, ddof=1)
    c = np.zeros((3, 4))
    c[0, 0] = c[1, 1] = c[2, 3] = 1.0
    y = np.array([meas["airspeed"], meas["theta"], meas["q"]])
    yi = y + rng.standard_normal((50, 3)) @ np.linalg.cholesky(rf).T
    k = p @ c.T @ np.linalg.inv(c @ p @ c.T + rf)
    expected = xf + (yi - xf @ c.T) @ k.T  # (4.137)
    np.testing.assert_allclose(f.ensemble, expected, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(out.x_hat[[0, 2, 5, 7]], expected.mean(axis=0), rtol=1e-12)
    np.testing.assert_allclose(out.std[[0, 2, 5, 7]], np.sqrt(np.diag(np.cov(expected.T))),
                               rtol=1e-9)
    np.testing.assert_allclose(out.innovation, y - (xf @ c.T).mean(axis=0), rtol=1e-9)
    assert np.isnan(out.std[9]) and out.diagnostics["passthrough_mask"][5] == 0.0


def test_same_seed_same_numbers_different_seed_different(models):
    tr, _, ml = models

    def run(seed):
        f = EnsembleKalmanFilter(_config(tr, seed=seed), ml.coeffs, ml.known.vehicle)
        return np.array([f.step(0.01 * k, _meas(tr), tr.u).x_hat for k in range(20)])

    a, b, c = run(3), run(3), run(4)
    np.testing.assert_array_equal(a, b)
    assert np.max(np.abs(a[:, 5] - c[:, 5])) > 1e-6


def test_missing_channels_give_a_pure_forecast(models):
    tr, _, ml = models
    f = EnsembleKalmanFilter(_config(tr), ml.coeffs, ml.known.vehicle)
    f.step(0.0, _meas(tr), tr.u)
    s0 = f.covariance()[0, 0]
    nan_meas = {k: math.nan for k in _meas(tr)}
    out = f.step(0.01, nan_meas, tr.u)
    assert np.all(np.isnan(out.innovation)) and math.isnan(out.diagnostics["nis"])
    # no update: the VT spread grows by Qf (50 ft²/s²) instead of shrinking
    assert f.covariance()[0, 0] > s0 + 25.0
    with pytest.raises(ValueError, match="t"):
        f.step(0.01, _meas(tr), tr.u)


def test_six_dof_filter_runs_and_reports_shapes(models):
    tr, m6, _ = models
    qf, rf = experiment_noise("E7", "low")
    f = EnsembleKalmanFilter(EnkfConfig(model="six_dof", qf=qf, rf=rf, x0=tr.x[:9],
                                        p0_std=np.full(9, 1e-3), seed=2),
                             m6.coeffs, m6.known.vehicle)
    meas = _meas(tr)
    out = None
    for k in range(5):
        out = f.step(0.01 * k, meas, (tr.u[:4], tr.u[4]))
    assert out.x_hat.shape == (12,) and out.std.shape == (12,)
    assert out.innovation.shape == (7,)
    assert f.ensemble.shape == (100, 9)
    assert out.diagnostics["ensemble_finite"] == 1.0
