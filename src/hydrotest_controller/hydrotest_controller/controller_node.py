"""`hydrotest_controller controller`: answers every TableState with a ValveCommand.

Event-driven: the controller never runs a clock of its own. It keeps the reference
received as SetpointChunks (keyed by step; from the step it answers on, the chunks behind
it released: hydrotest_model.reference_window) and, for the TableState of step k,
evaluates the compiled law of the configured case with the setpoint of step k and
publishes the ValveCommand of step k (stamp copied). A state whose setpoint has
not arrived yet waits in order until it has; past the end of the signal the last
sample is held. That is what lets a real valve driver replace the plant.

Safety (the controller's share; the limits live in the driver's supervisor):
- a state the driver marks HOLD is answered on a hold ramp (hydrotest_controller.hold):
  the reference frozen where the hold began, braked, then brought to rest at home; a STOPPED
  state is answered with null commands, and re-arming after a stop ramps from the measured
  state to home;
- a setpoint chunk that is malformed or beyond the rig (hydrotest_model.envelope) is
  rejected, and from its first step on the controller holds (freeze and ramp to rest);
- a malformed TableState, one with non-finite values, a step that is not after the last
  one, or a stamp going backwards is answered with null valves (when its step can be read);
- every fault is logged (throttled) and reported on /diagnostics; the node keeps running.
A state with step 0 after a later one starts a new run (the driver restarted, or the plant
was armed again after a complete run).

Readiness: on /hydrotest/controller_ready (latched) the controller says whether it answers
states at once (reference from step 0 taken in, valve_command readers matched) and for how
many steps; the plant (or a driver) starts a run only then. `ros2 param set` changes the
bandwidth and the hold ramp: in lockstep from the next run on (determinism), in wall time
at once. Stamps of /diagnostics: the newest state's stamp in lockstep (simulated time), the
system clock in wall time. The per-step messages travel as CDR bytes (hydrotest_ros.cdr).
"""
from __future__ import annotations

import collections
import sys
import time

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType
from rclpy.node import Node

from hydrotest_controller.cases import Case
from hydrotest_controller.errors import LawInputError
from hydrotest_controller.gains import Gains
from hydrotest_controller.hold import HoldError, HoldTrajectory
from hydrotest_controller.laws import ControlLaw
from hydrotest_model.enums import TimeMode
from hydrotest_model.envelope import envelope_violations
from hydrotest_model.reference_window import ReferenceWindow
from hydrotest_model.rig import resolve_rig
from hydrotest_msgs.msg import ControllerReady, SetpointChunk, TableState, ValveCommand
from hydrotest_ros import cdr
from hydrotest_ros.conversions import setpoint_block
from hydrotest_ros.fault_log import FaultLog
from hydrotest_ros.local_link import LocalLink
from hydrotest_ros.node_main import run_node
from hydrotest_ros.parameters import Param, accept_changes, declare
from hydrotest_ros.publishing import LOCKSTEP_RETRY_S, GuardedPublisher
from hydrotest_ros.time_base import TIME_MODE_PARAM, TimeBase
from hydrotest_ros.topics import (
    CHUNK_QOS,
    CONTROL_QOS,
    CONTROLLER_READY,
    DIAGNOSTICS,
    READY_QOS,
    SETPOINT_CHUNK,
    TABLE_STATE,
    VALVE_COMMAND,
)

CONTROLLER_STATUS = 'hydrotest: controller'
ACTIVE, HOLD, STOPPED = (TableState.SUPERVISOR_ACTIVE, TableState.SUPERVISOR_HOLD,
                         TableState.SUPERVISOR_STOPPED)
PARAMS = (
    Param('rig', 'nominal_l8', "the controller's own rig model: shipped name or rig file"),
    Param('case', 'II', 'control law of Table 1: I, II, III or IV (eqs. 7a-7d)'),
    TIME_MODE_PARAM,
    Param('bandwidth_hz', 20.0, 'triple closed-loop error pole at w_c = 2 pi f [Hz]',
          0.1, 500.0, read_only=False),
    Param('expected_subscribers', 1, 'valve_command readers (plant, recorder) to wait for '
          'before the first answer; states wait in order until then', 1, 64),
    Param('hold_brake_s', 0.02, 'hold: time to bring the reference acceleration and jerk to '
          'zero before the ramp to rest [s]', 1e-3, 10.0, read_only=False),
    Param('hold_min_duration_s', 0.2, 'shortest ramp to rest at home in a hold [s]',
          0.01, 600.0, read_only=False),
    Param('hold_max_velocity', 0.5, 'peak speed of the ramp to rest [m/s] (rad/s for the '
          'angles)', 1e-4, 10.0, read_only=False),
    Param('hold_max_acceleration', 20.0, 'peak acceleration of the ramp to rest [m/s^2] '
          '(rad/s^2 for the angles)', 1e-3, 1000.0, read_only=False),
)


def parse_case(name: str) -> Case:
    """The Case of parameter `case` (ValueError naming the allowed ones)."""
    try:
        return Case[name]
    except KeyError:
        raise ValueError(f'parameter case: {name!r} is not one of '
                         f'{[c.name for c in Case]}') from None


class ControllerNode(Node):
    """TableState in, ValveCommand out, one for one.

    `link` (composed mode) carries table_state and valve_command in-process (LocalLink).
    """

    def __init__(self, link: LocalLink | None = None) -> None:
        super().__init__('hydrotest_controller')
        link = link or LocalLink()
        self.cfg = cfg = declare(self, PARAMS)
        time_mode = TimeMode.parse(cfg['time_mode'])
        self._lockstep = time_mode is TimeMode.LOCKSTEP
        self._time = TimeBase(time_mode)
        self.law = ControlLaw(resolve_rig(cfg['rig']), parse_case(cfg['case']),
                              Gains.triple_pole(2.0 * np.pi * cfg['bandwidth_hz']))
        self._run_cfg = dict(cfg)        # what this run uses (lockstep: fixed at step 0)
        self._changes_pending = False
        self._announced: tuple | None = None
        self.n_act = n = self.law.n_actuators
        self._null = np.zeros(n)
        self._home = np.asarray(self.law.rig.x1_home, dtype=float)
        # fast for the emulated plant's states (l spools, frame R), checked for any other
        self._state_in = cdr.Decoder(cdr.TABLE_STATE, {'pressure': n, 'spool': n}, 'R',
                                     {'pressure': n})
        self._command_out = cdr.Encoder(cdr.VALVE_COMMAND, {'command': n})
        self._warm_up()
        self._reset_run()
        self._reference = ReferenceWindow()         # (count, 4, 6) blocks by first step
        self._dt = 0.0
        self._hold_from: int | None = None          # first step of a rejected chunk
        self._answered = self._rejected_states = self._rejected_chunks = 0
        self._faults = FaultLog(self.get_logger().error)
        self._last_fault_status = 0.0
        # lockstep: an answer is retried past a dead reader's lease (the plant waits for it);
        # wall time: dropped and counted (the driver's watchdog covers a missing command)
        self._command_pub = GuardedPublisher(
            link.create_publisher(self, ValveCommand, VALVE_COMMAND, CONTROL_QOS), self._faults,
            retry_s=LOCKSTEP_RETRY_S if self._lockstep else 0.0)
        self._ready_pub = self.create_publisher(ControllerReady, CONTROLLER_READY, READY_QOS)
        self._diag_pub = GuardedPublisher(
            self.create_publisher(DiagnosticArray, DIAGNOSTICS, CONTROL_QOS), self._faults)
        self.create_subscription(SetpointChunk, SETPOINT_CHUNK, self._on_chunk, CHUNK_QOS)
        link.create_subscription(self, TableState, TABLE_STATE, self._on_state, CONTROL_QOS,
                                 raw=True)
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._readers_matched = False
        self._discovery = self.create_timer(0.01, self._check_readers, clock=steady)
        self.create_timer(1.0, self._publish_status, clock=steady)
        accept_changes(self, PARAMS, cfg, lambda _values: None, self._on_parameters)
        self._announce_readiness()
        self.get_logger().info(f'Case {self.law.case.name} on rig {self.law.rig.name} '
                               f'(l = {n}), w_c = 2 pi {cfg["bandwidth_hz"]} rad/s')

    def _on_parameters(self, _changed: dict) -> None:
        """New bandwidth or hold ramp: in wall time now, in lockstep from the next run on."""
        self._changes_pending = True
        if self._lockstep:
            self.get_logger().info('the change takes effect when the next run starts (lockstep: '
                                   'a run keeps the parameters it started with)')
        else:
            self._apply_changes()

    def _apply_changes(self) -> None:
        """Take the current parameter values for what follows (a rebuilt law if the
        bandwidth changed)."""
        if self.cfg['bandwidth_hz'] != self._run_cfg['bandwidth_hz']:
            self.law = ControlLaw(self.law.rig, self.law.case,
                                  Gains.triple_pole(2.0 * np.pi * self.cfg['bandwidth_hz']))
        self._run_cfg = dict(self.cfg)
        self._changes_pending = False

    def _warm_up(self) -> None:
        """Run the hot path once now (the compiled law loads in hundreds of ms the first time,
        and it must see the read-only arrays that decoded messages give)."""
        z = np.zeros(6)
        data = cdr.Encoder(cdr.TABLE_STATE, {'pressure': self.n_act, 'spool': self.n_act},
                           'R').encode(0, step=0, position=z, velocity=z, acceleration=z,
                                       pressure=self._null, spool=self._null,
                                       supervisor=ACTIVE)
        state = self._state_in.decode(data)
        self.law.command_compiled(state['position'], state['velocity'], state['acceleration'],
                                  state['pressure'], np.zeros((4, 6)))

    def _reset_run(self) -> None:
        """Forget the states of a run (start, or the driver restarted at step 0)."""
        self._pending: collections.deque[cdr.Decoded] = collections.deque()
        self._last_step = -1
        self._last_stamp_ns = -1
        self._last_supervisor = ACTIVE
        self._hold: tuple[int, HoldTrajectory] | None = None   # (first step, hold)

    # -- reference ---------------------------------------------------------------------------

    def _on_chunk(self, chunk: SetpointChunk) -> None:
        start, total = int(chunk.start_step), int(chunk.total_steps)
        try:
            block = self._chunk_block(chunk, start, total)
        except ValueError as exc:
            self._rejected_chunks += 1
            self._fault('chunk', f'rejected setpoint chunk at step {start}: {exc}; holding from '
                        f'there')
            self._hold_from = start if self._hold_from is None else min(self._hold_from, start)
        else:
            if self._reference.total_steps is None:
                self._reference.total_steps, self._dt = total, float(chunk.dt)
            self._reference.add(start, block)
        # keep the step before the oldest unanswered state on (a hold freezes that one)
        oldest = self._pending[0]['step'] if self._pending else self._last_step + 1
        self._reference.release(oldest - 1)
        while self._pending and self._ready(self._pending[0]['step']):
            self._answer(self._pending.popleft())
        self._announce_readiness()

    def _announce_readiness(self) -> None:
        """Publish on controller_ready whenever readiness or the reference length changes.

        Ready: the reference's length is known (a chunk taken in). A state whose setpoint
        has not arrived yet, or that comes before the expected valve_command readers are
        matched, waits in order; so readiness waits for neither (a new run's first chunks
        come only once the run has begun: the setpoint node streams by its progress)."""
        total = self._reference.total_steps or 0
        waits = ([] if total or self._hold_from is not None
                 else [f'the reference ({SETPOINT_CHUNK})'])
        ready = not waits
        announcement = (ready, total, ', '.join(waits))
        if announcement == self._announced:
            return
        self._announced = announcement
        msg = ControllerReady(ready=ready, actuators=self.n_act, total_steps=total,
                              control_case=self.law.case.name, waiting_for=announcement[2])
        msg.header.stamp = self._time.now()
        if ready:
            self.get_logger().info(f'ready: answering states, reference of {total} steps')
        self._ready_pub.publish(msg)

    def _chunk_block(self, chunk: SetpointChunk, start: int, total: int) -> np.ndarray:
        """The chunk as (count, 4, 6), or ValueError saying what is wrong with it."""
        block = setpoint_block(chunk)
        first_total = self._reference.total_steps
        if first_total is not None and (total != first_total or chunk.dt != self._dt):
            raise ValueError(f'total_steps {total}, dt {chunk.dt} differ from the first chunk '
                             f'({first_total}, {self._dt})')
        if not (np.isfinite(chunk.dt) and chunk.dt > 0.0):
            raise ValueError(f'dt {chunk.dt} s must be finite and > 0')
        violations = envelope_violations(self.law.rig, block, start_step=start)
        if violations:
            raise ValueError('; '.join(str(v) for v in violations[:3]))
        return block

    def _check_readers(self) -> None:
        """Until every expected reader of valve_command is matched, states wait (so that a
        recorder started with the graph records the first command too)."""
        if self._command_pub.get_subscription_count() < self.cfg['expected_subscribers']:
            return
        self._discovery.cancel()
        self._readers_matched = True
        while self._pending and self._ready(self._pending[0]['step']):
            self._answer(self._pending.popleft())

    def _ready(self, step: int) -> bool:
        return self._readers_matched and (
            self._reference.covers(step)
            or (self._hold_from is not None and step >= self._hold_from))

    # -- states ------------------------------------------------------------------------------

    def _on_state(self, data: bytes) -> None:
        try:
            state = self._state_in.decode(data)
        except cdr.MessageError as exc:
            self._reject_state('malformed', exc.step, exc.stamp_ns, str(exc))
            return
        step, stamp_ns = state['step'], state.stamp_ns
        if step == 0 and self._last_step > 0:
            self.get_logger().warning(f'TableState step 0 after step {self._last_step}: the '
                                      f'driver restarted, new run')
            self._reset_run()
            self._time.restart()
        if step == 0 and self._changes_pending:
            self._apply_changes()
        if self._lockstep:
            self._time.observe(stamp_ns)
        if step <= self._last_step or stamp_ns < self._last_stamp_ns:
            self._reject_state('order', step, stamp_ns, f'step {step} (stamp {stamp_ns} ns) is not '
                               f'after step {self._last_step} (stamp {self._last_stamp_ns} ns)')
            return
        self._last_step, self._last_stamp_ns = step, stamp_ns
        if self._pending or not self._ready(step):
            self._pending.append(state)  # keep the order: answer when the setpoint arrives
            return
        self._answer(state)

    def _reject_state(self, kind: str, step: int | None, stamp_ns: int, reason: str) -> None:
        self._rejected_states += 1
        if step is None:
            self._fault('unreadable', f'rejected TableState: {reason}; step unknown, not '
                        f'answered')
            return
        self._fault(kind, f'rejected TableState {step}: {reason}: valves at null')
        self._publish_command(step, stamp_ns, self._null, False)

    def _answer(self, state: cdr.Decoded) -> None:
        step, supervisor = state['step'], state['supervisor']
        if supervisor == STOPPED:
            self._hold = None
            self._last_supervisor = supervisor
            self._publish_command(step, state.stamp_ns, self._null, False)
            return
        holding = supervisor == HOLD or (self._hold_from is not None and step >= self._hold_from)
        try:
            ref = self._hold_reference(state) if holding else self._reference.row(step)
            out = self.law.command_compiled(state['position'], state['velocity'],
                                            state['acceleration'], state['pressure'], ref)
        except (LawInputError, HoldError) as exc:  # NaN, inf: answer safely, keep running
            self._rejected_states += 1
            self._fault('non-finite', f'TableState {step}: {exc}: valves at null')
            u, saturated = self._null, True
        else:
            u, saturated = out.u, out.saturated
        self._last_supervisor = supervisor
        self._publish_command(step, state.stamp_ns, u, saturated)

    def _hold_reference(self, state: cdr.Decoded) -> np.ndarray:
        """The hold ramp's sample for this state, starting the ramp if the hold just began:
        from the reference where it was frozen, or from the measured state after a stop."""
        step = state['step']
        if self._hold is None:
            rejected = self._hold_from is not None and step >= self._hold_from
            frozen = self._hold_from - 1 if rejected else step
            frozen_ref = self._reference.row(frozen) if frozen >= 0 else None
            if self._last_supervisor == ACTIVE and frozen_ref is not None:
                start = frozen_ref.copy()
            else:
                start = np.stack([state['position'], state['velocity'],
                                  state['acceleration'], np.zeros(6)])
            cfg = self._run_cfg
            hold = HoldTrajectory(start, self._home, cfg['hold_brake_s'],
                                  cfg['hold_max_velocity'], cfg['hold_max_acceleration'],
                                  cfg['hold_min_duration_s'])
            self._hold = (step, hold)
            self.get_logger().warning(
                f'hold from step {step}: brake, then ramp to rest at home in '
                f'{hold.duration_s:.2f} s' + (f' ({hold.limited})' if hold.limited else ''))
        first, ramp = self._hold
        return ramp.sample((step - first) * (self._dt or 1e-4))

    def _publish_command(self, step: int, stamp_ns: int, u: np.ndarray,
                         saturated: bool) -> None:
        self._answered += 1
        self._command_pub.publish(self._command_out.encode(
            stamp_ns, step=step, command=u, saturated=saturated))

    # -- diagnostics ------------------------------------------------------------------------

    def _fault(self, kind: str, text: str) -> None:
        """Log (per kind, at most once a second) and report a rejected input now (at most
        every 0.1 s)."""
        self._faults.report(kind, text)
        if time.monotonic() - self._last_fault_status > 0.1:
            self._publish_status()

    def _publish_status(self) -> None:
        self._last_fault_status = time.monotonic()
        holding = self._hold is not None
        faults = self._rejected_states or self._rejected_chunks
        level = (DiagnosticStatus.ERROR if faults else DiagnosticStatus.WARN if holding
                 else DiagnosticStatus.OK)
        status = DiagnosticStatus(level=level, name=CONTROLLER_STATUS,
                                  hardware_id='hydrotest_controller',
                                  message=self._faults.last_text or ('hold' if holding else 'ok'))
        pairs = {'case': self.law.case.name, 'bandwidth_hz': self._run_cfg['bandwidth_hz'],
                 'ready': bool(self._announced and self._announced[0]),
                 'answered': self._answered,
                 'rejected_states': self._rejected_states,
                 'rejected_chunks': self._rejected_chunks, 'hold': holding,
                 'reference_steps': self._reference.end(), 'pending_states': len(self._pending),
                 'last_step': self._last_step,
                 'publish_failures': self._command_pub.failures + self._diag_pub.failures,
                 'last_fault': self._faults.last_text}
        status.values = [KeyValue(key=k, value=str(v)) for k, v in pairs.items()]
        array = DiagnosticArray(status=[status])
        array.header.stamp = self._time.now()
        self._diag_pub.publish(array)


def main(args: list[str] | None = None) -> int:
    """Console script `controller`."""
    return run_node(ControllerNode, args=args)


if __name__ == '__main__':
    sys.exit(main())
