"""The sampling schedule shared by the ROS graph and the in-process runner."""

import pytest

from ghv_ros.runtime.schedule import InputSpec, TickInputs, is_due, latest_sample, period_ns


def test_periods_are_integer_nanoseconds():
    assert period_ns(rate_hz=100.0) == 10_000_000
    assert period_ns(period_s=0.4) == 400_000_000
    with pytest.raises(ValueError, match="microseconds"):
        period_ns(period_s=1e-7)
    with pytest.raises(ValueError):
        period_ns(rate_hz=0.0)


def test_latest_sample_and_due():
    p = period_ns(period_s=0.4)
    assert latest_sample(period_ns(period_s=0.39), p) == 0
    assert latest_sample(p, p) == p
    assert latest_sample(p + 1, p) == p
    assert is_due(3 * p, p) and not is_due(3 * p + 10_000_000, p)


def test_same_instant_producer_is_required_and_slower_one_uses_its_last_sample():
    fast, slow = period_ns(rate_hz=100.0), period_ns(period_s=0.4)
    tick = TickInputs([InputSpec("estimate", fast), InputSpec("rates", slow)])
    t = 5 * slow + 3 * fast  # 2.03 s: the slow producer last ran at 2.0 s
    assert set(tick.missing(t)) == {"estimate", "rates"}
    tick.add("rates", 5 * slow, "r@2.0")
    assert tick.missing(t) == ["estimate"]
    tick.add("estimate", t - fast, "e@2.02")  # the previous sample does not do
    assert not tick.ready(t)
    assert tick.add("estimate", t, "e@2.03") and not tick.add("estimate", t, "dup")
    assert tick.ready(t)
    assert tick.get("estimate", t) == "e@2.03" and tick.get("rates", t) == "r@2.0"


def test_optional_inputs_never_block():
    tick = TickInputs([InputSpec("disturbance", period_ns(rate_hz=100.0), required=False)])
    assert tick.ready(0) and tick.get("disturbance", 0) is None


def test_a_lagged_input_needs_the_previous_sample_and_nothing_before_the_first():
    """The estimator of the observer-based experiments reads the velocity stage's command of
    t − P (InputSpec.lag_samples = 1): at t = 0 it needs none, at t = k·P the one of (k − 1)·P,
    never the one of t (which does not exist yet when the estimator runs)."""
    p = period_ns(rate_hz=100.0)
    tick = TickInputs([InputSpec("meas", p), InputSpec("cmd", p, lag_samples=1)])
    assert tick.missing(0) == ["meas"] and tick.get("cmd", 0) is None and not tick.needed("cmd", 0)
    tick.add("meas", 0, "y0")
    assert tick.ready(0)
    tick.add("meas", p, "y1")
    tick.add("cmd", p, "u1")           # the command of t = P: not what t = P needs
    assert tick.missing(p) == ["cmd"]
    tick.add("cmd", 0, "u0")
    assert tick.ready(p) and tick.get("cmd", p) == "u0"
    tick.release(p)
    assert tick.get("cmd", 2 * p) == "u1" and tick.needed_stamp("cmd", 2 * p) == p
