"""Table and payload mechanics: nonlinear (1a) and linear (1b) equations of motion.

Newton-Euler about the table reference point P with the common center of gravity
C at ``r_CP^L`` (body frame). With ``B = blockdiag(R_R_L, I_3)`` the mass matrix
is a constant body-frame matrix rotated for the translational part,
``M(x1) = B M_L B^T`` with

    M_L = [[m I,      -m [r_CP]x],
           [m [r_CP]x,  J_P     ]],   J_P = J_C + m (|r_CP|^2 I - r_CP r_CP^T),

so ``M^-1 = B M_L^-1 B^T`` needs no solve at run time. Reference (numpy)
implementation; the compiled plant (:mod:`hydrotest_model.kernel`) implements the
same equations and is tested against these functions.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from hydrotest_model.kinematics import T_d, T_matrix, rotation_R_L

if TYPE_CHECKING:
    from hydrotest_model.rig import Rig

E_Z = np.array([0.0, 0.0, 1.0])


def skew(v: np.ndarray) -> np.ndarray:
    """Cross-product matrix, ``skew(a) @ b = a x b``, (3, 3)."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def inertia_P(rig: Rig) -> np.ndarray:
    """J_P: inertia about P in L (parallel-axis theorem), (3, 3) [kg m^2]."""
    c = rig.r_CP_L
    return rig.inertia_cg + rig.mass * (c @ c * np.eye(3) - np.outer(c, c))


def mass_matrix_L(rig: Rig) -> np.ndarray:
    """Constant body-frame mass matrix M_L about P, (6, 6) [kg, kg m, kg m^2].

    Equal to M(J, r_CP) of eq. (1b) and to M(x1) of eq. (1a) at the home pose.
    """
    m, C = rig.mass, skew(rig.r_CP_L)
    return np.block([[m * np.eye(3), -m * C], [m * C, inertia_P(rig)]])


def mass_matrix(rig: Rig, x1: np.ndarray) -> np.ndarray:
    """M(J, r_CP, x1) of eq. (1a): ``B M_L B^T``, B = blockdiag(R_R_L, I), (6, 6)."""
    B = np.eye(6)
    B[:3, :3] = rotation_R_L(x1[3:6])
    return B @ mass_matrix_L(rig) @ B.T


def n_vector(rig: Rig, x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
    """n(J, r_CP, x1, x2) of eq. (1a): centrifugal and gyroscopic terms, (6,) [N, N m].

    ``[m R_R_L (w x (w x r_CP)); w x (J_P w)]`` with w = omega^L = x2[3:].
    """
    W = skew(x2[3:])
    return np.concatenate([rig.mass * rotation_R_L(x1[3:6]) @ W @ W @ rig.r_CP_L,
                           W @ inertia_P(rig) @ x2[3:]])


def q_G(rig: Rig, x1: np.ndarray) -> np.ndarray:
    """q_G(r_CP, x1) of eq. (1a): minus the weight and its torque about P, (6,) [N, N m].

    Gravity acts along -z of R; ``q_G = [m g e_z; r_CP x (m g R_R_L^T e_z)]``.
    """
    weight_L = rig.mass * rig.gravity * rotation_R_L(x1[3:6]).T @ E_Z
    return np.concatenate([rig.mass * rig.gravity * E_Z, skew(rig.r_CP_L) @ weight_L])


def equilibrium_pressures(rig: Rig) -> np.ndarray:
    """Load pressures that hold the weight at the home pose, (l,) [Pa].

    Statics of eq. (1a) at rest: minimum-norm actuator forces ``f`` with
    ``T_d^T f = q_G(x1_home)`` (for l = 8 the internal forces between actuators are
    zero), ``p = f / A_K``.
    """
    f = np.linalg.lstsq(T_d(rig).T, q_G(rig, rig.x1_home), rcond=None)[0]
    return f / rig.piston_area


def x1_dot(x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
    """First row of eq. (1a), ``dx1 = T(x1) x2`` [m/s, rad/s], (6,)."""
    return np.concatenate([x2[:3], T_matrix(x1[3:6]) @ x2[3:]])


def x2_dot(rig: Rig, x1: np.ndarray, x2: np.ndarray, J_x1: np.ndarray,
           actuator_force: np.ndarray) -> np.ndarray:
    """Second row of eq. (1a): ``dx2 = M^-1 (J_x1^T f - n - q_G)``.

    Parameters
    ----------
    rig : Rig
    x1, x2 : (6,) arrays
        Pose [m, rad] and velocity [m/s, rad/s].
    J_x1 : (l, 6) array
        Jacobian at x1 (:func:`hydrotest_model.kinematics.jacobian`).
    actuator_force : (l,) array
        Force of each actuator along its axis, :func:`actuator_force` [N].

    Returns
    -------
    (6,) array
        dx2 = [acceleration of P in R (m/s^2), body angular acceleration (rad/s^2)].
    """
    B = np.eye(6)
    B[:3, :3] = rotation_R_L(x1[3:6])
    rhs = J_x1.T @ actuator_force - n_vector(rig, x1, x2) - q_G(rig, x1)
    return B @ np.linalg.solve(mass_matrix_L(rig), B.T @ rhs)


def ddx1_linear(rig: Rig, T_d: np.ndarray, actuator_force: np.ndarray) -> np.ndarray:
    """Eq. (1b) solved for ddx1: ``M ddx1 = T_d^T f - q_G(home)``, (6,).

    With ``f = A_K p - D_K T_d dx1`` this is exactly (1b). The paper writes (1b)
    in deviations from the gravity equilibrium; the plant carries absolute
    pressures, so the constant weight ``q_G(x1_home)`` appears here (its
    dependence on the pose, a stiffness of order m g |r_CP|, is dropped as in 1b).
    """
    rhs = T_d.T @ actuator_force - q_G(rig, rig.x1_home)
    return np.linalg.solve(mass_matrix_L(rig), rhs)


def actuator_force(rig: Rig, p: np.ndarray, actuator_velocity: np.ndarray,
                   friction_force: np.ndarray) -> np.ndarray:
    """Force of each actuator along its axis, ``A_K p - D_K dl - F_friction`` [N], (l,).

    ``J_x1^T`` of this is the generalized actuator force of eq. (1a), (1b).
    """
    return rig.piston_area * p - rig.damping * actuator_velocity - friction_force


def kinetic_energy(rig: Rig, x1: np.ndarray, x2: np.ndarray) -> float:
    """Kinetic energy ``x2^T M(x1) x2 / 2`` [J]."""
    return 0.5 * float(x2 @ mass_matrix(rig, x1) @ x2)


def potential_energy(rig: Rig, x1: np.ndarray) -> float:
    """Potential energy of gravity ``m g z_C`` [J] (C at ``r_P + R_R_L r_CP``)."""
    z_C = x1[2] + (rotation_R_L(x1[3:6]) @ rig.r_CP_L)[2]
    return rig.mass * rig.gravity * float(z_C)


def momentum(rig: Rig, x1: np.ndarray, x2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Linear momentum and angular momentum about C, both in R [kg m/s, kg m^2/s].

    Conserved by (1a) without actuator forces and gravity.
    """
    R_R_L = rotation_R_L(x1[3:6])
    w = x2[3:]
    v_C = x2[:3] + R_R_L @ skew(w) @ rig.r_CP_L
    return rig.mass * v_C, R_R_L @ rig.inertia_cg @ w
