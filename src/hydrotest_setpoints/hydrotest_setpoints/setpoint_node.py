"""`hydrotest_setpoints setpoints`: stream the test signal ahead of the clock, keyed by step.

At start the whole reference is sampled on the control grid (t_k = k dt from the
integer k). Once `expected_subscribers` readers of setpoint_chunk are matched, it
goes out as SetpointChunk messages of `chunk_steps` samples (reliable, KEEP_ALL:
nothing is dropped however far ahead it runs). For every TableState of step k it
also publishes the Setpoint of step k, which records the reference actually used.
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
from rclpy.clock import Clock, ClockType
from rclpy.node import Node

from hydrotest_msgs.msg import Setpoint, SetpointChunk, TableState
from hydrotest_ros.conversions import header_stamp_and_step, time_from_ns
from hydrotest_ros.node_main import run_node
from hydrotest_ros.parameters import Param, declare
from hydrotest_ros.topics import CONTROL_QOS, SETPOINT, SETPOINT_CHUNK, TABLE_STATE
from hydrotest_setpoints.signal_set import SHIPPED_SETS, load_signal_set, signal_set_path
from hydrotest_setpoints.signals import sample

PARAMS = (
    Param('signal_set', 'standard', 'shipped signal set (standard, large) or a signal-set file'),
    Param('signal', '', "signal of the set; '': the set's default"),
    Param('amplitude_scale', 0.0, "overrides the set's amplitude scale [1]; 0: the file's",
          0.0, 100.0),
    Param('dt', 1e-4, 'control period [s]; must equal the plant dt', 1e-6, 1e-2),
    Param('settle_s', 0.1, 'time appended after the signal ends (table at rest) [s]', 0.0, 60.0),
    Param('chunk_steps', 1000, 'samples per SetpointChunk', 1, 100000),
    Param('expected_subscribers', 2, 'setpoint_chunk readers to wait for (controller, plant)',
          1, 64),
    Param('publish_setpoint', True, 'answer each TableState with the Setpoint of its step'),
)


def reference_samples(values: dict) -> np.ndarray:
    """The sampled reference (n_steps, 4, 6) for the node's parameter values."""
    name = values['signal_set']
    path = signal_set_path(name) if name in SHIPPED_SETS else Path(name)
    scale = values['amplitude_scale'] or None
    signal = load_signal_set(path, amplitude_scale=scale).signal(values['signal'] or None)
    n_steps = math.ceil((signal.duration + values['settle_s']) / values['dt'] - 1e-9)
    return sample(signal, values['dt'], n_steps)


class SetpointNode(Node):
    """Publishes the reference as chunks ahead of time and per step on demand."""

    def __init__(self) -> None:
        super().__init__('hydrotest_setpoints')
        self.cfg = declare(self, PARAMS)
        self.samples = reference_samples(self.cfg)
        self._dt_ns = round(self.cfg['dt'] * 1e9)
        self._chunk_pub = self.create_publisher(SetpointChunk, SETPOINT_CHUNK, CONTROL_QOS)
        self._setpoint_pub = self.create_publisher(Setpoint, SETPOINT, CONTROL_QOS)
        self._setpoint = Setpoint()
        if self.cfg['publish_setpoint']:
            self.create_subscription(TableState, TABLE_STATE, self._on_state, CONTROL_QOS,
                                     raw=True)
        self._wait = self.create_timer(0.01, self._publish_chunks,
                                       clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().info(f'{self.samples.shape[0]} steps of {self.cfg["signal_set"]}/'
                               f'{self.cfg["signal"] or "default"}')

    def _publish_chunks(self) -> None:
        if self._chunk_pub.get_subscription_count() < self.cfg['expected_subscribers']:
            return
        self._wait.cancel()
        total, size = self.samples.shape[0], self.cfg['chunk_steps']
        for start in range(0, total, size):
            block = self.samples[start:start + size]
            chunk = SetpointChunk(start_step=start, dt=self.cfg['dt'], count=block.shape[0],
                                  total_steps=total, last=start + size >= total)
            chunk.header.stamp = time_from_ns(start * self._dt_ns)
            chunk.position, chunk.velocity, chunk.acceleration, chunk.jerk = (
                block[:, q, :].ravel() for q in range(4))
            self._chunk_pub.publish(chunk)
        self.get_logger().info(f'published {total} steps in {math.ceil(total / size)} chunks')

    def _on_state(self, data: bytes) -> None:
        stamp_ns, step = header_stamp_and_step(data)
        k = min(step, self.samples.shape[0] - 1)  # past the end: hold the last (rest) sample
        msg = self._setpoint
        msg.header.stamp = time_from_ns(stamp_ns)
        msg.step = step
        msg.position, msg.velocity, msg.acceleration, msg.jerk = self.samples[k]
        self._setpoint_pub.publish(msg)


def main(args: list[str] | None = None) -> int:
    """Console script `setpoints`."""
    return run_node(SetpointNode, args=args)


if __name__ == '__main__':
    sys.exit(main())
