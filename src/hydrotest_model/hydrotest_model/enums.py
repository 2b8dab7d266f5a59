"""Model choices of the plant (enums, never strings).

The offline studies run the nonlinear plant (1a), (2a), (4a) with friction; the
controller tests run "plant = controller's model": linear or nonlinear mechanics
and hydraulics with the static valve (4b) and no friction. The integer values
are the codes stored in the compiled kernel's parameter array
(:func:`hydrotest_model.plant.plant_arrays`).
"""
from __future__ import annotations

from enum import IntEnum
from typing import NamedTuple


class MechanicsModel(IntEnum):
    """Table mechanics: nonlinear (1a) or linear about the home pose (1b)."""

    NONLINEAR = 0
    LINEAR = 1


class HydraulicsModel(IntEnum):
    """Actuator hydraulics: nonlinear (2a) or linear (2b), linearized at p = 0, x_v = 0."""

    NONLINEAR = 0
    LINEAR = 1


class ValveModel(IntEnum):
    """Servovalve: 2nd-order spool dynamics (4a) or static gain x_v = k_v u (4b)."""

    DYNAMIC = 0
    STATIC = 1


class FrictionModel(IntEnum):
    """Dry actuator friction: none, or regularized Coulomb F_R tanh(v / v_R)."""

    NONE = 0
    REGULARIZED_COULOMB = 1


class PlantModels(NamedTuple):
    """The four model choices of one plant. The default is the full nonlinear plant."""

    mechanics: MechanicsModel = MechanicsModel.NONLINEAR
    hydraulics: HydraulicsModel = HydraulicsModel.NONLINEAR
    valve: ValveModel = ValveModel.DYNAMIC
    friction: FrictionModel = FrictionModel.REGULARIZED_COULOMB


NONLINEAR_PLANT = PlantModels()
"""The default model choice: nonlinear (1a), (2a), dynamic valve (4a), friction on."""
