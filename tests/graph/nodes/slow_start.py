"""Test node: run_node with a constructor that takes SECONDS (as the plant's warm-up does).

Usage: slow_start.py SECONDS. Prints 'building' once rclpy is up and the constructor has
begun, waits SECONDS, then creates a publisher (which fails if SIGINT shut the context
down meanwhile) and spins.
"""
import sys
import time

from rclpy.node import Node
from std_msgs.msg import UInt64

from hydrotest_ros.node_main import run_node


def slow_start() -> Node:
    node = Node('slow_start')
    print('building', flush=True)
    time.sleep(float(sys.argv[1]))
    node.create_publisher(UInt64, 'slow_start', 10)
    return node


if __name__ == '__main__':
    sys.exit(run_node(slow_start, args=[]))
