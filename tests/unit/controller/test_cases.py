"""The four cases of Table 1 and their models."""
from __future__ import annotations

from hydrotest_controller import Case
from hydrotest_model.enums import HydraulicsModel, MechanicsModel


def test_table_1() -> None:
    L, N = MechanicsModel.LINEAR, MechanicsModel.NONLINEAR
    lh, nh = HydraulicsModel.LINEAR, HydraulicsModel.NONLINEAR
    assert [(c.mechanics, c.hydraulics, c.equation) for c in Case] == [
        (L, lh, '7a'), (L, nh, '7b'), (N, lh, '7c'), (N, nh, '7d')]
    for case in Case:
        assert Case.from_models(case.mechanics, case.hydraulics) is case
    assert Case['IV'] is Case.IV
