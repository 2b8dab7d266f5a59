"""Conversion between hydrotest messages and numpy arrays (no physics here)."""
from __future__ import annotations

from typing import NamedTuple

import numpy as np
from builtin_interfaces.msg import Time

from hydrotest_msgs.msg import TableState, ValveCommand


class TableStateArrays(NamedTuple):
    """The arrays of a TableState: z1, z2, z3 (6,) each, p (l,), x_v (l,) or empty."""

    step: int
    stamp_ns: int
    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    pressure: np.ndarray
    spool: np.ndarray


def time_from_ns(stamp_ns: int) -> Time:
    """builtin_interfaces/Time from integer nanoseconds (exact, no float rounding)."""
    return Time(sec=stamp_ns // 1_000_000_000, nanosec=stamp_ns % 1_000_000_000)


def ns_from_time(stamp: Time) -> int:
    """Integer nanoseconds from builtin_interfaces/Time."""
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def table_state_msg(arrays: TableStateArrays, frame_id: str = 'R') -> TableState:
    """TableState message from arrays."""
    msg = TableState()
    msg.header.stamp = time_from_ns(arrays.stamp_ns)
    msg.header.frame_id = frame_id
    msg.step = arrays.step
    msg.position = np.asarray(arrays.position, dtype=float)
    msg.velocity = np.asarray(arrays.velocity, dtype=float)
    msg.acceleration = np.asarray(arrays.acceleration, dtype=float)
    msg.pressure = np.asarray(arrays.pressure, dtype=float).tolist()
    msg.spool = np.asarray(arrays.spool, dtype=float).tolist()
    return msg


def table_state_arrays(msg: TableState) -> TableStateArrays:
    """Arrays from a TableState message."""
    return TableStateArrays(
        step=msg.step,
        stamp_ns=ns_from_time(msg.header.stamp),
        position=np.array(msg.position, dtype=float),
        velocity=np.array(msg.velocity, dtype=float),
        acceleration=np.array(msg.acceleration, dtype=float),
        pressure=np.array(msg.pressure, dtype=float),
        spool=np.array(msg.spool, dtype=float),
    )


def valve_command_msg(step: int, stamp: Time, command: np.ndarray,
                      saturated: bool) -> ValveCommand:
    """ValveCommand answering the TableState of `step` (its stamp copied)."""
    msg = ValveCommand()
    msg.header.stamp = stamp
    msg.step = step
    msg.command = np.asarray(command, dtype=float).tolist()
    msg.saturated = bool(saturated)
    return msg


def message_to_dict(msg: object) -> dict:
    """Any ROS message as nested dicts and lists of plain Python values (for echo, tests)."""
    out = {}
    for field in msg.get_fields_and_field_types():
        value = getattr(msg, field)
        if hasattr(value, 'get_fields_and_field_types'):
            out[field] = message_to_dict(value)
        elif isinstance(value, (list, tuple)) and value and hasattr(
                value[0], 'get_fields_and_field_types'):
            out[field] = [message_to_dict(v) for v in value]
        elif hasattr(value, 'tolist'):
            out[field] = value.tolist()
        else:
            out[field] = value
    return out
