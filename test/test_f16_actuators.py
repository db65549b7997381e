"""F-16 surface actuators (vehicle.json data) and the 16-state actuated plant."""

import math

import numpy as np
import pytest

from ghv_ros.models.f16.actuators import F16Actuators, F16WithActuators
from ghv_ros.models.f16.model import F16Model
from ghv_ros.models.f16.trim import trim_wings_level
from ghv_ros.models.integrators import rk4_step


def test_defaults_from_vehicle_json():
    a = F16Actuators()
    assert a.time_constant_s == 0.0495
    assert np.degrees(a.rate_limits_rad_s) == pytest.approx([60.0, 80.0, 120.0])
    assert np.degrees(a.position_limits_rad) == pytest.approx([25.0, 21.5, 30.0])
    assert a.throttle(1.3) == 1.0 and a.throttle(-0.2) == 0.0 and a.throttle(0.4) == 0.4


def test_first_order_lag_small_step():
    a = F16Actuators()
    step = math.radians(0.5)  # small: rate 10 deg/s < 60 deg/s, linear lag
    x, dt = np.zeros(3), 1e-3
    n = 50
    for _ in range(n):
        x = rk4_step(a.derivatives, 0.0, x, np.array([step, 0.0, 0.0]), dt)
    assert x[0] / step == pytest.approx(1.0 - math.exp(-n * dt / 0.0495), rel=1e-9)


def test_rate_and_position_limits():
    a = F16Actuators()
    rates = a.derivatives(0.0, np.zeros(3), np.radians([20.0, -20.0, 30.0]))
    assert np.degrees(rates) == pytest.approx([60.0, -80.0, 120.0])
    # command beyond the travel: position converges to the limit, never past it
    x, dt = np.zeros(3), 1e-3
    for _ in range(2000):
        x = rk4_step(a.derivatives, 0.0, x, np.radians([90.0, -90.0, 90.0]), dt)
    assert np.degrees(x) == pytest.approx([25.0, -21.5, 30.0], abs=1e-6)
    assert np.all(np.abs(x) <= np.array(a.position_limits_rad) + 1e-12)


def test_validation():
    with pytest.raises(ValueError, match="time_constant_s"):
        F16Actuators(time_constant_s=0.0)
    with pytest.raises(ValueError, match="rate_limits_rad_s"):
        F16Actuators(rate_limits_rad_s=(1.0, -1.0, 1.0))
    with pytest.raises(ValueError, match="throttle_limits"):
        F16Actuators(throttle_limits=(1.0, 0.0))


def test_actuated_plant_holds_trim():
    m = F16Model(xcg=0.25)
    tr = trim_wings_level(m, 750.0, 20000.0)
    plant = F16WithActuators(m)
    x = plant.initial_state(tr.x, tr.u)
    assert len(plant.state_names) == 16 == x.size
    xd = plant.derivatives(0.0, x, tr.u)
    assert np.abs(xd[[0, 1, 2, 6, 7, 8]]).max() < 1e-10 and np.abs(xd[13:]).max() == 0.0
    assert np.allclose(xd[:13], m.derivatives(0.0, tr.x, tr.u))
