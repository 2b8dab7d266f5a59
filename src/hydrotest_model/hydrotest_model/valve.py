"""Servovalve spool: 2nd-order dynamics (4a) and static gain (4b), with stroke and input limits.

The valve driver saturates the command at +/- ``command_limit`` V; the spool hits
an inelastic stop at +/- ``spool_stroke``. Reference (numpy) implementation.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from hydrotest_model.rig import Rig


def clip_command(rig: Rig, u: np.ndarray) -> np.ndarray:
    """Valve command after the driver's saturation, (l,) [V]."""
    return np.clip(u, -rig.command_limit, rig.command_limit)


def spool_acceleration(rig: Rig, x_v: np.ndarray, dx_v: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Eq. (4a): ``ddx_v = w_v^2 (k_v u - x_v) - 2 zeta_v w_v dx_v``.

    Parameters
    ----------
    x_v, dx_v : (l,) arrays
        Spool position [m] and rate [m/s].
    u : (l,) array
        Valve command [V] (already saturated, :func:`clip_command`).

    Returns
    -------
    (l,) array
        ddx_v [m/s^2].
    """
    w = rig.valve_omega
    return w**2 * (rig.valve_gain * u - x_v) - 2.0 * rig.valve_damping_ratio * w * dx_v


def static_spool(rig: Rig, u: np.ndarray) -> np.ndarray:
    """Eq. (4b): ``x_v = k_v u``, limited to the spool stroke, (l,) [m]."""
    return np.clip(rig.valve_gain * clip_command(rig, u), -rig.spool_stroke, rig.spool_stroke)


def stop_spool(rig: Rig, x_v: np.ndarray, dx_v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Inelastic end stop: clip x_v to the stroke and zero the rate where clipped."""
    hit = np.abs(x_v) > rig.spool_stroke
    return (np.clip(x_v, -rig.spool_stroke, rig.spool_stroke), np.where(hit, 0.0, dx_v))
