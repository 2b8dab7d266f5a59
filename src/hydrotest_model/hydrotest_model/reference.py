"""Readable numpy reference of the whole plant: right-hand side, RK4 step and outputs.

Built only from the free functions of the equation modules; the compiled kernels
(:mod:`hydrotest_model.kernel`) must agree with it to round-off (tests). Slow
(tens of microseconds per right-hand side): for tests and documentation only.
"""
from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from hydrotest_model import hydraulics, mechanics, valve
from hydrotest_model.enums import (
    NONLINEAR_PLANT,
    FrictionModel,
    HydraulicsModel,
    MechanicsModel,
    PlantModels,
    ValveModel,
)
from hydrotest_model.friction import friction_force
from hydrotest_model.kinematics import T_d, T_dot, T_matrix, actuator_lengths, jacobian
from hydrotest_model.state import state_slices

if TYPE_CHECKING:
    from hydrotest_model.rig import Rig


class Motion(NamedTuple):
    """Table motion (paper's z1, z2, z3) and actuator sensor signals of one state."""

    z1: np.ndarray                 # x1 [m, rad], (6,)
    z2: np.ndarray                 # dx1 [m/s, rad/s] (Bryant-angle rates), (6,)
    z3: np.ndarray                 # ddx1 [m/s^2, rad/s^2], (6,)
    actuator_length: np.ndarray    # [m], (l,)
    actuator_velocity: np.ndarray  # [m/s], (l,)


def _jacobian(rig: Rig, x1: np.ndarray, models: PlantModels) -> np.ndarray:
    """J_x1(x1) for the nonlinear mechanics, T_d for the linear one (both in 1b and 2a/2b)."""
    return T_d(rig) if models.mechanics == MechanicsModel.LINEAR else jacobian(rig, x1)


def rhs(rig: Rig, x: np.ndarray, u: np.ndarray,
        models: PlantModels = NONLINEAR_PLANT) -> np.ndarray:
    """Plant ODE right-hand side ``dx = f(x, u)``: eqs. (1a)/(1b), (2a)/(2b), (4a)/(4b).

    Parameters
    ----------
    rig : Rig
    x : (12 + 3 l,) array
        State (layout in :mod:`hydrotest_model.state`).
    u : (l,) array
        Valve command [V], already saturated (:func:`hydrotest_model.valve.clip_command`).
    models : PlantModels

    Returns
    -------
    (12 + 3 l,) array
        dx. With the static valve (4b) the spool entries are zero.
    """
    s = state_slices(rig.n_actuators)
    x1, x2, p, x_v, dx_v = x[s.x1], x[s.x2], x[s.p], x[s.x_v], x[s.dx_v]
    J = _jacobian(rig, x1, models)
    v = J @ x2
    f_R = (friction_force(rig, v) if models.friction == FrictionModel.REGULARIZED_COULOMB
           else np.zeros_like(v))
    f = mechanics.actuator_force(rig, p, v, f_R)
    dx = np.zeros_like(x)
    if models.mechanics == MechanicsModel.LINEAR:
        dx[s.x1], dx[s.x2] = x2, mechanics.ddx1_linear(rig, J, f)
    else:
        dx[s.x1], dx[s.x2] = mechanics.x1_dot(x1, x2), mechanics.x2_dot(rig, x1, x2, J, f)
    p_rate = (hydraulics.p_dot_linear if models.hydraulics == HydraulicsModel.LINEAR
              else hydraulics.p_dot)
    dx[s.p] = p_rate(rig, p, x_v, v)
    if models.valve == ValveModel.DYNAMIC:
        dx[s.x_v], dx[s.dx_v] = dx_v, valve.spool_acceleration(rig, x_v, dx_v, u)
    return dx


def step(rig: Rig, x: np.ndarray, u: np.ndarray, dt: float, n_sub: int,
         models: PlantModels = NONLINEAR_PLANT) -> np.ndarray:
    """One control period of n_sub classical RK4 sub-steps with u held (as the kernel).

    Returns the new state; ``x`` is not modified. See
    :func:`hydrotest_model.kernel.step_kernel` for the valve limits.
    """
    s = state_slices(rig.n_actuators)
    u = valve.clip_command(rig, np.asarray(u, dtype=float))
    x = np.array(x, dtype=float)
    if models.valve == ValveModel.STATIC:
        x[s.x_v], x[s.dx_v] = valve.static_spool(rig, u), 0.0
    h = dt / n_sub
    for _ in range(n_sub):
        k1 = rhs(rig, x, u, models)
        k2 = rhs(rig, x + 0.5 * h * k1, u, models)
        k3 = rhs(rig, x + 0.5 * h * k2, u, models)
        k4 = rhs(rig, x + h * k3, u, models)
        x = x + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        if models.valve == ValveModel.DYNAMIC:
            x[s.x_v], x[s.dx_v] = valve.stop_spool(rig, x[s.x_v], x[s.dx_v])
    return x


def motion(rig: Rig, x: np.ndarray, models: PlantModels = NONLINEAR_PLANT) -> Motion:
    """z1, z2, z3 and the actuator lengths and velocities of state x."""
    s = state_slices(rig.n_actuators)
    x1, x2 = x[s.x1], x[s.x2]
    dx = rhs(rig, x, np.zeros(rig.n_actuators), models)
    z2, z3 = dx[s.x1], dx[s.x2].copy()
    J = _jacobian(rig, x1, models)
    if models.mechanics == MechanicsModel.LINEAR:
        lengths = actuator_lengths(rig, rig.x1_home) + J @ (x1 - rig.x1_home)
    else:
        eta = x1[3:]
        z3[3:] = T_matrix(eta) @ z3[3:] + T_dot(eta, z2[3:]) @ x2[3:]
        lengths = actuator_lengths(rig, x1)
    return Motion(x1.copy(), z2, z3, lengths, J @ x2)
