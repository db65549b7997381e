"""The controllers' assumed model of the GHV two-loop NDI laws (E1-E4), ROS-free.

One concept: the model of the vehicle that the position- and velocity-level NDI components
invert. It is the least-squares fit of the truth aerodynamic database at the trim point
(``ghv_ros.models.ghv.assumed_model.assumed_models_at_trim``, cached per process and flight
condition: the trim and the fit take ~1 s and are deterministic), perturbed per Table 5.1 by
``perturbed(·, seed)`` (every coefficient moved uniformly within max(Table 5.1 bound,
``min_relative`` of its value), the control-effectiveness rows scaled within ±20 %, Δḡ = 0.2).

Used by the in-process runner (``ghv_ros.sim.runner``) and by the NDI nodes
(``nodes/ndi_common.declare_assumed_model``), so that a graph run and an in-process run of the
same parameters invert the same model bit for bit.

Units: Mach number, altitude ft; the model's own units (``AssumedModel6Dof``).
"""

from __future__ import annotations

from functools import lru_cache
from typing import TYPE_CHECKING

from ghv_ros.runtime.parameters import ParamSpec

if TYPE_CHECKING:
    from ghv_ros.models.ghv.assumed_model import AssumedModel6Dof

# The model is imported where it is used: the launcher reads ASSUMED_MODEL_PARAMETERS to check
# the parameter files before any node starts, and need not load numba for that.

__all__ = ["ASSUMED_MODEL_PARAMETERS", "controller_assumed_model", "assumed_model_of"]

#: The NDI nodes' parameters of the assumed model (both levels of one run must give the same).
ASSUMED_MODEL_PARAMETERS = (
    ParamSpec("assumed.uncertainty_seed", 1, "seed of the Table 5.1 perturbation of the controllers' "
              "assumed model (-1: the unperturbed fit)", "", -1, 2**62),
    ParamSpec("assumed.min_relative", 0.2, "relative floor of the Table 5.1 perturbation", "", 0.0, 1.0),
)


@lru_cache(maxsize=4)
def _nominal_assumed(mach: float, h_ft: float):
    from ghv_ros.models.ghv.assumed_model import assumed_models_at_trim

    tr, m6, _, _ = assumed_models_at_trim(mach, h_ft)
    return tr, m6


def controller_assumed_model(mach: float = 6.0, h_ft: float = 80_000.0, seed: int | None = 1,
                             min_relative: float = 0.2) -> tuple[object, AssumedModel6Dof]:
    """(GhvTrim, the controllers' assumed model) at a flight condition: the least-squares fit
    of the truth database at trim, perturbed by ``perturbed(·, seed)`` (Table 5.1 with a 20 %
    floor, Δḡ = 0.2); ``seed=None`` returns the unperturbed fit. Both NDI components of one
    run must share the same instance (one model of the vehicle)."""
    from ghv_ros.models.ghv.assumed_model import perturbed

    tr, m6 = _nominal_assumed(float(mach), float(h_ft))
    if seed is None:
        return tr, m6
    return tr, perturbed(m6, int(seed), min_relative=min_relative)


def assumed_model_of(v: dict, mach: float, h_ft: float) -> tuple[object, AssumedModel6Dof]:
    """:func:`controller_assumed_model` of the values ``v`` of :data:`ASSUMED_MODEL_PARAMETERS`."""
    seed = v["assumed.uncertainty_seed"]
    return controller_assumed_model(mach, h_ft, None if seed < 0 else seed, v["assumed.min_relative"])
