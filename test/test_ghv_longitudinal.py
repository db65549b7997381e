"""Longitudinal GHV model (section 4.2) against the 6-DOF model for symmetric flight."""

import math

import numpy as np
import pytest

from ghv_ros.models.atmosphere import us76
from ghv_ros.models.ghv.longitudinal import GhvLongitudinal
from ghv_ros.models.ghv.six_dof import Ghv6Dof
from ghv_ros.models.ghv.trim import trim_level
from ghv_ros.models.integrators import rk4_step

LONG_IN_6DOF = [0, 2, 5, 7, 11]  # VT, θ, α, q, h in the 6-DOF state


@pytest.fixture(scope="module")
def models():
    six = Ghv6Dof()
    return six, GhvLongitudinal(six.vehicle)


@pytest.fixture(scope="module")
def trim(models):
    return trim_level(6.0, 80_000.0, models[0])


def test_interface_and_state_order(models):
    _, lon = models
    assert lon.state_names[:4] == ("VT_fps", "theta_rad", "alpha_rad", "q_rps")  # (4.1)
    assert len(lon.input_names) == 5
    x6 = np.arange(1.0, 13.0)
    np.testing.assert_array_equal(lon.from_six_dof_state(x6), [1, 3, 6, 8, 12])


def test_derivatives_match_six_dof_for_symmetric_flight(models):
    six, lon = models
    rng = np.random.default_rng(7)
    for _ in range(50):
        h = rng.uniform(70_000, 100_000)
        vt = rng.uniform(5, 8) * us76(h).a
        theta, alpha = np.radians(rng.uniform(-5, 10, size=2))
        q = np.radians(rng.uniform(-5, 5))
        df, dt = np.radians(rng.uniform(-15, 15, size=2))
        u = np.array([df, df, dt, dt, rng.uniform(0, 1)])
        x5 = np.array([vt, theta, alpha, q, h])
        x12 = lon.to_six_dof_state(x5)
        d6 = six.derivatives(0.0, x12, u)
        d5 = lon.derivatives(0.0, x5, u)
        np.testing.assert_allclose(d5, d6[LONG_IN_6DOF], rtol=1e-12, atol=1e-12)
        # Symmetric flight stays symmetric in the 6-DOF model.
        np.testing.assert_allclose(d6[[1, 3, 4, 6, 8]], 0.0, atol=1e-12)


def test_equations_4_3_to_4_6_by_hand(models, trim):
    """(4.3)-(4.6) written out from the force breakdown, away from trim."""
    _, lon = models
    x = np.array([trim.x[0] + 30.0, math.radians(4.0), math.radians(3.0), 0.02, 81_000.0])
    u = trim.u + np.array([0.01, 0.01, -0.02, -0.02, 0.05])
    f = lon.forces(x, u)
    m, iy = lon.vehicle.mass_slug, lon.vehicle.Iyy
    gam = x[1] - x[2]
    a = x[2]
    expected = [
        f["FTx"] / m * math.cos(a) - f["D"] / m - f["g"] * math.sin(gam),  # (4.3)
        x[3],  # (4.4)
        (-f["L"] + m * f["g"] * math.cos(gam) - f["FTx"] * math.sin(a)) / (m * x[0]) + x[3],
        (f["MT"] + f["qbar"] * lon.vehicle.S_ft2 * lon.vehicle.c_ft * f["Cm"]) / iy,  # (4.6)
        x[0] * math.sin(gam),
    ]
    np.testing.assert_allclose(lon.derivatives(0.0, x, u), expected, rtol=1e-13)
    # The rate damping enters Cm through q̂ = q c̄/(2VT) (4.9): Cm changes with q.
    x0 = x.copy()
    x0[3] = 0.0
    assert lon.forces(x0, u)["Cm"] != f["Cm"]


def test_trim_of_six_dof_is_trim_of_longitudinal(models, trim):
    _, lon = models
    d = lon.derivatives(0.0, lon.from_six_dof_state(trim.x), trim.u)
    assert np.max(np.abs(d)) < 1e-9


def test_trajectory_agrees_with_six_dof(models, trim):
    """3 s with a symmetric elevon pulse and a throttle step, RK4 at 10 ms."""
    six, lon = models
    x6, x5 = trim.x.copy(), lon.from_six_dof_state(trim.x)
    dt = 0.01
    alpha_dev = 0.0
    for k in range(300):
        t = k * dt
        u = trim.u.copy()
        if 0.5 <= t < 1.0:
            u[:2] += math.radians(2.0)
        u[4] += 0.05
        x6 = rk4_step(six.derivatives, t, x6, u, dt)
        x5 = rk4_step(lon.derivatives, t, x5, u, dt)
        alpha_dev = max(alpha_dev, abs(x5[2] - trim.x[5]))
    # The motion is real (a lightly damped short period is excited), and both models follow
    # it identically.
    assert alpha_dev > math.radians(0.5)
    np.testing.assert_allclose(x5, x6[LONG_IN_6DOF], rtol=1e-9, atol=1e-9)
    assert np.max(np.abs(x6[[1, 3, 4, 6, 8]])) < 1e-9


def test_control_affine_form_4_12_to_4_14(models, trim):
    _, lon = models
    x = lon.from_six_dof_state(trim.x)
    u = trim.u
    f, g = lon.control_affine(x, u)
    assert f.shape == (5,) and g.shape == (5, 4)
    np.testing.assert_array_equal(g[[0, 1, 2, 4]], 0.0)
    np.testing.assert_allclose(f + g @ u[:4], lon.derivatives(0, x, u), rtol=1e-12, atol=1e-14)
    # gq equals the finite-difference sensitivity of q̇ to each surface.
    for j in range(4):
        up, um = u.copy(), u.copy()
        up[j] += 1e-6
        um[j] -= 1e-6
        fd = (lon.derivatives(0, x, up)[3] - lon.derivatives(0, x, um)[3]) / 2e-6
        assert g[3, j] == pytest.approx(fd, rel=1e-6)
    # Trailing-edge-down surfaces pitch the nose down.
    assert np.all(g[3] < 0)
