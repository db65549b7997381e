"""Pitch-rate command selection (4.32)-(4.43) with the E5 gains aq = −15, bq = 15, Kθ = 2."""

import numpy as np
import pytest

from ghv_ros.control.command_selection import PitchRateCommand
from ghv_ros.control.reference_model import ReferenceModel

D2R = np.pi / 180.0


def ramp_hold_return(t):
    """θ*d: ramp to 8.5 deg in 5 s, hold, ramp back (E5 shape); returns (θ*, θ̇*)."""
    rate = 8.5 * D2R / 5.0
    if t < 5.0:
        return rate * t, rate
    if t < 25.0:
        return 8.5 * D2R, 0.0
    if t < 30.0:
        return 8.5 * D2R - rate * (t - 25.0), -rate
    return 0.0, 0.0


def closed_loop(q_limit, tf=40.0, T=0.01):
    """Ideal rate loop q = qm (eq = 0); qm from (4.32); θ̇ = q."""
    cmd = PitchRateCommand(2.0, q_limit, T)
    ref = ReferenceModel([[-15.0]], [[15.0]], T)
    theta, log = 0.0, []
    for k in range(int(round(tf / T))):
        ts, tsd = ramp_hold_return(k * T)
        qd = cmd.step(ts, tsd, theta)
        qm, _ = ref.step([qd])
        log.append((ts, theta, qd, qm[0], cmd.last["theta_d"]))
        theta += T * qm[0]
    return np.array(log)


def test_unsaturated_law_is_4_39_and_theta_d_equals_theta_star():
    cmd = PitchRateCommand(2.0, 1.0, 0.01)
    rng = np.random.default_rng(0)
    for _ in range(100):
        ts, tsd, th = rng.normal(size=3) * 0.05
        qd = cmd.step(ts, tsd, th)
        assert qd == pytest.approx(tsd + 2.0 * (ts - th))
        assert cmd.last["theta_d"] == ts and cmd.offset == 0.0


def test_saturation_4_41_4_42():
    cmd = PitchRateCommand(2.0, 0.05, 0.1)
    qd = cmd.step(0.5, 0.0, 0.0)                 # demand 1.0 rad/s > q̄d
    assert qd == 0.05
    # θd moved at −Kθ eθ for one step: δ = −0.1·2·0.5
    assert cmd.offset == pytest.approx(-0.1)
    assert cmd.step(-0.5, 0.0, 0.0) == -0.05


def test_tracks_attitude_without_limit():
    log = closed_loop(q_limit=1.0)
    err = np.abs(log[:, 0] - log[:, 1])
    assert err[2000:2500].max() < 0.01 * D2R            # hold phase converged
    assert err.max() < 0.5 * D2R


def test_rate_limit_respected_and_theta_tracks_theta_d():
    """With q̄d below the ramp rate, qd and hence qm stay within ±q̄d and θ tracks θd. Literal
    (4.41): θd moves at −Kθeθ while saturated and at θ̇*d afterwards, so the offset θd − θ*d
    gained in saturation is kept (θ holds 4.58 deg instead of 8.5 deg here)."""
    q_limit = 1.0 * D2R                                 # below the ramp rate 1.7 deg/s
    log = closed_loop(q_limit=q_limit)
    assert np.abs(log[:, 2]).max() <= q_limit + 1e-15   # qd within ±q̄d (4.42)
    assert np.abs(log[:, 3]).max() <= q_limit + 1e-12   # hence qm bounded a priori
    assert np.abs(log[1000:2500, 1] - log[1000:2500, 4]).max() < 0.01 * D2R   # θ → θd
    offset = log[2400, 4] - log[2400, 0]
    assert offset < -1.0 * D2R                          # permanent θd − θ*d after saturation
    np.testing.assert_allclose(log[1000:2500, 4] - log[1000:2500, 0], offset, atol=1e-12)


def test_validation():
    with pytest.raises(ValueError, match="k_theta"):
        PitchRateCommand(0.0, 1.0, 0.01)
    with pytest.raises(ValueError, match="q_limit"):
        PitchRateCommand(2.0, -1.0, 0.01)
