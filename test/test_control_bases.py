"""Basis functions (2.49)-(2.51) and the F-16 basis of section 7.5.1."""

import numpy as np

from ghv_ros.control.bases import (F16_RATE_BASIS_SIZE, POSITION_BASIS_SIZE, VELOCITY_BASIS_SIZE,
                                   f16_rate_basis, output_powers, position_level_basis,
                                   velocity_level_basis)


def test_position_basis_2_49():
    qbar, VT, a, b = 1500.0, 5800.0, np.deg2rad(3.0), np.deg2rad(-1.0)
    bp = position_level_basis(qbar, VT, a, b)
    assert bp.shape == (POSITION_BASIS_SIZE,) == (5,)
    s = qbar / (VT * np.cos(b))
    np.testing.assert_allclose(bp, [s, s * a, s * a * a, qbar / VT, qbar / VT * b], rtol=1e-15)


def test_velocity_basis_2_50_layout_matches_gain_blocks():
    """17 entries: 7 in the 1e-5 block of (2.55) (MT, q̄, q̄/VT·xv) and 10 in the 1e-3 block."""
    MT = [10.0, -20.0, 30.0]
    qbar, VT, p, q, r, a, b = 1500.0, 5800.0, 0.1, -0.05, 0.02, 0.05, -0.01
    bv = velocity_level_basis(MT, qbar, VT, p, q, r, a, b)
    assert bv.shape == (VELOCITY_BASIS_SIZE,) == (17,)
    np.testing.assert_allclose(bv[:3], MT)
    assert bv[3] == qbar
    np.testing.assert_allclose(bv[4:7], qbar / VT * np.array([p, q, r]))
    np.testing.assert_allclose(bv[7:11], [p * q, q * r, p * r, p * p - r * r])
    np.testing.assert_allclose(bv[11:13], qbar * np.array([a, b]))
    np.testing.assert_allclose(bv[13:15], qbar * output_powers(a, b, 2))
    np.testing.assert_allclose(bv[15:17], qbar * np.array([a**3, b**3]))
    gamma_wv = np.diag(np.r_[np.full(7, 1e-5), np.full(10, 1e-3)])
    assert gamma_wv.shape == (bv.size, bv.size)


def test_f16_basis_7_5_1():
    VT, a, b, p, q, r = 750.0, 0.1, 0.02, 0.3, -0.1, 0.05
    bb, cb = 30.0, 11.32
    v = f16_rate_basis(VT, a, b, p, q, r, bb, cb)
    assert v.shape == (F16_RATE_BASIS_SIZE,) == (16,)
    assert v[3] == 1.0 and v[0] == b and v[4] == a
    np.testing.assert_allclose(v[8], cb / (2 * VT) * a**3 * q)
    np.testing.assert_allclose(v[15], r * r - p * p)
