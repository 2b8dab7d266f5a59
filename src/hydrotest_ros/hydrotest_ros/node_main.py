"""The Jazzy node main() pattern, once for every hydrotest node (ros2/demos style)."""
from __future__ import annotations

import sys
from collections.abc import Callable

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.node import Node

SPIN_TIMEOUT_S = 0.1
"""Finite spin timeout: in this rclpy build spin_once() without one can burn a core."""


CONFIG_ERRORS = (ValueError, LookupError, OSError)
"""What a node's constructor raises for bad parameters or files (every hydrotest errors
module subclasses one of these): reported in one line, exit code 2, no traceback."""


def run_node(make_node: Callable[[], Node | list[Node]], args: list[str] | None = None) -> int:
    """Init rclpy, build the node(s), spin until SIGINT or shutdown, clean up; return exit code.

    SIGINT (Ctrl-C) and an external shutdown end the node normally (exit 0), so that
    Fast DDS releases its shared-memory segments. A configuration error found while
    building the node ends it with exit code 2 and a one-line message on stderr.
    """
    rclpy.init(args=args)
    nodes: list[Node] = []
    executor = EventsExecutor()
    try:
        try:
            made = make_node()
        except CONFIG_ERRORS as exc:
            print(f'[ERROR] {getattr(make_node, "__name__", "node")}: {exc}', file=sys.stderr)
            return 2
        nodes = made if isinstance(made, list) else [made]
        for node in nodes:
            executor.add_node(node)
        while rclpy.ok():
            executor.spin_once(timeout_sec=SPIN_TIMEOUT_S)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        executor.shutdown()
        for node in nodes:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0
