"""Stevens & Lewis F-16 plant (13 states), trim, actuators and the section 7.5.1 assumed model.

Modules: ``tables`` (aerodynamic data lookups), ``atmosphere`` (``ADC``), ``engine``
(throttle gearing, power lag, thrust), ``model`` (``F16Model``), ``actuators``
(``F16Actuators``, ``F16WithActuators``), ``trim`` (wings-level, coordinated-turn and pull-up
trims; the general ``trim.trim``), ``assumed_model`` (``F16AssumedModel``: C f_hat(x) and C g(x) for the sampled-data law).
"""

import importlib

#: Public name -> the module that defines it. Imported on first use, so that a module needing
#: only the state layout (``f16.state``) does not load the model and its tables.
_EXPORTS = {
    "F16Model": "model", "controls_from_deg": "model", "F16Actuators": "actuators",
    "F16WithActuators": "actuators", "F16AssumedModel": "assumed_model",
    "fit_assumed_coefficients": "assumed_model", "TrimResult": "trim",
    "trim_wings_level": "trim", "trim_coordinated_turn": "trim", "trim_pull_up": "trim",
}
__all__ = list(_EXPORTS)


def __getattr__(name: str):
    if name not in _EXPORTS:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(f"{__name__}.{_EXPORTS[name]}"), name)
