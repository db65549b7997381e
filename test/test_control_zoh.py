"""Sampler and zero-order hold wrapper (sections 7.5.2, 7.6)."""

import numpy as np
import pytest

from ghv_ros.control.zoh import SampleAndHold


def test_samples_at_period_and_holds_between():
    calls = []

    def law(k):
        calls.append(k)
        return np.array([float(k)])

    held = SampleAndHold(law, 0.1)
    dt, out = 0.01, []
    for k in range(100):                      # 1 s at 100 Hz: 10 sampling instants
        out.append(held(k * dt, k)[0])
    assert calls == list(range(0, 100, 10))
    np.testing.assert_allclose(held.sample_times, np.arange(10) * 0.1, atol=1e-12)
    for k, v in enumerate(out):               # value held over each period
        assert v == 10 * (k // 10)


def test_float_accumulated_time_neither_skips_nor_doubles():
    n = 0

    def law():
        nonlocal n
        n += 1
        return np.zeros(1)

    held = SampleAndHold(law, 0.01)
    t = 0.0
    for _ in range(10000):                    # t accumulated in float, dt = T/10
        held(t)
        t += 0.001
    assert n == 1000


def test_validation():
    with pytest.raises(ValueError, match="period"):
        SampleAndHold(lambda: 0, 0.0)
    with pytest.raises(ValueError, match="law_dt"):
        SampleAndHold(lambda: 0, 0.1, law_dt=0.01)
    with pytest.raises(ValueError, match="callable"):
        SampleAndHold(3, 0.1)
