"""Helpers of the fault-injecting test nodes (command_injector.py, fault_injector.py)."""
import time

import rclpy
from diagnostic_msgs.msg import DiagnosticStatus


def status_record(status: DiagnosticStatus) -> dict:
    """A diagnostic status as JSON-ready data: message, level (int), values by key."""
    return {'message': status.message, 'level': int.from_bytes(status.level, 'little'),
            'values': {kv.key: kv.value for kv in status.values}}


def spin_until(node, done, timeout_s: float, period_s: float = 0.01) -> bool:
    """Spin `node` until done() is true or timeout_s has passed; returns done()."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if done():
            return True
        rclpy.spin_once(node, timeout_sec=period_s)
    return done()
