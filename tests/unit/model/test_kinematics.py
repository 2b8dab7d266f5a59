"""Kinematics: rotation, T(x1), J_x1 against finite differences; forward kinematics."""
from __future__ import annotations

import math

import numpy as np
import pytest
from model_cases import random_poses

from hydrotest_model import Rig
from hydrotest_model.errors import KinematicsError
from hydrotest_model.kinematics import (
    T_d,
    T_dot,
    T_inverse,
    T_matrix,
    actuator_lengths,
    forward_kinematics,
    forward_velocity,
    jacobian,
    pose_jacobian,
    rotation_R_L,
)
from hydrotest_model.mechanics import skew

H = 1e-6          # finite-difference step [m, rad, s]
FD_TOL = 1e-8     # central differences: O(H^2) truncation, O(eps/H) round-off


def elementary(axis: int, angle: float) -> np.ndarray:
    """Rotation about the x, y or z axis (independent of rotation_R_L)."""
    c, s = math.cos(angle), math.sin(angle)
    i, j = (axis + 1) % 3, (axis + 2) % 3
    R = np.eye(3)
    R[i, i], R[i, j], R[j, i], R[j, j] = c, -s, s, c
    return R


def vee(S: np.ndarray) -> np.ndarray:
    return np.array([S[2, 1], S[0, 2], S[1, 0]])


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20240611)


def test_rotation_is_x_then_y_then_z(rng: np.random.Generator) -> None:
    for eta in rng.uniform(-1.2, 1.2, (20, 3)):
        expected = elementary(0, eta[0]) @ elementary(1, eta[1]) @ elementary(2, eta[2])
        np.testing.assert_allclose(rotation_R_L(eta), expected, atol=1e-15)


def test_T_against_differentiated_rotation(rng: np.random.Generator) -> None:
    """R^T dR/dt = [omega^L]x when d(eta)/dt = T(eta) omega^L."""
    for eta, omega in zip(rng.uniform(-1.0, 1.0, (20, 3)), rng.normal(size=(20, 3)), strict=True):
        deta = T_matrix(eta) @ omega
        dR = (rotation_R_L(eta + H * deta) - rotation_R_L(eta - H * deta)) / (2 * H)
        S = rotation_R_L(eta).T @ dR
        np.testing.assert_allclose(S, -S.T, atol=FD_TOL)
        np.testing.assert_allclose(vee(S), omega, atol=FD_TOL)


def test_T_inverse_and_T_dot(rng: np.random.Generator) -> None:
    for eta, deta in zip(rng.uniform(-1.0, 1.0, (20, 3)), rng.normal(size=(20, 3)), strict=True):
        np.testing.assert_allclose(T_inverse(eta) @ T_matrix(eta), np.eye(3), atol=1e-14)
        dT = (T_matrix(eta + H * deta) - T_matrix(eta - H * deta)) / (2 * H)
        np.testing.assert_allclose(T_dot(eta, deta), dT, atol=FD_TOL)


def test_jacobian_against_finite_differences(rig: Rig, rng: np.random.Generator) -> None:
    """dl/dt = J_x1 x2 along dx1 = T(x1) x2, at random poses and velocities."""
    for x1, x2 in zip(random_poses(rng, 20), rng.normal(size=(20, 6)), strict=True):
        dx1 = np.concatenate([x2[:3], T_matrix(x1[3:]) @ x2[3:]])
        dl = (actuator_lengths(rig, x1 + H * dx1) - actuator_lengths(rig, x1 - H * dx1)) / (2 * H)
        np.testing.assert_allclose(jacobian(rig, x1) @ x2, dl, atol=FD_TOL)


def test_pose_jacobian_columns(rig: Rig, rng: np.random.Generator) -> None:
    x1 = random_poses(rng, 1)[0]
    fd = np.column_stack([(actuator_lengths(rig, x1 + H * e) - actuator_lengths(rig, x1 - H * e))
                          / (2 * H) for e in np.eye(6)])
    np.testing.assert_allclose(pose_jacobian(rig, x1), fd, atol=FD_TOL)


def test_T_d_of_vertical_actuators(rig_l8: Rig) -> None:
    """A vertical actuator at (x, y) has the row [0, 0, 1, y, -x, 0] at home."""
    for row, (x, y, _) in zip(T_d(rig_l8)[:4], rig_l8.table_joints_L[:4], strict=True):
        np.testing.assert_allclose(row, [0.0, 0.0, 1.0, y, -x, 0.0], atol=1e-15)
    np.testing.assert_array_equal(T_d(rig_l8), jacobian(rig_l8, rig_l8.x1_home))


def test_forward_kinematics_inverts_lengths(rig: Rig, rng: np.random.Generator) -> None:
    for x1 in random_poses(rng, 50):
        x1_found = forward_kinematics(rig, actuator_lengths(rig, x1))
        np.testing.assert_allclose(x1_found, x1, atol=1e-11)


def test_forward_kinematics_from_previous_pose(rig: Rig, rng: np.random.Generator) -> None:
    x1 = random_poses(rng, 1)[0]
    guess = x1 + 1e-4
    np.testing.assert_allclose(forward_kinematics(rig, actuator_lengths(rig, x1), guess), x1,
                               atol=1e-11)


def test_forward_kinematics_refuses_unreachable_lengths(rig: Rig) -> None:
    with pytest.raises(KinematicsError, match='did not converge in 30 iterations'):
        forward_kinematics(rig, np.full(rig.n_actuators, 0.1))


def test_forward_velocity(rig: Rig, rng: np.random.Generator) -> None:
    x1, x2 = random_poses(rng, 1)[0], rng.normal(size=6)
    np.testing.assert_allclose(forward_velocity(rig, x1, jacobian(rig, x1) @ x2), x2, atol=1e-12)


def test_skew() -> None:
    a, b = np.array([1.0, -2.0, 0.5]), np.array([0.3, 0.7, -1.1])
    np.testing.assert_allclose(skew(a) @ b, np.cross(a, b), atol=1e-15)
