"""Table kinematics: rotation, Bryant-angle rates, actuator lengths, Jacobian J_x1, eq. (1a).

Frames: R inertial, L fixed to the table with origin P. Bryant angles x-y'-z''
(``R_R_L = Rx(phi) Ry(theta) Rz(psi)``), x1 = [r_P^R, phi, theta, psi],
x2 = [dr_P^R, omega_LR^L]. Actuator i runs from its base joint ``c_i`` (in R) to
its table joint ``b_i`` (in L); its length is ``|r_P + R_R_L b_i - c_i|`` and its
unit vector ``e_i^R`` points from base to table, so a positive elongation rate
pushes the table away from the base.
"""
from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from hydrotest_model.errors import KinematicsError

if TYPE_CHECKING:
    from hydrotest_model.rig import Rig

FK_TOLERANCE = 1e-12   # forward kinematics: stop when the length residual is below this [m]
FK_MAX_ITERATIONS = 30


def rotation_R_L(eta: np.ndarray) -> np.ndarray:
    """Rotation from L to R for Bryant angles x-y'-z''.

    Parameters
    ----------
    eta : (3,) array
        [phi, theta, psi] [rad].

    Returns
    -------
    (3, 3) array
        ``R_R_L = Rx(phi) Ry(theta) Rz(psi)``; a vector in L maps to R as ``R_R_L @ v_L``.
    """
    c1, s1 = math.cos(eta[0]), math.sin(eta[0])
    c2, s2 = math.cos(eta[1]), math.sin(eta[1])
    c3, s3 = math.cos(eta[2]), math.sin(eta[2])
    return np.array([[c2 * c3, -c2 * s3, s2],
                     [c1 * s3 + s1 * s2 * c3, c1 * c3 - s1 * s2 * s3, -s1 * c2],
                     [s1 * s3 - c1 * s2 * c3, s1 * c3 + c1 * s2 * s3, c1 * c2]])


def T_matrix(eta: np.ndarray) -> np.ndarray:
    """Bryant-angle rates from body angular rates, ``d(eta)/dt = T(eta) omega^L``, eq. (1a).

    Parameters
    ----------
    eta : (3,) array
        [phi, theta, psi] [rad]; singular at theta = +/-90 deg.

    Returns
    -------
    (3, 3) array
        T [1]. (The paper's T(x1) is blockdiag(I_3, T(eta)) acting on x2.)
    """
    c2, t2 = math.cos(eta[1]), math.tan(eta[1])
    c3, s3 = math.cos(eta[2]), math.sin(eta[2])
    return np.array([[c3 / c2, -s3 / c2, 0.0],
                     [s3, c3, 0.0],
                     [-t2 * c3, t2 * s3, 1.0]])


def T_inverse(eta: np.ndarray) -> np.ndarray:
    """Body angular rates from Bryant-angle rates, ``omega^L = T(eta)^-1 d(eta)/dt``, (3, 3)."""
    c2, s2 = math.cos(eta[1]), math.sin(eta[1])
    c3, s3 = math.cos(eta[2]), math.sin(eta[2])
    return np.array([[c2 * c3, s3, 0.0],
                     [-c2 * s3, c3, 0.0],
                     [s2, 0.0, 1.0]])


def T_dot(eta: np.ndarray, deta: np.ndarray) -> np.ndarray:
    """Time derivative of T(eta) along the angle rates ``deta`` [rad/s], (3, 3) [1/s].

    Used for the table acceleration ``z3 = ddx1 = dT/dt omega + T domega``.
    """
    _, theta, psi = eta
    _, dtheta, dpsi = deta
    c2, t2 = math.cos(theta), math.tan(theta)
    c3, s3 = math.cos(psi), math.sin(psi)
    dT_dtheta = np.array([[c3 * t2 / c2, -s3 * t2 / c2, 0.0],
                          [0.0, 0.0, 0.0],
                          [-c3 / c2**2, s3 / c2**2, 0.0]])
    dT_dpsi = np.array([[-s3 / c2, -c3 / c2, 0.0],
                        [c3, -s3, 0.0],
                        [t2 * s3, t2 * c3, 0.0]])
    return dT_dtheta * dtheta + dT_dpsi * dpsi


def actuator_vectors(rig: Rig, x1: np.ndarray) -> np.ndarray:
    """Actuator vectors ``s_i = r_P + R_R_L b_i - c_i`` in R, (l, 3) [m]."""
    R_R_L = rotation_R_L(x1[3:6])
    return x1[:3] + rig.table_joints_L @ R_R_L.T - rig.base_joints_R


def actuator_lengths(rig: Rig, x1: np.ndarray) -> np.ndarray:
    """Actuator lengths (joint to joint) at pose x1.

    Parameters
    ----------
    rig : Rig
    x1 : (6,) array
        Pose [m, rad].

    Returns
    -------
    (l,) array
        ``|s_i|`` [m].
    """
    return np.linalg.norm(actuator_vectors(rig, x1), axis=1)


def jacobian(rig: Rig, x1: np.ndarray) -> np.ndarray:
    """J_x1(x1): actuator elongation rates from x2, ``dl = J_x1 x2``, eq. (1a), (2a).

    Row i is ``[e_i^R, b_i x (R_R_L^T e_i^R)]``: the unit vector along actuator i
    (for the inertial velocity of P) and the moment arm of that direction about P
    in L (for the body rates). ``J_x1^T`` maps actuator forces to the generalized
    forces of x2 (force in R, torque about P in L).

    Parameters
    ----------
    rig : Rig
    x1 : (6,) array
        Pose [m, rad].

    Returns
    -------
    (l, 6) array
        [1] in the translational columns, [m/rad] in the rotational ones.
    """
    s = actuator_vectors(rig, x1)
    e_R = s / np.linalg.norm(s, axis=1)[:, None]
    e_L = e_R @ rotation_R_L(x1[3:6])
    return np.hstack([e_R, np.cross(rig.table_joints_L, e_L)])


def T_d(rig: Rig) -> np.ndarray:
    """T_d = J_x1 at the home pose, the linearized transformation of eq. (1b), (l, 6)."""
    return jacobian(rig, rig.x1_home)


def pose_jacobian(rig: Rig, x1: np.ndarray) -> np.ndarray:
    """d(lengths)/d(x1) = J_x1 blockdiag(I, T^-1), (l, 6) [1, m/rad]."""
    J = jacobian(rig, x1)
    return np.hstack([J[:, :3], J[:, 3:] @ T_inverse(x1[3:6])])


def forward_kinematics(rig: Rig, lengths: np.ndarray,
                       x1_guess: np.ndarray | None = None) -> np.ndarray:
    """Pose from measured actuator lengths (Gauss-Newton; Newton for l = 6).

    For l > 6 the lengths overdetermine the pose; the iteration converges to the
    least-squares pose, which is exact for consistent lengths.

    Parameters
    ----------
    rig : Rig
    lengths : (l,) array
        Measured actuator lengths [m].
    x1_guess : (6,) array, optional
        Start of the iteration (the previous pose in a 10 kHz loop); default home.

    Returns
    -------
    (6,) array
        x1 [m, rad].

    Raises
    ------
    KinematicsError
        If the iteration does not reduce the step below ``FK_TOLERANCE`` within
        ``FK_MAX_ITERATIONS`` (lengths outside the workspace, near-singular pose).
    """
    x1 = np.array(rig.x1_home if x1_guess is None else x1_guess, dtype=float)
    for _ in range(FK_MAX_ITERATIONS):
        residual = np.asarray(lengths, dtype=float) - actuator_lengths(rig, x1)
        step = np.linalg.lstsq(pose_jacobian(rig, x1), residual, rcond=None)[0]
        x1 += step
        if np.max(np.abs(step)) < FK_TOLERANCE:
            return x1
    raise KinematicsError(f'{rig.name}: forward kinematics did not converge in '
                          f'{FK_MAX_ITERATIONS} iterations (last step {np.max(np.abs(step)):.3g})')


def forward_velocity(rig: Rig, x1: np.ndarray, actuator_velocities: np.ndarray) -> np.ndarray:
    """x2 from measured actuator elongation rates at pose x1 (least squares of J_x1 x2 = dl).

    Returns
    -------
    (6,) array
        x2 = [dr_P^R (m/s), omega^L (rad/s)].
    """
    return np.linalg.lstsq(jacobian(rig, x1), actuator_velocities, rcond=None)[0]
