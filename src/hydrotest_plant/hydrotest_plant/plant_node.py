"""`hydrotest_plant plant`: the emulated rig as a ROS 2 node (a thin wrapper of hydrotest_model).

Lockstep (simulated time, default): publish TableState/ActuatorState of step k,
wait for the ValveCommand of step k, integrate one period with it held, repeat.
The first state goes out only after the start-up barrier: armed, the expected
number of table_state subscribers matched, and the test length known from the
first SetpointChunk. At the last step the plant announces RunState.COMPLETE.
Wall time: integrate on a steady timer, hold the newest command, and null the
valves when no command arrived for `command_timeout_s` (watchdog).
"""
from __future__ import annotations

import sys
import time

import numpy as np
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rosgraph_msgs.msg import Clock as ClockMsg
from std_srvs.srv import Trigger

from hydrotest_model.plant import Plant
from hydrotest_msgs.msg import ActuatorState, SetpointChunk, TableState, ValveCommand
from hydrotest_plant.config import TimeMode, plant_config
from hydrotest_ros.conversions import (
    TableStateArrays,
    fill_actuator_state,
    fill_table_state,
    time_from_ns,
)
from hydrotest_ros.local_link import LocalLink
from hydrotest_ros.node_main import run_node
from hydrotest_ros.parameters import Param, declare
from hydrotest_ros.profiling import PhaseTimer
from hydrotest_ros.run_status import RunState, run_status
from hydrotest_ros.topics import (
    ACTUATOR_STATE,
    ARM_SERVICE,
    CLOCK,
    CONTROL_QOS,
    DIAGNOSTICS,
    SETPOINT_CHUNK,
    STOP_SERVICE,
    TABLE_STATE,
    VALVE_COMMAND,
)

PLANT_STATUS = 'hydrotest: plant'
STEP_PHASES = ('wait_for_command', 'command_in', 'integrate', 'outputs', 'publish_table_state',
               'publish_sensors_clock')
"""Phases of one lockstep period, timed in the plant and reported on /diagnostics as
us_per_step:<phase>. wait_for_command is the round trip through DDS and the controller."""
PARAMS = (
    Param('rig', 'nominal_l8', 'shipped rig name (nominal_l6, nominal_l8) or rig file path'),
    Param('dt', 1e-4, 'control period [s] (10 kHz)', 1e-6, 1e-2),
    Param('substeps', 0, 'RK4 sub-steps per period; 0: from the stiffest pole', 0, 1000),
    Param('time_mode', 'lockstep', 'lockstep (simulated time) or wall (wall-clock timer)'),
    Param('wall_rate_hz', 1000.0, 'step rate in wall mode [Hz]', 1.0, 20000.0),
    Param('command_timeout_s', 0.01, 'wall mode: a command older than this nulls the valves [s]',
          1e-4, 10.0),
    Param('expected_subscribers', 1, 'lockstep barrier: table_state subscribers to wait for',
          1, 64),
    Param('clock_period_steps', 10, 'publish /clock every N steps (1 kHz at 10 kHz)', 1, 100000),
    Param('auto_arm', True, 'arm at start (simulation); false: wait for the arm service'),
    Param('valve_bandwidth_hz', 0.0, 'override of the rig file f_v [Hz]; 0: rig file',
          0.0, 100000.0),
    Param('dry_friction', -1.0, 'override of the rig file F_R [N]; < 0: rig file', -1.0, 1e6),
    Param('frame_id', 'R', 'frame of the table state (inertial frame R)'),
)


class PlantNode(Node):
    """Publishes the table and actuator state, integrates on each valve command.

    `link` (composed mode) carries table_state and valve_command in-process (LocalLink).
    """

    def __init__(self, link: LocalLink | None = None) -> None:
        super().__init__('hydrotest_plant')
        link = link or LocalLink()
        self.cfg = plant_config(declare(self, PARAMS))
        self.plant = Plant(self.cfg.rig, dt=self.cfg.dt, substeps=self.cfg.substeps)
        self._warm_up()
        self.n_act = self.cfg.rig.n_actuators
        self._null = np.zeros(self.n_act)
        self._u = self.plant.equilibrium_command.copy()
        self._dt_ns = round(self.cfg.dt * 1e9)
        self._total_steps: int | None = None
        self._completion: dict[str, str] = {}
        self._state = RunState.WAITING
        self._armed = self.cfg.auto_arm
        self._saturated = self._rejected = self._watchdog_trips = 0
        self._last_command_wall = self._run_started = 0.0
        self._stats_wall, self._stats_step = time.monotonic(), 0
        self._timer = PhaseTimer(STEP_PHASES)
        self._t = PhaseTimer.now()
        self._state_msg, self._actuator_msg = TableState(), ActuatorState()
        self._state_msg.header.frame_id = self.cfg.frame_id
        self._state_pub = link.create_publisher(self, TableState, TABLE_STATE, CONTROL_QOS)
        self._actuator_pub = self.create_publisher(ActuatorState, ACTUATOR_STATE, CONTROL_QOS)
        self._clock_pub = self.create_publisher(ClockMsg, CLOCK, 10)
        self._diag_pub = self.create_publisher(DiagnosticArray, DIAGNOSTICS, CONTROL_QOS)
        link.create_subscription(self, ValveCommand, VALVE_COMMAND, self._on_command, CONTROL_QOS)
        self.create_subscription(SetpointChunk, SETPOINT_CHUNK, self._on_chunk, CONTROL_QOS)
        self.create_service(Trigger, ARM_SERVICE, self._on_arm)
        self.create_service(Trigger, STOP_SERVICE, self._on_stop)
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._barrier = self.create_timer(0.01, self._check_barrier, clock=steady)
        self._wall_timer = None
        self.create_timer(1.0, self._publish_status, clock=steady)
        self.get_logger().info(
            f'rig {self.cfg.rig.name} (l = {self.n_act}), dt = {self.cfg.dt * 1e6:.0f} us, '
            f'{self.plant.substeps} RK4 sub-steps, {self.cfg.time_mode.value}')

    # -- start-up and services ------------------------------------------------------------

    def _warm_up(self) -> None:
        """Load the compiled kernels now, not in the first control period (then start over)."""
        self.plant.step(self.plant.equilibrium_command)
        self.plant.outputs()
        self.plant.reset()

    def _on_chunk(self, chunk: SetpointChunk) -> None:
        if self._total_steps is None:
            self._total_steps = int(chunk.total_steps)
            self.get_logger().info(f'test signal: {self._total_steps} steps')

    def _check_barrier(self) -> None:
        subscribers = self._state_pub.get_subscription_count()
        if not (self._armed and self._total_steps and
                subscribers >= self.cfg.expected_subscribers):
            return
        self._barrier.cancel()
        self._state = RunState.RUNNING
        self._run_started = self._stats_wall = self._last_command_wall = time.monotonic()
        self._timer = PhaseTimer(STEP_PHASES)
        self._t = PhaseTimer.now()
        self.get_logger().info(f'barrier passed ({subscribers} subscribers): running')
        self._announce()
        if self.cfg.time_mode is TimeMode.WALL:
            self._wall_timer = self.create_timer(1.0 / self.cfg.wall_rate_hz, self._wall_tick,
                                                 clock=Clock(clock_type=ClockType.STEADY_TIME))
        self._publish_state()

    def _on_arm(self, _request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        self._armed = True
        response.success, response.message = True, 'armed'
        return response

    def _on_stop(self, _request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        self._armed = False
        self._u = self._null.copy()
        response.success, response.message = True, 'stopped: valves at null'
        self.get_logger().warning('stop requested: valves at null')
        return response

    # -- the loop ---------------------------------------------------------------------------

    def _on_command(self, msg: ValveCommand) -> None:
        if self._state is not RunState.RUNNING:
            return
        self._t = self._timer.lap('wait_for_command', self._t)
        u = np.asarray(msg.command, dtype=np.float64)
        lockstep = self.cfg.time_mode is TimeMode.LOCKSTEP
        if (u.shape != (self.n_act,) or not np.all(np.isfinite(u))
                or (lockstep and msg.step != self.plant.step_index)):
            self._rejected += 1
            self.get_logger().warning(
                f'rejected valve command for step {msg.step} at step {self.plant.step_index} '
                f'({u.shape[0]} values, finite: {bool(np.all(np.isfinite(u)))})',
                throttle_duration_sec=1.0)
            if lockstep:  # lockstep cannot wait for a good one: answer the step safely
                u = self._null
            else:
                return
        self._saturated += bool(msg.saturated)
        self._u = u if self._armed else self._null
        self._last_command_wall = time.monotonic()
        if lockstep:
            self._advance()

    def _wall_tick(self) -> None:
        if time.monotonic() - self._last_command_wall > self.cfg.command_timeout_s:
            if not np.array_equal(self._u, self._null):
                self._watchdog_trips += 1
                self.get_logger().error('valve command stale: valves at null (watchdog)')
                self._u = self._null.copy()
                self._publish_status()
        self._advance()

    def _advance(self) -> None:
        t = self._timer.lap('command_in', self._t)
        self.plant.step(self._u)
        self._t = self._timer.lap('integrate', t)
        if self.plant.step_index >= self._total_steps:
            self._complete()
        else:
            self._publish_state()

    def _publish_state(self) -> None:
        t = self._t
        out = self.plant.outputs()
        stamp_ns = out.step * self._dt_ns
        t = self._timer.lap('outputs', t)
        self._state_pub.publish(fill_table_state(self._state_msg, TableStateArrays(
            out.step, stamp_ns, out.z1, out.z2, out.z3, out.p, out.x_v)))
        t = self._timer.lap('publish_table_state', t)
        self._actuator_pub.publish(fill_actuator_state(
            self._actuator_msg, out.step, stamp_ns, out.actuator_length, out.actuator_velocity,
            out.p_A, out.p_B, out.x_v))
        if out.step % self.cfg.clock_period_steps == 0:
            self._clock_pub.publish(ClockMsg(clock=time_from_ns(stamp_ns)))
        self._t = self._timer.lap('publish_sensors_clock', t)

    def _complete(self) -> None:
        self._state = RunState.COMPLETE
        wall = time.monotonic() - self._run_started
        self._completion = {
            'wall_s': f'{wall:.6f}',
            'real_time_factor': f'{self.plant.step_index * self.cfg.dt / wall:.4f}',
            **{f'us_per_step:{phase}': f'{us:.1f}' for phase, us in
               self._timer.per_step_us(self.plant.step_index, total=True).items()}}
        if self._wall_timer is not None:
            self._wall_timer.cancel()
        self.get_logger().info(f'run complete: {self.plant.step_index} steps')
        self._announce()
        self._publish_status()

    # -- diagnostics ------------------------------------------------------------------------

    def _run_status(self) -> DiagnosticStatus:
        """The run status: state, last step and, once complete, the run's own figures."""
        return run_status(self._state, (self._total_steps or 0) - 1, 'hydrotest_plant',
                          **self._completion)

    def _announce(self) -> None:
        """Publish the run status now (it also goes out with every periodic status, so a
        reader that missed this message still learns of the completion within a second)."""
        array = DiagnosticArray(status=[self._run_status()])
        array.header.stamp = time_from_ns(self.plant.step_index * self._dt_ns)
        self._diag_pub.publish(array)

    def _publish_status(self) -> None:
        now = time.monotonic()
        steps = self.plant.step_index - self._stats_step
        rate = steps / max(now - self._stats_wall, 1e-9)
        self._stats_wall, self._stats_step = now, self.plant.step_index
        faults = self._watchdog_trips or self._rejected
        level = DiagnosticStatus.WARN if faults else DiagnosticStatus.OK
        status = DiagnosticStatus(level=level, name=PLANT_STATUS, hardware_id='hydrotest_plant',
                                  message=self._state.value)
        pairs = {'step': self.plant.step_index, 'total_steps': self._total_steps or 0,
                 'dt': repr(self.cfg.dt), 'step_rate_hz': f'{rate:.1f}',
                 'real_time_factor': f'{rate * self.cfg.dt:.3f}', 'armed': self._armed,
                 'saturated_commands': self._saturated, 'rejected_commands': self._rejected,
                 'watchdog_trips': self._watchdog_trips, 'time_mode': self.cfg.time_mode.value}
        pairs.update({f'us_per_step:{phase}': f'{us:.1f}'
                      for phase, us in self._timer.per_step_us(steps).items()})
        self._timer.reset()
        status.values = [KeyValue(key=k, value=str(v)) for k, v in pairs.items()]
        array = DiagnosticArray(status=[status, self._run_status()])
        array.header.stamp = time_from_ns(self.plant.step_index * self._dt_ns)
        self._diag_pub.publish(array)


def main(args: list[str] | None = None) -> int:
    """Console script `plant`."""
    return run_node(PlantNode, args=args)


if __name__ == '__main__':
    sys.exit(main())
