"""Second-order actuators (limits never exceeded) and the input delay FIFO."""

import math

import numpy as np
import pytest

from ghv_ros.models.actuators import SecondOrderActuators
from ghv_ros.models.delay import InputDelay

DT = 1e-3


def run(act, commands, n_sub=None):
    pos, rate = [], []
    for c in commands:
        act.step(c, DT, n_sub)
        pos.append(act.position.copy())
        rate.append(act.rate.copy())
    return np.array(pos), np.array(rate)


def test_small_signal_response_is_the_second_order_model():
    # Unsaturated 0.1 deg step: compare with the exact step response of ωn²/(s²+2ζωn s+ωn²).
    act = SecondOrderActuators(n=1)
    amp = math.radians(0.1)
    pos, _ = run(act, [[amp]] * 200)  # default sub-steps: exact ZOH in the linear range
    zeta, wn = 0.7, 2 * math.pi * 25
    t = DT * np.arange(1, 201)
    wd = wn * math.sqrt(1 - zeta**2)
    exact = amp * (1 - np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta * wn / wd * np.sin(wd * t)))
    assert np.max(np.abs(pos[:, 0] - exact)) < 1e-9 * amp
    # overshoot of ζ = 0.7: exp(-πζ/√(1-ζ²)) = 4.6 %
    assert np.max(pos) / amp == pytest.approx(1 + math.exp(-math.pi * zeta / math.sqrt(1 - zeta**2)), abs=0.01)


def test_limits_are_never_exceeded_under_aggressive_commands():
    act = SecondOrderActuators(n=4)
    rng = np.random.default_rng(0)
    cmds = []
    for k in range(3000):  # bang-bang, ramps beyond the stops, random jumps
        cmds.append(np.radians([60 * np.sign(math.sin(k / 50)), 45 * math.sin(k / 7),
                                rng.uniform(-90, 90), 31.0 if k < 1500 else -31.0]))
    pos, rate = run(act, cmds)
    assert np.all(np.abs(pos) <= math.radians(30.0) + 1e-15)
    assert np.all(np.abs(rate) <= math.radians(100.0) + 1e-15)
    # the rate implied by consecutive positions respects the limit too
    assert np.all(np.abs(np.diff(pos, axis=0)) / DT <= math.radians(100.0) * (1 + 1e-12))
    # and the limits are actually reached (the test would be empty otherwise)
    assert np.max(np.abs(pos)) == pytest.approx(math.radians(30.0))
    assert np.max(np.abs(rate)) == pytest.approx(math.radians(100.0))


def test_rate_limited_slew_takes_the_expected_time():
    act = SecondOrderActuators(n=1)
    pos, _ = run(act, [[math.radians(20.0)]] * 400)
    # 20 deg at 100 deg/s needs ≥ 0.2 s
    k = np.argmax(pos[:, 0] >= math.radians(19.0))
    assert 0.19 <= (k + 1) * DT <= 0.25


def test_configurable_and_validated():
    act = SecondOrderActuators(n=2, zeta=1.0, wn_rps=50.0, position_limit_deg=10.0,
                               rate_limit_dps=20.0)
    pos, rate = run(act, [[1.0, -1.0]] * 2000)
    assert np.allclose(pos[-1], np.radians([10.0, -10.0]))
    assert np.max(np.abs(rate)) <= math.radians(20.0) + 1e-15
    with pytest.raises(ValueError, match="zeta"):
        SecondOrderActuators(zeta=0.0)
    with pytest.raises(ValueError, match="rate_limit_dps"):
        SecondOrderActuators(rate_limit_dps=-1.0)
    with pytest.raises(ValueError, match="initial_position_rad"):
        SecondOrderActuators(n=1, initial_position_rad=[1.0])


def test_delay_is_exactly_ten_steps():
    d = InputDelay(0.01, DT, initial=[7.0, 8.0])
    assert d.n_samples == 10
    outs = [d.push([k, -k]) for k in range(30)]
    assert np.allclose(outs[9], [7.0, 8.0])  # still the initial value
    for k in range(10, 30):
        assert np.allclose(outs[k], [k - 10, -(k - 10)])


def test_delay_zero_and_validation():
    d = InputDelay(0.0, DT, initial=[0.0])
    assert d.push([3.0])[0] == 3.0
    with pytest.raises(ValueError, match="whole multiple"):
        InputDelay(0.0105, DT)
    with pytest.raises(ValueError, match="shape"):
        InputDelay(0.01, DT, initial=[0.0]).push([1.0, 2.0])
