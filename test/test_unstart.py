"""Inlet unstart hysteresis (section 3.7.1) and the disturbance pulses."""

import math

import numpy as np
import pytest

from ghv_ros.models.disturbances import (DisturbancePulse, DisturbanceSchedule,
                                         experiment_e2_alpha, experiment_e2_beta,
                                         experiment_e4)
from ghv_ros.models.ghv.unstart import InletUnstartModel

R = math.radians


def test_mach6_limits_are_the_published_ones():
    m = InletUnstartModel()
    assert np.allclose(np.degrees(m.limits_rad(6.0)), [14.5, -5.7, 5.4])
    assert np.allclose(np.degrees(m.limits_rad(6.0, inner=True)), [4.35, -1.71, 1.62])


@pytest.mark.parametrize("shape", ["ellipse", "split"])
def test_ellipse_passes_through_the_limits(shape):
    m = InletUnstartModel(shape=shape)
    for a, b in ((14.5, 0.0), (-5.7, 0.0)):
        assert m.ellipse_value(6.0, R(a), R(b)) == pytest.approx(1.0)
        assert m.ellipse_value(6.0, R(0.3 * a), R(b), inner=True) == pytest.approx(1.0)
    centre = 0.5 * (14.5 - 5.7) if shape == "ellipse" else 0.0
    assert m.ellipse_value(6.0, R(centre), R(5.4)) == pytest.approx(1.0)


def test_hysteresis_unstart_and_restart():
    m = InletUnstartModel()
    path = [(2.0, 0.0, False),   # nominal
            (14.0, 0.0, False),  # inside the outer ellipse
            (14.6, 0.0, True),   # leaves the outer ellipse: unstart
            (8.0, 0.0, True),    # back between the ellipses: stays unstarted
            (4.5, 0.0, True),    # just outside the inner one (α_max 4.35)
            (4.2, 0.0, False),   # inside the inner one: restart
            (12.0, 3.0, False),  # between the ellipses again: stays started
            (-5.0, 3.0, True)]   # α = −5 with β = 3 leaves the outer ellipse
    for a, b, expected in path:
        assert m.update(6.0, R(a), R(b)) is expected, (a, b)


def test_unstart_exactly_at_the_outer_boundary():
    m = InletUnstartModel()
    a_max = m.limits_rad(6.0)[0]
    assert m.update(6.0, a_max * (1 - 1e-12), 0.0) is False
    assert m.update(6.0, a_max * (1 + 1e-9), 0.0) is True


def test_sizes_scale_linearly_with_mach():
    m = InletUnstartModel()
    for mach in (3.0, 6.0, 9.0):
        k = mach / 6.0
        assert np.allclose(np.degrees(m.limits_rad(mach)), np.array([14.5, -5.7, 5.4]) * k)
    # α = 10 deg is inside at Mach 6, outside at Mach 3 (outer α_max = 7.25 deg)
    assert InletUnstartModel().update(6.0, R(10.0), 0.0) is False
    assert InletUnstartModel().update(3.0, R(10.0), 0.0) is True
    # restart needs the inner ellipse of the *current* Mach: at Mach 3 α_max,inner = 2.175
    m = InletUnstartModel()
    m.reset(unstarted=True)
    assert m.update(3.0, R(2.5), 0.0) is True
    assert m.update(3.0, R(2.0), 0.0) is False


def test_validation():
    with pytest.raises(ValueError, match="inner_scale"):
        InletUnstartModel(inner_scale=1.0)
    with pytest.raises(ValueError, match="alpha"):
        InletUnstartModel(outer_deg=(-1.0, -5.0, 5.0))
    with pytest.raises(ValueError, match="shape"):
        InletUnstartModel(shape="circle")


def test_disturbance_pulses_of_the_experiments():
    f, _ = experiment_e2_alpha()(17.5)
    assert np.allclose(f, [0, 0, 1250.0])
    assert np.allclose(experiment_e2_alpha()(18.0)[0], 0.0)  # [start, start + duration)
    assert np.allclose(experiment_e2_alpha()(16.999)[0], 0.0)
    assert np.allclose(experiment_e2_beta()(20.2)[0], [0, -2000.0, 0])
    assert np.allclose(experiment_e4()(11.0)[0], [0, 0, 500.0])
    assert np.allclose(experiment_e4(recovery=True)(11.7)[0], [0, 0, 2500.0])
    s = DisturbanceSchedule([DisturbancePulse("x", 1.0, 2.0, 10.0, kind="moment"),
                             DisturbancePulse("x", 2.0, 1.0, 5.0, kind="moment")])
    assert np.allclose(s(2.5)[1], [15.0, 0, 0]) and np.allclose(s(2.5)[0], 0.0)
    with pytest.raises(ValueError, match="axis"):
        DisturbancePulse("w", 0.0, 1.0, 1.0)
