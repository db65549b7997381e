"""The longitudinal plant component (E5/E6's truth plant) against the 6-DOF plant component in
symmetric flight, and what it refuses."""

import numpy as np
import pytest

from ghv_ros.stages.longitudinal_plant import LongitudinalPlantComponent
from ghv_ros.stages.plant import PlantComponent, PlantConfig
from ghv_ros.models.disturbances import parse_pulses


def test_follows_the_six_dof_plant_through_a_symmetric_doublet():
    lon = LongitudinalPlantComponent(PlantConfig(unstart_enabled=False))
    six = PlantComponent(PlantConfig(unstart_enabled=False))
    np.testing.assert_array_equal(lon.x, six.x)
    trim = six.trim.u[:4].copy()
    worst = 0.0
    for k in range(1500):                                  # 1.5 s at 1 ms, command at 100 Hz
        if k % 10 == 0:
            d = np.radians(3.0) * (1.0 if 100 <= k < 500 else -1.0 if 500 <= k < 900 else 0.0)
            cmd = trim + np.array([d, d, 0.5 * d, 0.5 * d])
            lon.set_command(cmd)
            six.set_command(cmd)
        lon.step()
        six.step()
        rows = [0, 1, 2, 3, 4, 5, 6, 7, 8, 11]               # north, east: not integrated
        worst = max(worst, np.max(np.abs(lon.x - six.x)[rows] / np.maximum(1.0, np.abs(six.x[rows]))))
    assert lon.t == six.t == pytest.approx(1.5)
    assert abs(np.degrees(six.x[5] - six.trim.x[5])) > 0.5        # the doublet moved α
    assert worst < 1e-8
    np.testing.assert_array_equal(lon.actuator_state()[0], six.actuator_state()[0])
    f = lon.truth_fields()
    assert f["beta"] == f["p"] == f["r"] == f["phi"] == 0.0 and 5.9 < f["mach"] < 6.1


def test_refuses_what_it_does_not_model():
    with pytest.raises(ValueError, match="unstart_enabled"):
        LongitudinalPlantComponent(PlantConfig(unstart_enabled=True))
    with pytest.raises(ValueError, match="disturbance"):
        LongitudinalPlantComponent(PlantConfig(unstart_enabled=False,
                                               disturbance=parse_pulses("z force 1 1 500")))
