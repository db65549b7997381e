"""PlantComponent.advance (the plant node's compiled steps) against its own step(), bit for bit.

The plant node and ``ghv sim`` integrate each output instant with ``advance(n)``; ``step()`` is
the Python composition of section 1.4.1 (delay -> actuators -> RK4) that the module docstring
of ``stages/plant.py`` specifies. Both must give the same numbers exactly, including with
commands beyond the surface limits, disturbance pulses, no input delay and the E11 actuators.
"""

from __future__ import annotations

import numpy as np
import pytest

from ghv_ros.stages.plant import ACTUATOR_MODELS, PlantComponent, PlantConfig
from ghv_ros.models.disturbances import DisturbancePulse, DisturbanceSchedule

CASES = {
    "E3 set-up": dict(unstart_enabled=False),
    "pulses": dict(unstart_enabled=False, disturbance=DisturbanceSchedule(
        [DisturbancePulse("z", 0.0305, 0.05, 2500.0), DisturbancePulse("y", 0.07, 0.02, -2000.0, kind="moment")])),
    "no delay": dict(unstart_enabled=False, delay_s=0.0),
    "E11 actuators": dict(unstart_enabled=False, delay_s=0.0, **ACTUATOR_MODELS["direct"]),
    "inlet model (Python path)": dict(unstart_enabled=True),
}


def _fly(plant: PlantComponent, compiled: bool) -> list[np.ndarray]:
    rng = np.random.default_rng(7)
    out = []
    for k in range(30):  # 30 output instants of 10 steps, a new command each, some beyond ±30 deg
        plant.set_command(np.radians(rng.uniform(-40.0, 40.0, 4)), float(rng.uniform(0.0, 1.0)))
        if compiled:
            plant.advance(10)
        else:
            for _ in range(10):
                plant.step()
        position, rate, commanded, _, _ = plant.actuator_state()
        out.append(np.concatenate([plant.x, position, rate, commanded, [plant.t, plant.step_count]]))
    return out


@pytest.mark.parametrize("case", list(CASES))
def test_advance_equals_repeated_step_bit_for_bit(case):
    plant = PlantComponent(PlantConfig(**CASES[case]))
    # the compiled path is the one under test (advance falls back to step() with an inlet model)
    assert (plant.inlet is None and plant.model.aero.use_generated) == ("inlet" not in case)
    a = _fly(plant, compiled=True)
    b = _fly(PlantComponent(PlantConfig(**CASES[case])), compiled=False)
    for k, (u, v) in enumerate(zip(a, b)):
        assert np.array_equal(u, v), f"{case}: instant {k} differs by {np.max(np.abs(u - v)):.3g}"
    assert np.max(np.abs(np.diff(np.array(a)[:, 5]))) > 1e-6  # alpha moved: the commands acted
