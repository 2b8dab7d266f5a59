"""The controller's CasADi model of the nonlinear mechanics (1a): geometry, Newton-Euler, (1b)."""
from __future__ import annotations

import numpy as np
from controller_oracle import moving_state, nominal_law, theta

from hydrotest_controller import Case, ControlLaw
from hydrotest_controller.symbolic import symbolic_model
from hydrotest_model import Rig, kinematics, mechanics


def acceleration(law: ControlLaw, x1: np.ndarray, x2: np.ndarray, p: np.ndarray) -> np.ndarray:
    """ddx1 = F(x1, x2, p) of eq. (8), the controller's symbolic model (CasADi VM)."""
    return np.array(symbolic_model(law.n_actuators).acceleration(x1, x2, p, theta(law))).ravel()


def body_acceleration(law: ControlLaw, x1: np.ndarray, x2: np.ndarray,
                      p: np.ndarray) -> np.ndarray:
    """dx2 of (1a), the controller's symbolic model."""
    return np.array(symbolic_model(law.n_actuators).body_acceleration(x1, x2, p, theta(law))
                    ).ravel()


def test_jacobian_matches_plant_kinematics(rig: Rig, rng: np.random.Generator) -> None:
    law = nominal_law(rig, Case.IV)
    J = symbolic_model(rig.n_actuators).jacobian
    for _ in range(10):
        x1, _, _ = moving_state(rig, rng)
        np.testing.assert_allclose(np.array(J(x1, theta(law))), kinematics.jacobian(rig, x1),
                                   rtol=0, atol=1e-14)


def test_momentum_balance(rig: Rig, rng: np.random.Generator) -> None:
    """dx2 of (1a) satisfies Newton and Euler about the CG, written in R (independent form).

    m dv_C/dt = sum f_i e_i + m g and d(R J_C omega)/dt = sum (b_i^R - r_C^R) x f_i e_i, with
    the derivatives taken by central differences along (x1, x2)(t); tolerance 1e-7 relative.
    """
    law = nominal_law(rig, Case.IV)
    r = rig.r_CP_L
    for _ in range(5):
        x1, x2, p = moving_state(rig, rng)
        dx2 = body_acceleration(law, x1, x2, p)
        dx1 = np.r_[x2[:3], kinematics.T_matrix(x1[3:]) @ x2[3:]]

        def v_C(x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
            return x2[:3] + kinematics.rotation_R_L(x1[3:]) @ np.cross(x2[3:], r)

        def H_C(x1: np.ndarray, x2: np.ndarray) -> np.ndarray:
            R = kinematics.rotation_R_L(x1[3:])
            return R @ rig.inertia_cg @ x2[3:]

        h = 1e-6
        d = {name: (f(x1 + h * dx1, x2 + h * dx2) - f(x1 - h * dx1, x2 - h * dx2)) / (2 * h)
             for name, f in (('v_C', v_C), ('H_C', H_C))}
        s = kinematics.actuator_vectors(rig, x1)
        e = s / np.linalg.norm(s, axis=1)[:, None]
        f = rig.piston_area * p - rig.damping * (kinematics.jacobian(rig, x1) @ x2)
        R = kinematics.rotation_R_L(x1[3:])
        force = f @ e + np.array([0.0, 0.0, -rig.mass * rig.gravity])
        arms = (rig.table_joints_L - r) @ R.T
        torque = np.sum(np.cross(arms, f[:, None] * e), axis=0)
        np.testing.assert_allclose(rig.mass * d['v_C'], force, rtol=0,
                                   atol=1e-7 * np.abs(force).max())
        np.testing.assert_allclose(d['H_C'], torque, rtol=0, atol=1e-7 * np.abs(torque).max())


def test_linearizes_to_1b_at_home(rig: Rig, rng: np.random.Generator) -> None:
    """At home with x2 = 0: dF/dp = M^-1 T_d^T A_K, dF/dx2 = -M^-1 T_d^T D_K T_d (eq. 1b).

    Derivatives by central differences of the CasADi F (F is linear in p; tolerance 1e-7).
    """
    law = nominal_law(rig, Case.III)
    x1, x2 = rig.x1_home, np.zeros(6)
    _, _, p = moving_state(rig, rng)
    M, T_d = mechanics.mass_matrix_L(rig), kinematics.T_d(rig)
    dF_dp = np.array([(acceleration(law, x1, x2, p + 1e3 * e)
                       - acceleration(law, x1, x2, p - 1e3 * e)) / 2e3
                      for e in np.eye(rig.n_actuators)]).T
    expected = np.linalg.solve(M, T_d.T) * rig.piston_area
    np.testing.assert_allclose(dF_dp, expected, rtol=0, atol=1e-7 * np.abs(expected).max())
    dF_dx2 = np.array([(acceleration(law, x1, 1e-4 * e, p) - acceleration(law, x1, -1e-4 * e, p))
                       / 2e-4 for e in np.eye(6)]).T
    expected = -np.linalg.solve(M, T_d.T @ (rig.damping[:, None] * T_d))
    np.testing.assert_allclose(dF_dx2, expected, rtol=0, atol=1e-7 * np.abs(expected).max())


def test_mass_matrices_agree(rig: Rig) -> None:
    """The closed-form M_L^-1 in the symbolic model and (1b)'s M: F at rest is M^-1 (forces)."""
    law = nominal_law(rig, Case.III)
    p = np.linspace(-3e6, 5e6, rig.n_actuators)
    F = acceleration(law, rig.x1_home, np.zeros(6), p)
    T_d = kinematics.T_d(rig)
    weight = np.array([0.0, 0.0, -rig.mass * rig.gravity])
    generalized = T_d.T @ (rig.piston_area * p) + np.r_[weight, np.cross(rig.r_CP_L, weight)]
    np.testing.assert_allclose(F, np.linalg.solve(mechanics.mass_matrix_L(rig), generalized),
                               rtol=1e-12, atol=1e-12)


def test_model_is_parametric(rig_l8: Rig) -> None:
    """One symbolic model serves a varied rig: only the parameter vector changes."""
    heavy = rig_l8.replace(mass=2 * rig_l8.mass)
    law, heavy_law = nominal_law(rig_l8, Case.IV), nominal_law(heavy, Case.IV)
    p = np.full(8, 1e6)
    F, F_heavy = (acceleration(lw, rig_l8.x1_home, np.zeros(6), p) for lw in (law, heavy_law))
    assert heavy_law.kernel is law.kernel
    assert not np.allclose(F, F_heavy)


def test_agrees_with_plant_mechanics(rig: Rig, rng: np.random.Generator) -> None:
    """CasADi dx2 (1a) and ddx1 (8) against the plant's numpy reference (rtol 1e-10)."""
    law = nominal_law(rig, Case.IV)
    for _ in range(5):
        x1, x2, p = moving_state(rig, rng)
        J = kinematics.jacobian(rig, x1)
        f = mechanics.actuator_force(rig, p, J @ x2, np.zeros(rig.n_actuators))
        dx2 = mechanics.x2_dot(rig, x1, x2, J, f)
        np.testing.assert_allclose(body_acceleration(law, x1, x2, p), dx2, rtol=0,
                                   atol=1e-10 * np.abs(dx2).max())
        eta, deta = x1[3:], kinematics.T_matrix(x1[3:]) @ x2[3:]
        ddx1 = np.r_[dx2[:3], kinematics.T_matrix(eta) @ dx2[3:]
                     + kinematics.T_dot(eta, deta) @ x2[3:]]
        np.testing.assert_allclose(acceleration(law, x1, x2, p), ddx1, rtol=0,
                                   atol=1e-10 * np.abs(ddx1).max())
