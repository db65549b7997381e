"""Stevens & Lewis F-16 plant (13 states), trim, actuators and the section 7.5.1 assumed model.

Modules: ``tables`` (aerodynamic data lookups), ``atmosphere`` (``ADC``), ``engine``
(throttle gearing, power lag, thrust), ``model`` (``F16Model``), ``actuators``
(``F16Actuators``, ``F16WithActuators``), ``trim`` (wings-level, coordinated-turn and pull-up
trims), ``assumed_model`` (``F16AssumedModel``: C f_hat(x) and C g(x) for the sampled-data law).
"""

from .actuators import F16Actuators, F16WithActuators
from .assumed_model import F16AssumedModel, fit_assumed_coefficients
from .model import F16Model, controls_from_deg
from .trim import TrimResult, trim, trim_coordinated_turn, trim_pull_up, trim_wings_level

__all__ = [
    "F16Model", "controls_from_deg", "F16Actuators", "F16WithActuators", "F16AssumedModel",
    "fit_assumed_coefficients", "TrimResult", "trim", "trim_wings_level",
    "trim_coordinated_turn", "trim_pull_up",
]
