"""Read a recorded run back as arrays keyed by step (for grading, reports and replay checks)."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from rosbags.highlevel import AnyReader, AnyReaderError

from hydrotest_bringup.errors import BagError
from hydrotest_setpoints.bag_source import SETPOINT, SETPOINT_CHUNK, reference_from_messages
from hydrotest_setpoints.errors import PlaybackFileError

TABLE_STATE = '/hydrotest/table_state'
VALVE_COMMAND = '/hydrotest/valve_command'


@dataclass(frozen=True, eq=False)
class RunHistory:
    """One run's table state, reference and commands, row i = step steps[i].

    times [s] come from the TableState stamps; reference rows are z1d, z2d, z3d, dz3d.
    """

    steps: np.ndarray         # (N,) int
    times: np.ndarray         # (N,) [s]
    z1: np.ndarray            # (N, 6) [m, rad]
    z2: np.ndarray            # (N, 6) [m/s, rad/s]
    z3: np.ndarray            # (N, 6) [m/s^2, rad/s^2]
    pressure: np.ndarray      # (N, l) [Pa]
    reference: np.ndarray     # (N, 4, 6)
    command: np.ndarray       # (N, l) [V]; rows without a recorded command are NaN
    saturated: np.ndarray     # (N,) bool


def read_history(bag: str | Path) -> RunHistory:
    """The run recorded in `bag` (a rosbag2 directory or a bare .mcap).

    The reference comes from the SetpointChunks (the complete signal) or, if those
    were not recorded, from the per-step Setpoints (hydrotest_setpoints.bag_source).

    Raises
    ------
    BagError
        No bag at ``bag``, one rosbags cannot read, or one without TableStates.
    """
    bag = Path(bag)
    if not bag.exists():
        raise BagError(f'{bag}: no such bag')
    states, commands, setpoints, chunks = {}, {}, {}, []
    try:
        with AnyReader([bag]) as reader:
            wanted = [c for c in reader.connections
                      if c.topic in (TABLE_STATE, VALVE_COMMAND, SETPOINT, SETPOINT_CHUNK)]
            for conn, _, raw in reader.messages(connections=wanted):
                msg = reader.deserialize(raw, conn.msgtype)
                if conn.topic == TABLE_STATE:
                    states[msg.step] = msg
                elif conn.topic == VALVE_COMMAND:
                    commands[msg.step] = msg
                elif conn.topic == SETPOINT:
                    setpoints[msg.step] = msg
                else:
                    chunks.append(msg)
    except AnyReaderError as exc:  # not a builtin subclass: name the bag, one line
        raise BagError(f'{bag}: {exc}') from None
    if not states:
        raise BagError(f'{bag}: no {TABLE_STATE} messages')
    steps = np.array(sorted(states))
    rows = [states[k] for k in steps]
    n_act = len(rows[0].pressure)
    command = np.full((steps.size, n_act), np.nan)
    saturated = np.zeros(steps.size, dtype=bool)
    for i, k in enumerate(steps):
        if k in commands:
            command[i] = commands[k].command
            saturated[i] = commands[k].saturated
    return RunHistory(
        steps=steps,
        times=np.array([m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec for m in rows]),
        z1=np.array([m.position for m in rows]), z2=np.array([m.velocity for m in rows]),
        z3=np.array([m.acceleration for m in rows]),
        pressure=np.array([m.pressure for m in rows]),
        reference=_reference(bag, steps, chunks, setpoints), command=command,
        saturated=saturated)


def _reference(bag: Path, steps: np.ndarray, chunks: list, setpoints: dict) -> np.ndarray:
    try:
        signal, _ = reference_from_messages(chunks, setpoints, str(bag))
    except PlaybackFileError as exc:
        raise BagError(str(exc)) from exc
    return signal[np.minimum(steps, signal.shape[0] - 1)]
