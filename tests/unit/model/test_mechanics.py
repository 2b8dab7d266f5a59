"""Table mechanics (1a), (1b): energy and momentum conservation, gravity, mass matrix."""
from __future__ import annotations

import numpy as np
import pytest
from model_cases import random_poses

from hydrotest_model import Rig
from hydrotest_model.kinematics import T_d, T_matrix, jacobian, rotation_R_L
from hydrotest_model.mechanics import (
    actuator_force,
    ddx1_linear,
    kinetic_energy,
    mass_matrix,
    mass_matrix_L,
    momentum,
    potential_energy,
    q_G,
    skew,
    x1_dot,
    x2_dot,
)

# A general body for the free-motion tests: full inertia tensor, CG off every axis.
INERTIA_CG = np.array([[1.2e4, 800.0, -500.0], [800.0, 1.5e4, 300.0], [-500.0, 300.0, 1.8e4]])
R_CP = np.array([0.2, -0.15, 0.5])
STEP = 2e-3        # RK4 step of the free-motion runs [s]
DURATION = 1.5     # [s]
CONSERVATION_TOL = 1e-9   # relative drift of energy and momenta over the run


@pytest.fixture(scope='module')
def free_rig(rig_l8: Rig) -> Rig:
    """Hydraulics off (p = 0) and no damping: no actuator force at all."""
    return rig_l8.replace(inertia_cg=INERTIA_CG, r_CP_L=R_CP,
                          damping=np.zeros(rig_l8.n_actuators))


def free_rhs(rig: Rig, y: np.ndarray) -> np.ndarray:
    x1, x2 = y[:6], y[6:]
    J = jacobian(rig, x1)
    zero = np.zeros(rig.n_actuators)
    f = actuator_force(rig, zero, J @ x2, zero)     # p = 0, D_K = 0, no friction
    return np.concatenate([x1_dot(x1, x2), x2_dot(rig, x1, x2, J, f)])


@pytest.fixture(scope='module')
def tumbling(free_rig: Rig) -> np.ndarray:
    """Spinning, tumbling free flight (with gravity) from the home pose, RK4: (N, 12)."""
    y = np.concatenate([free_rig.x1_home, [0.3, -0.2, 1.0], [0.9, -0.6, 2.5]])
    out = [y]
    for _ in range(round(DURATION / STEP)):
        k1 = free_rhs(free_rig, y)
        k2 = free_rhs(free_rig, y + STEP / 2 * k1)
        k3 = free_rhs(free_rig, y + STEP / 2 * k2)
        k4 = free_rhs(free_rig, y + STEP * k3)
        y = y + STEP / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        out.append(y)
    return np.array(out)


def test_motion_tumbles_away_from_gimbal_lock(tumbling: np.ndarray) -> None:
    angles = np.degrees(tumbling[:, 3:6])
    assert np.ptp(angles, axis=0).min() > 30.0          # every angle swings by > 30 deg
    assert np.abs(angles[:, 1]).max() < 75.0             # theta stays away from +/-90 deg


def test_energy_is_conserved(free_rig: Rig, tumbling: np.ndarray) -> None:
    energy = np.array([kinetic_energy(free_rig, y[:6], y[6:]) + potential_energy(free_rig, y[:6])
                       for y in tumbling])
    kinetic = kinetic_energy(free_rig, tumbling[0, :6], tumbling[0, 6:])
    assert np.max(np.abs(energy - energy[0])) < CONSERVATION_TOL * kinetic


def test_momentum_is_conserved(free_rig: Rig, tumbling: np.ndarray) -> None:
    """Angular momentum about C and horizontal momentum are constant; vertical falls with m g."""
    t = np.arange(len(tumbling)) * STEP
    linear, angular = zip(*(momentum(free_rig, y[:6], y[6:]) for y in tumbling), strict=True)
    linear, angular = np.array(linear), np.array(angular)
    linear[:, 2] += free_rig.mass * free_rig.gravity * t
    scale_p = np.linalg.norm(linear[0])
    assert np.max(np.abs(linear - linear[0])) < CONSERVATION_TOL * scale_p
    assert np.max(np.abs(angular - angular[0])) < CONSERVATION_TOL * np.linalg.norm(angular[0])


def test_kinetic_energy_matches_cg_form(free_rig: Rig) -> None:
    """x2^T M(x1) x2 / 2 = m |v_C|^2 / 2 + w^T J_C w / 2 (independent of M)."""
    rng = np.random.default_rng(7)
    for x1, x2 in zip(random_poses(rng, 10), rng.normal(size=(10, 6)), strict=True):
        w = x2[3:]
        v_C = x2[:3] + rotation_R_L(x1[3:]) @ np.cross(w, R_CP)
        expected = 0.5 * free_rig.mass * v_C @ v_C + 0.5 * w @ INERTIA_CG @ w
        assert kinetic_energy(free_rig, x1, x2) == pytest.approx(expected, rel=1e-13)
        M = mass_matrix(free_rig, x1)
        np.testing.assert_allclose(M, M.T, atol=1e-9)
        assert np.linalg.eigvalsh(M).min() > 0.0


def test_gravity_is_the_potential_gradient(free_rig: Rig) -> None:
    """Power of the weight: -q_G . x2 = -dV/dt along dx1 = T x2."""
    rng = np.random.default_rng(8)
    h = 1e-6
    for x1, x2 in zip(random_poses(rng, 10), rng.normal(size=(10, 6)), strict=True):
        dx1 = np.concatenate([x2[:3], T_matrix(x1[3:]) @ x2[3:]])
        dV = (potential_energy(free_rig, x1 + h * dx1) - potential_energy(free_rig, x1 - h * dx1))
        assert q_G(free_rig, x1) @ x2 == pytest.approx(dV / (2 * h), rel=1e-8, abs=1e-4)


def test_weight_torque_of_a_tilted_table(rig_l8: Rig) -> None:
    """Roll by phi with the CG 0.5 m above P: the weight's torque about P is m g 0.5 sin(phi)."""
    phi = np.radians(10.0)
    tau = -q_G(rig_l8, np.array([0, 0, 0, phi, 0, 0]))[3:]          # torque of the weight, in L
    expected = rig_l8.mass * rig_l8.gravity * 0.5 * np.sin(phi)
    np.testing.assert_allclose(tau, [expected, 0.0, 0.0], atol=1e-9)


def test_linear_mechanics_equals_nonlinear_at_rest_at_home(rig: Rig) -> None:
    f = np.linspace(-1e4, 3e4, rig.n_actuators)
    x1, x2 = rig.x1_home, np.zeros(6)
    np.testing.assert_allclose(ddx1_linear(rig, T_d(rig), f),
                               x2_dot(rig, x1, x2, jacobian(rig, x1), f), rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(mass_matrix(rig, x1), mass_matrix_L(rig))


def test_mass_matrix_couples_translation_and_rotation(rig_l8: Rig) -> None:
    """M_L = [[m I, -m [r_CP]x], [m [r_CP]x, J_P]] with J_P from the parallel-axis theorem."""
    M = mass_matrix_L(rig_l8)
    m, c = rig_l8.mass, rig_l8.r_CP_L
    np.testing.assert_allclose(M[:3, 3:], -m * skew(c))
    np.testing.assert_allclose(np.diag(M[3:, 3:]), [1.2e4 + m * 0.25, 1.2e4 + m * 0.25, 1.8e4])
