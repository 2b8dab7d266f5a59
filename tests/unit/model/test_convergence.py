"""The sub-step count comes from a convergence test, not from habit."""
from __future__ import annotations

import numpy as np
import pytest

from hydrotest_model import Rig
from hydrotest_model.convergence import (
    converged_substeps,
    convergence_study,
    relative_errors,
    simulate,
    standard_excitations,
)
from hydrotest_model.integration import CONVERGENCE_TOLERANCE, RK4_LAMBDA_H, substeps_for

DT = 1e-4
CASES = [(1000.0, 0.0), (300.0, 0.0), (100.0, 0.0), (1000.0, 3e3), (100.0, 3e3)]


def variant(rig: Rig, f_v: float, F_R: float) -> Rig:
    n = rig.n_actuators
    return rig.replace(valve_bandwidth_hz=np.full(n, f_v), dry_friction=np.full(n, F_R))


@pytest.mark.parametrize(('f_v', 'F_R'), CASES)
def test_substeps_for_meets_the_convergence_test(rig: Rig, f_v: float, F_R: float) -> None:
    """Never fewer sub-steps than the test needs; without friction exactly as many."""
    r = variant(rig, f_v, F_R)
    needed, chosen = converged_substeps(r, DT), substeps_for(r, DT)
    assert needed <= chosen
    if F_R == 0.0:
        assert needed == chosen


def test_one_substep_is_stable_but_not_accurate_at_1000_hz(rig: Rig) -> None:
    """w_v dt = 0.63: RK4 is stable, but 1 ms command steps ring the spool 8x off tolerance."""
    U = standard_excitations(rig, DT)['steps']
    one, two, four = convergence_study(rig, U, DT, (1, 2, 4))
    assert rig.valve_omega[0] * DT == pytest.approx(0.628, rel=1e-3)
    assert one.spool > 5 * CONVERGENCE_TOLERANCE
    assert two.worst < CONVERGENCE_TOLERANCE
    assert 12.0 < one.spool / two.spool < 20.0          # 4th order in the spool: 2^4 = 16
    assert four.worst < two.worst
    assert substeps_for(rig, DT) == 2 == int(np.ceil(0.628 / RK4_LAMBDA_H))


def test_errors_are_relative_to_the_excursion(rig_l8: Rig) -> None:
    U = standard_excitations(rig_l8, DT)['burst']
    X = simulate(rig_l8, U, DT, 2)
    assert relative_errors(rig_l8, X, X, 2).worst == 0.0
    X_off = X.copy()
    X_off[:, 2] += 1e-3 * np.max(np.abs(X[:, 2]))
    assert relative_errors(rig_l8, X_off, X, 2).pose == pytest.approx(1e-3, rel=0.05)
