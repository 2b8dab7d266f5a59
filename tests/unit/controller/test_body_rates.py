"""The one conversion of measured Bryant-angle rates z2 to body rates x2, eq. (1a)."""
from __future__ import annotations

import numpy as np

from hydrotest_controller import bryant_rates_to_body_rates
from hydrotest_controller.symbolic import symbolic_model
from hydrotest_model import kinematics


def random_pose_rates(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    x1 = np.r_[rng.uniform(-0.05, 0.05, 3), rng.uniform(-0.6, 0.6, 3)]
    return x1, rng.normal(0.0, 0.5, 6)


def test_roundtrip_with_symbolic_T(rng: np.random.Generator) -> None:
    T = symbolic_model(8).bryant_rate_matrix
    for _ in range(20):
        x1, z2 = random_pose_rates(rng)
        x2 = bryant_rates_to_body_rates(x1, z2)
        np.testing.assert_allclose(np.array(T(x1)) @ x2, z2, rtol=0, atol=1e-14)
        np.testing.assert_array_equal(x2[:3], z2[:3])


def test_body_rates_from_rotation_matrix(rng: np.random.Generator) -> None:
    """omega^L = vee(R^T dR/dt) by central differences of R(eta(t))."""
    h = 1e-6
    for _ in range(10):
        x1, z2 = random_pose_rates(rng)
        eta, deta = x1[3:], z2[3:]
        R = kinematics.rotation_R_L(eta)
        dR = (kinematics.rotation_R_L(eta + h * deta)
              - kinematics.rotation_R_L(eta - h * deta)) / (2 * h)
        W = R.T @ dR
        np.testing.assert_allclose(bryant_rates_to_body_rates(x1, z2)[3:],
                                   [W[2, 1], W[0, 2], W[1, 0]], rtol=0, atol=1e-8)


def test_agrees_with_plant_kinematics(rng: np.random.Generator) -> None:
    for _ in range(10):
        x1, z2 = random_pose_rates(rng)
        np.testing.assert_allclose(bryant_rates_to_body_rates(x1, z2)[3:],
                                   kinematics.T_inverse(x1[3:]) @ z2[3:], rtol=0, atol=1e-15)
        np.testing.assert_allclose(np.array(symbolic_model(6).bryant_rate_matrix(x1))[3:, 3:],
                                   kinematics.T_matrix(x1[3:]), rtol=0, atol=1e-14)
