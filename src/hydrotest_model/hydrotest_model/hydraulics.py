"""Servo-hydraulic actuator: nonlinear (2a) and linear (2b) pressure dynamics, eq. (3).

Symmetric 4-way valve, load pressure p = p_A - p_B, supply p0, return 0. For
``x_v > x_u`` the edges supply -> A and B -> return are open (gain
``sqrt(|p0 - p|/2) sign(p0 - p)``), for ``x_v < -x_u`` the edges supply -> B and
A -> return (gain ``sqrt(|p0 + p|/2) sign(p0 + p)``); x_u is the lap (0 critical,
> 0 overlap, < 0 underlap). Written in the Q_I/Q_II form of DESIGN.md, which
equals the paper's B_1 x_v + B_2 x_u of eqs. (2a), (3):

    dp = C_H^-1 [K_alpha (Q_I (x_v - x_u) + Q_II (x_v + x_u)) - Q_BP(p) - A_K J_x1 x2].

Seed correction: the paper's Q_BP is linear in |p| (dimensionally wrong). The
bypass is a turbulent orifice ``alpha_D A_Bp sqrt(2|p|/rho) sign(p)``, here
regularized near p = 0 with the rig's ``bypass_transition_pressure`` p_t:

    Q_BP(p) = alpha_D A_Bp sqrt(2/rho) p / sqrt(|p| + p_t),

laminar (linear) for |p| << p_t, turbulent for |p| >> p_t, and continuously
differentiable, so dp is Lipschitz. Reference (numpy) implementation.
"""
from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from hydrotest_model.enums import HydraulicsModel
from hydrotest_model.mechanics import equilibrium_pressures

if TYPE_CHECKING:
    from hydrotest_model.rig import Rig


LOADED_FRACTION = 0.01
"""An actuator whose gravity-equilibrium load pressure is at least this fraction of
the supply pressure p0 carries weight (:func:`leak_reference_pressures`)."""

UNLOADED_RIG_FRACTION = 0.1
"""Reference load pressure of a rig without weight (gravity 0), as a fraction of p0."""


class LinearCoefficients(NamedTuple):
    """Diagonals of the linear valve coefficients of eq. (2b), each (l,)."""

    Q_x: np.ndarray   # displacement coefficient [m^2/s]
    Q_p: np.ndarray   # pressure coefficient [m^3/(s Pa)], negative (leak)


def edge_gains(rig: Rig, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Diagonals of Q_I and Q_II without the unit steps, eq. (3), each (l,) [sqrt(Pa)].

    ``g_I = sqrt(|p0 - p|/2) sign(p0 - p)``, ``g_II = sqrt(|p0 + p|/2) sign(p0 + p)``.
    """
    d_I, d_II = rig.supply_pressure - p, rig.supply_pressure + p
    return np.sqrt(np.abs(d_I) / 2.0) * np.sign(d_I), np.sqrt(np.abs(d_II) / 2.0) * np.sign(d_II)


def valve_flow(rig: Rig, p: np.ndarray, x_v: np.ndarray) -> np.ndarray:
    """Valve flow into the actuator, ``K_alpha (Q_I (x_v - x_u) + Q_II (x_v + x_u))``, (l,) [m^3/s].

    Parameters
    ----------
    p : (l,) array
        Load pressures [Pa].
    x_v : (l,) array
        Spool positions [m] (clipped to the spool stroke).
    """
    x_v = np.clip(x_v, -rig.spool_stroke, rig.spool_stroke)
    g_I, g_II = edge_gains(rig, p)
    x_u = rig.lap
    return rig.K_alpha * (g_I * (x_v - x_u) * (x_v - x_u > 0.0)
                          + g_II * (x_v + x_u) * (-x_v - x_u > 0.0))


def bypass_coefficient(rig: Rig) -> np.ndarray:
    """``alpha_D A_Bp sqrt(2/rho)`` of the bypass orifice, (l,) [m^3/(s sqrt(Pa))]."""
    return rig.discharge_coefficient * rig.bypass_area * np.sqrt(2.0 / rig.oil_density)


def bypass_flow(rig: Rig, p: np.ndarray) -> np.ndarray:
    """Regularized turbulent bypass Q_BP(p) (module docstring), (l,) [m^3/s]."""
    return bypass_coefficient(rig) * p / np.sqrt(np.abs(p) + rig.bypass_transition_pressure)


def p_dot(rig: Rig, p: np.ndarray, x_v: np.ndarray, actuator_velocity: np.ndarray) -> np.ndarray:
    """Eq. (2a): nonlinear load-pressure rates.

    Parameters
    ----------
    p : (l,) array
        Load pressures [Pa].
    x_v : (l,) array
        Spool positions [m].
    actuator_velocity : (l,) array
        Elongation rates ``J_x1 x2`` [m/s].

    Returns
    -------
    (l,) array
        dp [Pa/s].
    """
    q = valve_flow(rig, p, x_v) - bypass_flow(rig, p) - rig.piston_area * actuator_velocity
    return q / rig.C_H


def leak_reference_pressures(rig: Rig) -> np.ndarray:
    """Load pressures at which (2b) takes the secant of the bypass leak, (l,) [Pa], > 0.

    An actuator that carries weight (gravity-equilibrium pressure
    :func:`~hydrotest_model.mechanics.equilibrium_pressures` with
    ``|p_eq| >= LOADED_FRACTION p0``) sits at ``|p_eq|`` whenever the table is at
    rest, so its secant there makes the linear leak exact at the equilibrium. An
    actuator with no weight on it (the horizontal ones: p_eq = 0) has no operating
    pressure of its own; it takes the mean ``|p_eq|`` of the loaded ones. Its
    actuator is the same hardware, and in the standard tests its load pressure swings
    by amounts of that order (1 g in x needs ``m g / (2 A_K)`` = 4.3 MPa on each of
    nominal_l8's two x actuators, against 2.2 MPa of gravity per vertical one); the
    secant of ``sqrt|p|`` through a pressure of the swing's order is what represents
    the leak over the swing, while the slope at p = 0 (infinite for the orifice) does
    not. A rig with no loaded actuator (gravity 0) uses ``UNLOADED_RIG_FRACTION p0``
    (2.1 MPa at p0 = 21 MPa, the order of the nominal rigs' gravity pressures, 2.2 and
    2.9 MPa).
    """
    p_eq = np.abs(equilibrium_pressures(rig))
    loaded = p_eq >= LOADED_FRACTION * rig.supply_pressure
    representative = (p_eq[loaded].mean() if loaded.any()
                      else UNLOADED_RIG_FRACTION * rig.supply_pressure)
    return np.where(loaded, p_eq, representative)


def linear_coefficients(rig: Rig) -> LinearCoefficients:
    """Q_x and Q_p of eq. (2b), (l,) each.

    Q_x linearizes the valve term of (2a) at p = 0, x_v = 0: (2a) is not
    differentiable in x_v at x_v = 0 when p != 0 (the open edge's gain jumps from
    sqrt((p0 - p)/2) to sqrt((p0 + p)/2)), so the only operating point with a
    derivative is p = 0, x_v = 0 (critical lap): ``Q_x = K_alpha sqrt(p0/2)`` [m^2/s].

    Q_p [m^3/(s Pa)] is the secant of the turbulent bypass orifice through each
    actuator's :func:`leak_reference_pressures` p_ref (its gravity-equilibrium
    pressure where it carries weight):

        Q_p,i = -alpha_D A_Bp sqrt(2 p_ref,i / rho) / p_ref,i
              = -alpha_D A_Bp sqrt(2 / rho) / sqrt(p_ref,i).

    It is the orifice of the hardware, not the plant's blend near p = 0, so Q_p does
    not depend on the numerical ``bypass_transition_pressure`` p_t (the slope at
    p = 0 would be set by p_t alone, and overstate the leak at the gravity pressure
    of nominal_l8 4.8x). At the equilibrium ``-Q_p p_eq`` exceeds the plant's
    regularized leak Q_BP(p_eq) by the factor ``sqrt(1 + p_t / p_eq)`` (1.023 on
    nominal_l8, 1.017 on nominal_l6).
    """
    Q_x = rig.K_alpha * np.sqrt(rig.supply_pressure / 2.0)
    Q_p = -bypass_coefficient(rig) / np.sqrt(leak_reference_pressures(rig))
    return LinearCoefficients(Q_x, Q_p)


def p_dot_linear(rig: Rig, p: np.ndarray, x_v: np.ndarray,
                 actuator_velocity: np.ndarray) -> np.ndarray:
    """Eq. (2b): ``dp = C_H^-1 (Q_x x_v + Q_p p - A_K J_x1 x2)`` [Pa/s], (l,).

    Arguments as :func:`p_dot`; x_v is clipped to the spool stroke.
    """
    Q_x, Q_p = linear_coefficients(rig)
    x_v = np.clip(x_v, -rig.spool_stroke, rig.spool_stroke)
    return (Q_x * x_v + Q_p * p - rig.piston_area * actuator_velocity) / rig.C_H


def spool_for_flow(rig: Rig, p: np.ndarray, flow: np.ndarray,
                   model: HydraulicsModel = HydraulicsModel.NONLINEAR) -> np.ndarray:
    """Spool positions whose valve flow is ``flow`` at pressures p (inverse of the valve term).

    For (2a) the open edge follows from the sign of the flow; for underlap the
    band where both edges are open is handled too. Used for the equilibrium
    spool offsets that balance the bypass leak.

    Returns
    -------
    (l,) array
        x_v [m] (not clipped; compare with the spool stroke).
    """
    if model == HydraulicsModel.LINEAR:
        return flow / linear_coefficients(rig).Q_x
    g_I, g_II = edge_gains(rig, p)
    q, x_u = flow / rig.K_alpha, rig.lap
    single = np.where(q >= 0.0, x_u + q / g_I, -x_u + q / g_II)
    both_open = (q + (g_I - g_II) * x_u) / (g_I + g_II)   # only for x_u < 0, |x_v| < -x_u
    in_band = (x_u < 0.0) & (np.abs(both_open) < -x_u)
    return np.where(in_band, both_open, single)


def hydraulic_stiffness(rig: Rig) -> np.ndarray:
    """Oil-column stiffness of each actuator, ``A_K^2 / C_H = 4 B A_K / L``, (l,) [N/m]."""
    return rig.piston_area**2 / rig.C_H


def chamber_pressures(rig: Rig, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Chamber pressures of the symmetric model, ``p_A = (p0 + p)/2``, ``p_B = (p0 - p)/2`` [Pa]."""
    return (rig.supply_pressure + p) / 2.0, (rig.supply_pressure - p) / 2.0
