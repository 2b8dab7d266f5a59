"""Dry friction of each actuator (paper, Table 3, runs 11): regularized Coulomb.

``F = F_R tanh(v / v_R)`` along the actuator axis (v the elongation rate, v_R the
rig's ``friction_velocity``), entering the mechanics through J_x1^T. Its largest
slope ``F_R / v_R`` acts like a viscous damper: the fastest pole it adds is at most
``max(F_R / v_R) lambda_max(T_d M^-1 T_d^T)`` (:func:`friction_pole`). For the
nominal rigs (v_R = 1 mm/s; lambda_max = 8.05e-4 1/kg for l = 8, 4.38e-4 1/kg for
l = 6) the paper's largest friction F_R = 3 kN gives 2.4e3 1/s (l = 8) and
1.3e3 1/s (l = 6), below the 1000 Hz valve pole (6.28e3 rad/s). At the two
sub-steps the valve needs (h = 50 us) that is |lambda| h = 0.12 and 0.066, inside
the friction limit :data:`hydrotest_model.integration.FRICTION_LAMBDA_H` = 0.2: the
friction needs no extra sub-step up to F_R = 4.9 kN (l = 8) and 9.1 kN (l = 6). With
the 100 Hz valve (one sub-step) it is the stiffest pole and sets the count
(l = 8, 3 kN: two sub-steps); see tests/unit/model/test_friction.py.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from hydrotest_model.kinematics import T_d
from hydrotest_model.mechanics import mass_matrix_L

if TYPE_CHECKING:
    from hydrotest_model.rig import Rig


def friction_force(rig: Rig, actuator_velocity: np.ndarray) -> np.ndarray:
    """Regularized Coulomb friction ``F_R tanh(v / v_R)`` opposing elongation, (l,) [N].

    Parameters
    ----------
    actuator_velocity : (l,) array
        Elongation rates [m/s].
    """
    return rig.dry_friction * np.tanh(actuator_velocity / rig.friction_velocity)


def friction_pole(rig: Rig) -> float:
    """Magnitude of the fastest pole added by the friction at v = 0 and the home pose [1/s].

    ``max(F_R / v_R) lambda_max(T_d M^-1 T_d^T)``: the linearized friction is the
    damper ``diag(F_R / v_R)`` between the actuators and the table mass.
    """
    J = T_d(rig)
    mobility = J @ np.linalg.solve(mass_matrix_L(rig), J.T)
    return float(np.max(rig.dry_friction) / rig.friction_velocity
                 * np.max(np.linalg.eigvalsh(mobility)))
