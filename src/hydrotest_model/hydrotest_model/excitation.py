"""Open-loop excitation for the model's own tests and benchmarks (not a test-signal library).

An open-loop servo-hydraulic actuator is an integrator (spool position -> speed),
so a table motion is commanded through its velocity: the valve command that,
at p = 0 and in the linear model (2b), makes the actuators extend at
``T_d dx1``, added to the command that holds the gravity equilibrium.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from hydrotest_model.enums import NONLINEAR_PLANT, PlantModels
from hydrotest_model.hydraulics import linear_coefficients
from hydrotest_model.kinematics import T_d
from hydrotest_model.plant import equilibrium_command

if TYPE_CHECKING:
    from hydrotest_model.rig import Rig


def burst(t: np.ndarray, frequency_hz: float, cycles: float) -> np.ndarray:
    """Sine burst with a Hann envelope: ``sin^2(pi t / T) sin(2 pi f t)`` on [0, T], T = cycles / f.

    Parameters
    ----------
    t : (N,) array
        Time [s].
    """
    duration = cycles / frequency_hz
    envelope = np.where((t >= 0.0) & (t <= duration), np.sin(np.pi * t / duration) ** 2, 0.0)
    return envelope * np.sin(2 * np.pi * frequency_hz * t)


def velocity_commands(rig: Rig, dx1: np.ndarray,
                      models: PlantModels = NONLINEAR_PLANT) -> np.ndarray:
    """Valve commands for the table velocities dx1 (N, 6) [m/s, rad/s]: (N, l) [V].

    ``u = u_eq + A_K T_d dx1 / (Q_x k_v)`` (the feed-forward of the linear model).
    """
    gain = rig.piston_area / (linear_coefficients(rig).Q_x * rig.valve_gain)
    return equilibrium_command(rig, models) + (np.atleast_2d(dx1) @ T_d(rig).T) * gain


def burst_commands(rig: Rig, direction: np.ndarray, peak_velocity: float, frequency_hz: float,
                   cycles: float, dt: float, n_steps: int,
                   models: PlantModels = NONLINEAR_PLANT) -> np.ndarray:
    """Commands (n_steps, l) [V] for a velocity burst along ``direction`` (6,) in x1 space.

    ``direction`` is normalized to unit max-norm; ``peak_velocity`` [m/s or rad/s]
    scales it. Held per control period of dt [s].
    """
    t = np.arange(n_steps) * dt
    d = np.asarray(direction, dtype=float) / np.max(np.abs(direction))
    return velocity_commands(rig, np.outer(burst(t, frequency_hz, cycles) * peak_velocity, d),
                             models)


def velocity_steps(rig: Rig, n_steps: int, hold: int, peak_velocity: float, seed: int = 0,
                   models: PlantModels = NONLINEAR_PLANT) -> np.ndarray:
    """Commands (n_steps, l) [V] for random table-velocity steps, each held ``hold`` periods.

    Normal table velocities of standard deviation ``peak_velocity / 3`` [m/s, rad/s]
    in all six DOF: a step-like command that excites the valve pole at every step.
    """
    rng = np.random.default_rng(seed)
    n_levels = -(-n_steps // hold)
    dx1 = np.repeat(rng.normal(scale=peak_velocity / 3.0, size=(n_levels, 6)), hold, axis=0)
    return velocity_commands(rig, dx1[:n_steps], models)
