"""ControllerCore: what the controller node decides, without ROS (states in, answers out).

The node (controller_node.py) decodes messages, publishes and logs; everything it decides
lives here, so it is tested in one process with the real law (tests/unit/controller):

- the reference, taken in as blocks of setpoint samples (hydrotest_model.reference_window),
  a block beyond the rig (hydrotest_model.envelope) rejected, and from its first step on
  the run answered on the hold ramp;
- every state answered once, in order: a state whose setpoint has not arrived yet, or that
  comes before the valve_command readers are matched, waits until it can be answered;
- a state that is unreadable, non-finite, not after the last one or stamped earlier
  answered with null valves (``saturated`` false: the law was not evaluated);
- step 0 after a later step starts a new run (the driver restarted or was armed again).

Supervisor semantics (TableState.supervisor, per state; a hold is latched for the run):

- ACTIVE: track the reference of the state's step, unless this run has held before.
- HOLD: the reference is frozen where the hold began (the last tracked sample), braked and
  ramped to rest at home (hydrotest_controller.hold). From then on the run stays on that
  ramp whatever the driver marks: HOLD -> ACTIVE does not jump back onto the live test
  (the table at rest at home against a reference that has run on would be a step input of
  up to the signal's amplitude), and a second HOLD continues the same ramp (no jump). A
  driver resumes a test by starting a new run at step 0.
- STOPPED: null valves (the driver holds them at null anyway); the ramp is dropped. The
  next ACTIVE or HOLD state of the run starts a new ramp to home from the measured state
  (the table has moved while the valves were at null).

Status: ERROR while a rejected input is less than ``FAULT_CLEAR_S`` old or the reference
has a rejected block, WARN while the run holds, OK otherwise; the counters add up.
"""
from __future__ import annotations

import collections
import time
from collections.abc import Callable, Mapping
from typing import NamedTuple

import numpy as np

from hydrotest_controller.errors import LawInputError
from hydrotest_controller.gains import Gains
from hydrotest_controller.hold import HoldError, HoldTrajectory
from hydrotest_controller.laws import ControlLaw
from hydrotest_model.enums import SupervisorState
from hydrotest_model.envelope import envelope_violations
from hydrotest_model.reference_window import ReferenceWindow

FAULT_CLEAR_S = 1.0   # a rejected input keeps the status at ERROR this long [s]
HOLD_SETTINGS = ('hold_brake_s', 'hold_max_velocity', 'hold_max_acceleration',
                 'hold_min_duration_s')


class Answer(NamedTuple):
    """The ValveCommand answering one state: step, the state's stamp [ns], command [V]."""

    step: int
    stamp_ns: int
    command: np.ndarray
    saturated: bool


class ControllerCore:
    """The controller's decisions for one law, state by state.

    Parameters
    ----------
    law : ControlLaw
        The compiled law of the configured rig and case.
    settings : mapping
        ``bandwidth_hz`` [Hz] and the hold ramp (``HOLD_SETTINGS``), see the node's PARAMS.
    report : callable(kind, text)
        Called for every rejected input (the node logs it, throttled, and reports it).
    warn : callable(text)
        Called for events worth a warning: a hold starting, a new run.
    clock : callable() -> float
        Monotonic time [s], for the status clearing (``FAULT_CLEAR_S``).
    """

    def __init__(self, law: ControlLaw, settings: Mapping, report: Callable[[str, str], None],
                 warn: Callable[[str], None], clock: Callable[[], float] = time.monotonic):
        self.law = law
        self.settings = dict(settings)       # what the current run uses
        self._report, self._warn, self._clock = report, warn, clock
        self.n_act = law.n_actuators
        self._null = np.zeros(self.n_act)
        self._home = np.asarray(law.rig.x1_home, dtype=float)
        self.reference = ReferenceWindow()   # (count, 4, 6) blocks by first step
        self.dt = 0.0
        self.hold_from: int | None = None     # first step of a rejected block
        self.readers_matched = False
        self.answered = self.rejected_states = self.rejected_chunks = 0
        self.last_fault = ''
        self._last_rejection_s = -float('inf')
        self.new_run()

    def new_run(self) -> None:
        """Forget the states of a run (start, or the driver restarted at step 0)."""
        self.pending: collections.deque[Mapping] = collections.deque()
        self.last_step = -1
        self._last_stamp_ns = -1
        self._last_supervisor = SupervisorState.ACTIVE
        self._latched = False                 # this run has held: the rest of it holds
        self._hold: tuple[int, HoldTrajectory] | None = None   # (first step, ramp)

    def apply_settings(self, settings: Mapping) -> None:
        """New bandwidth or hold ramp for what follows (a rebuilt law if the bandwidth
        changed; the node decides when: lockstep at the next run, wall time at once)."""
        if settings['bandwidth_hz'] != self.settings['bandwidth_hz']:
            self.law = ControlLaw(self.law.rig, self.law.case,
                                  Gains.triple_pole(2.0 * np.pi * settings['bandwidth_hz']))
        self.settings = dict(settings)

    # -- reference ---------------------------------------------------------------------------

    def take_block(self, start: int, total: int, dt: float, block: np.ndarray) -> list[Answer]:
        """A block of setpoints (count, 4, 6) from step `start` of a `total`-step test with
        period `dt` [s]; rejected (and held from) if it does not fit the test or the rig.
        Returns the waiting states it lets through."""
        try:
            self._check_block(start, total, dt, block)
        except ValueError as exc:
            return self.reject_block(start, str(exc))
        if self.reference.total_steps is None:
            self.reference.total_steps, self.dt = total, float(dt)
        self.reference.add(start, block)
        return self._after_reference()

    def reject_block(self, start: int, reason: str) -> list[Answer]:
        """A block that cannot be used (e.g. malformed): hold from its first step on."""
        self.rejected_chunks += 1
        self._fault('chunk', f'rejected setpoint chunk at step {start}: {reason}; holding '
                    'from there')
        self.hold_from = start if self.hold_from is None else min(self.hold_from, start)
        return self._after_reference()

    def _check_block(self, start: int, total: int, dt: float, block: np.ndarray) -> None:
        first_total = self.reference.total_steps
        if first_total is not None and (total != first_total or dt != self.dt):
            raise ValueError(f'total_steps {total}, dt {dt} differ from the first chunk '
                             f'({first_total}, {self.dt})')
        if not (np.isfinite(dt) and dt > 0.0):
            raise ValueError(f'dt {dt} s must be finite and > 0')
        violations = envelope_violations(self.law.rig, block, start_step=start)
        if violations:
            raise ValueError('; '.join(str(v) for v in violations[:3]))

    def _after_reference(self) -> list[Answer]:
        # keep the step before the oldest unanswered state on (a hold freezes that one)
        oldest = self.pending[0][0]['step'] if self.pending else self.last_step + 1
        self.reference.release(oldest - 1)
        return self._drain_pending()

    @property
    def ready(self) -> bool:
        """Ready once the reference's length is known (or a block was rejected: then the
        controller holds). States that come earlier wait in order, so readiness waits for
        nothing else (a new run's first chunks come only once the run has begun)."""
        return bool(self.reference.total_steps) or self.hold_from is not None

    def match_readers(self) -> list[Answer]:
        """The expected valve_command readers are matched: answer what waited for them."""
        self.readers_matched = True
        return self._drain_pending()

    # -- states ------------------------------------------------------------------------------

    def take_state(self, state: Mapping, stamp_ns: int) -> list[Answer]:
        """A decoded TableState (step, supervisor, position, velocity, acceleration,
        pressure) stamped `stamp_ns`: its answer and those of states it lets through, or
        nothing yet if it has to wait."""
        step = state['step']
        if step == 0 and self.last_step > 0:
            self._warn(f'TableState step 0 after step {self.last_step}: the driver restarted, '
                       'new run')
            self.new_run()
        if step <= self.last_step or stamp_ns < self._last_stamp_ns:
            return [self.reject_state('order', step, stamp_ns,
                                      f'step {step} (stamp {stamp_ns} ns) is not after step '
                                      f'{self.last_step} (stamp {self._last_stamp_ns} ns)')]
        self.last_step, self._last_stamp_ns = step, stamp_ns
        if self.pending or not self._can_answer(step):
            self.pending.append((state, stamp_ns))  # keep the order
            return []
        return [self._answer(state, stamp_ns)]

    def reject_state(self, kind: str, step: int, stamp_ns: int, reason: str) -> Answer:
        """A state that cannot be used: null valves (not saturated), counted and reported."""
        self._rejected(kind, f'rejected TableState {step}: {reason}: valves at null')
        return self._null_answer(step, stamp_ns)

    def reject_unreadable(self, reason: str) -> None:
        """A state whose step cannot be read: counted and reported, not answered."""
        self._rejected('unreadable', f'rejected TableState: {reason}; step unknown, not '
                       'answered')

    def _can_answer(self, step: int) -> bool:
        """Readers matched, and the step's setpoint here or not needed (the run holds)."""
        return self.readers_matched and (
            self._latched or self.reference.covers(step)
            or (self.hold_from is not None and step >= self.hold_from))

    def _drain_pending(self) -> list[Answer]:
        answers = []
        while self.pending and self._can_answer(self.pending[0][0]['step']):
            answers.append(self._answer(*self.pending.popleft()))
        return answers

    def _answer(self, state: Mapping, stamp_ns: int) -> Answer:
        step, supervisor = state['step'], state['supervisor']
        if supervisor == SupervisorState.STOPPED:
            self._latched = True
            self._hold = None                  # the next ramp starts from the measured state
            self._last_supervisor = SupervisorState.STOPPED
            return self._null_answer(step, stamp_ns)
        holding = (self._latched or supervisor == SupervisorState.HOLD
                   or (self.hold_from is not None and step >= self.hold_from))
        try:
            ref = self._hold_sample(state) if holding else self.reference.row(step)
            out = self.law.command_compiled(state['position'], state['velocity'],
                                            state['acceleration'], state['pressure'], ref)
        except (LawInputError, HoldError) as exc:  # NaN, inf: answer safely, keep running
            self._rejected('non-finite', f'TableState {step}: {exc}: valves at null')
            return self._null_answer(step, stamp_ns)
        self._last_supervisor = supervisor
        self.answered += 1
        return Answer(step, stamp_ns, out.u, out.saturated)

    def _null_answer(self, step: int, stamp_ns: int) -> Answer:
        self.answered += 1
        return Answer(step, stamp_ns, self._null, False)

    def _hold_sample(self, state: Mapping) -> np.ndarray:
        """The hold ramp's sample for this state, starting the ramp if the hold just began:
        from the reference where it was frozen (the run was tracking), or from the measured
        state (after a stop, or with no reference before it)."""
        step = state['step']
        if self._hold is None:
            rejected = self.hold_from is not None and step >= self.hold_from
            frozen = self.hold_from - 1 if rejected else step
            frozen_ref = self.reference.row(frozen) if frozen >= 0 else None
            if (self._last_supervisor == SupervisorState.ACTIVE and not self._latched
                    and frozen_ref is not None):
                start = frozen_ref.copy()
            else:
                start = np.stack([state['position'], state['velocity'],
                                  state['acceleration'], np.zeros(6)])
            cfg = self.settings
            ramp = HoldTrajectory(start, self._home, cfg['hold_brake_s'],
                                  cfg['hold_max_velocity'], cfg['hold_max_acceleration'],
                                  cfg['hold_min_duration_s'])
            self._hold = (step, ramp)
            self._latched = True
            self._warn(f'hold from step {step}: brake, then ramp to rest at home in '
                       f'{ramp.duration_s:.2f} s' + (f' ({ramp.limited})' if ramp.limited else '')
                       + '; the run holds until a new one starts at step 0')
        first, ramp = self._hold
        return ramp.sample((step - first) * (self.dt or 1e-4))

    # -- faults and status -------------------------------------------------------------------

    def _rejected(self, kind: str, text: str) -> None:
        self.rejected_states += 1
        self._last_rejection_s = self._clock()
        self._fault(kind, text)

    def _fault(self, kind: str, text: str) -> None:
        self.last_fault = text
        self._report(kind, text)

    @property
    def holding(self) -> bool:
        """True while the run holds (a ramp to rest, or at rest at home after one)."""
        return self._hold is not None

    def status(self) -> tuple[str, str]:
        """('error' | 'warn' | 'ok', message) of the status now (module docstring)."""
        if self.hold_from is not None:
            return 'error', self.last_fault
        if self._clock() - self._last_rejection_s < FAULT_CLEAR_S:
            return 'error', self.last_fault
        if self.holding:
            return 'warn', 'hold (until a new run starts at step 0)'
        return 'ok', 'ok'
