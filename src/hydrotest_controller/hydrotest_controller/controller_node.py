"""`hydrotest_controller controller`: answers every TableState with a ValveCommand.

Event-driven: the controller never runs a clock of its own. It keeps the reference
received as SetpointChunks (keyed by step) and, for the TableState of step k,
evaluates the compiled law of the configured case with the setpoint of step k and
publishes the ValveCommand of step k (stamp copied). A state whose setpoint has
not arrived yet waits in order until it has; past the end of the signal the last
sample is held. That is what lets a real valve driver replace the plant.
"""
from __future__ import annotations

import collections
import sys

import numpy as np
from rclpy.node import Node

from hydrotest_controller.cases import Case
from hydrotest_controller.errors import LawInputError
from hydrotest_controller.gains import Gains
from hydrotest_controller.laws import ControlLaw
from hydrotest_model.rig import resolve_rig
from hydrotest_msgs.msg import SetpointChunk, TableState, ValveCommand
from hydrotest_ros.conversions import fill_valve_command
from hydrotest_ros.local_link import LocalLink
from hydrotest_ros.node_main import run_node
from hydrotest_ros.parameters import Param, declare
from hydrotest_ros.topics import CONTROL_QOS, SETPOINT_CHUNK, TABLE_STATE, VALVE_COMMAND

PARAMS = (
    Param('rig', 'nominal_l8', "the controller's own rig model: shipped name or rig file"),
    Param('case', 'II', 'control law of Table 1: I, II, III or IV (eqs. 7a-7d)'),
    Param('bandwidth_hz', 20.0, 'triple closed-loop error pole at w_c = 2 pi f [Hz]',
          0.1, 500.0),
)


class ControllerNode(Node):
    """TableState in, ValveCommand out, one for one.

    `link` (composed mode) carries table_state and valve_command in-process (LocalLink).
    """

    def __init__(self, link: LocalLink | None = None) -> None:
        super().__init__('hydrotest_controller')
        link = link or LocalLink()
        cfg = declare(self, PARAMS)
        try:
            case = Case[cfg['case']]
        except KeyError:
            raise ValueError(f"parameter case: {cfg['case']!r} is not one of "
                             f'{[c.name for c in Case]}') from None
        gains = Gains.triple_pole(2.0 * np.pi * cfg['bandwidth_hz'])
        self.law = ControlLaw(resolve_rig(cfg['rig']), case, gains)
        self.n_act = self.law.n_actuators
        self._warm_up()
        self._reference: np.ndarray | None = None   # (total_steps, 4, 6)
        self._available = 0                         # steps 0 .. _available - 1 received
        self._chunks: dict[int, np.ndarray] = {}    # out-of-order chunks by start step
        self._pending: collections.deque[TableState] = collections.deque()
        self._null = np.zeros(self.n_act)
        self._command = ValveCommand()  # reused: every field is replaced on each answer
        self._command_pub = link.create_publisher(self, ValveCommand, VALVE_COMMAND, CONTROL_QOS)
        self.create_subscription(SetpointChunk, SETPOINT_CHUNK, self._on_chunk, CONTROL_QOS)
        link.create_subscription(self, TableState, TABLE_STATE, self._on_state, CONTROL_QOS)
        self.get_logger().info(f'Case {case.name} on rig {self.law.rig.name} '
                               f'(l = {self.n_act}), w_c = 2 pi {cfg["bandwidth_hz"]} rad/s')

    def _warm_up(self) -> None:
        """Load the compiled law now (hundreds of ms the first time), not on the first state."""
        zeros = np.zeros(6)
        self.law.command_compiled(zeros, zeros, zeros, np.zeros(self.n_act), np.zeros((4, 6)))

    def _on_chunk(self, chunk: SetpointChunk) -> None:
        if self._reference is None:
            self._reference = np.zeros((int(chunk.total_steps), 4, 6))
        block = np.stack([np.asarray(a, dtype=float).reshape(-1, 6) for a in
                          (chunk.position, chunk.velocity, chunk.acceleration, chunk.jerk)],
                         axis=1)
        self._chunks[int(chunk.start_step)] = block
        while self._available in self._chunks:
            block = self._chunks.pop(self._available)
            self._reference[self._available:self._available + block.shape[0]] = block
            self._available += block.shape[0]
        while self._pending and self._ready(self._pending[0].step):
            self._answer(self._pending.popleft())

    def _ready(self, step: int) -> bool:
        return self._reference is not None and (
            step < self._available or self._available == self._reference.shape[0])

    def _on_state(self, state: TableState) -> None:
        if self._pending or not self._ready(state.step):
            self._pending.append(state)  # keep the order: answer when the setpoint arrives
            return
        self._answer(state)

    def _answer(self, state: TableState) -> None:
        ref = self._reference[min(state.step, self._reference.shape[0] - 1)]
        try:
            out = self.law.command_compiled(state.position, state.velocity,
                                            state.acceleration, state.pressure, ref)
        except LawInputError as exc:  # wrong length, NaN, inf: answer safely, keep running
            self.get_logger().error(f'TableState {state.step}: {exc}: valves at null',
                                    throttle_duration_sec=1.0)
            u, saturated = self._null, True
        else:
            u, saturated = out.u, out.saturated
        self._command_pub.publish(fill_valve_command(self._command, state.step,
                                                     state.header.stamp, u, saturated))


def main(args: list[str] | None = None) -> int:
    """Console script `controller`."""
    return run_node(ControllerNode, args=args)


if __name__ == '__main__':
    sys.exit(main())
