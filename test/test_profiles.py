"""Command profiles (ROS-free)."""

import math

import pytest

from ghv_ros.scenarios.profiles import Doublet, RampHoldReturn, make_profile


def test_doublet_is_plus_then_minus_then_zero():
    d = Doublet(amplitude=2.0, start=1.0, width=3.0)
    assert [d(t) for t in (0.5, 1.0, 3.9, 4.0, 6.9, 7.0, 100.0)] == [0, 2, 2, -2, -2, 0, 0]


def test_ramp_hold_return_is_continuous():
    p = RampHoldReturn(amplitude=math.radians(8.5), start=1.0, ramp=2.0, hold=20.0)
    ts = [i * 0.001 for i in range(30000)]
    vals = [p(t) for t in ts]
    assert max(vals) == pytest.approx(math.radians(8.5))
    assert max(abs(b - a) for a, b in zip(vals, vals[1:])) < 1e-4
    assert vals[-1] == 0.0


def test_unknown_shape_or_field_is_refused_with_the_allowed_values():
    with pytest.raises(ValueError, match="allowed"):
        make_profile("square", amplitude=1.0)
    with pytest.raises(ValueError, match="width"):
        make_profile("doublet", amplitude=1.0, widht=2.0)
    with pytest.raises(ValueError, match="width"):
        Doublet(amplitude=1.0, width=0.0)
