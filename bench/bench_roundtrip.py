"""Round trip TableState -> ValveCommand between two processes (the lockstep floor).

Prints the median and p99 round trip [us] and the implied lockstep real-time
factor at 10 kHz (100 us / round trip) for the control QoS in use.
Usage: scripts/in_env.sh python bench/bench_roundtrip.py [N]
"""
from __future__ import annotations

import multiprocessing
import os
import statistics
import sys
import time

N_DEFAULT = 5000


def _echo(ready) -> None:
    import rclpy
    from rclpy.experimental import EventsExecutor

    from hydrotest_msgs.msg import TableState, ValveCommand
    from hydrotest_ros.conversions import valve_command_msg
    from hydrotest_ros.topics import CONTROL_QOS

    rclpy.init()
    node = rclpy.create_node('bench_echo')
    pub = node.create_publisher(ValveCommand, '/bench/command', CONTROL_QOS)
    command = [0.0] * 8
    node.create_subscription(TableState, '/bench/state',
                             lambda m: pub.publish(valve_command_msg(m.step, m.header.stamp,
                                                                     command, False)),
                             CONTROL_QOS)
    executor = EventsExecutor()
    executor.add_node(node)
    ready.set()
    try:
        while rclpy.ok():
            executor.spin_once(timeout_sec=0.1)
    except KeyboardInterrupt:
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else N_DEFAULT
    ready = multiprocessing.Event()
    child = multiprocessing.Process(target=_echo, args=(ready,))
    child.start()
    ready.wait()

    import numpy as np
    import rclpy
    from rclpy.experimental import EventsExecutor

    from hydrotest_msgs.msg import TableState, ValveCommand
    from hydrotest_ros.topics import CONTROL_QOS

    rclpy.init()
    node = rclpy.create_node('bench_ping')
    got = []
    node.create_subscription(ValveCommand, '/bench/command', lambda m: got.append(m.step),
                             CONTROL_QOS)
    pub = node.create_publisher(TableState, '/bench/state', CONTROL_QOS)
    executor = EventsExecutor()
    executor.add_node(node)
    while pub.get_subscription_count() == 0 or len(node.get_publishers_info_by_topic(
            '/bench/command')) == 0:
        executor.spin_once(timeout_sec=0.01)
    time.sleep(0.5)
    msg = TableState()
    msg.pressure = [2.2e6] * 8
    msg.spool = [0.0] * 8
    rtt = []
    for k in range(n):
        msg.step = k
        msg.position = np.full(6, 1e-3 * k)
        t0 = time.perf_counter()
        pub.publish(msg)
        while len(got) <= k:
            executor.spin_once(timeout_sec=1.0)
        rtt.append(time.perf_counter() - t0)
    node.destroy_node()
    rclpy.try_shutdown()
    os.kill(child.pid, 2)
    child.join()
    rtt_us = sorted(1e6 * r for r in rtt[n // 10:])
    median = statistics.median(rtt_us)
    print(f'round trip over {len(rtt_us)} steps: median {median:.0f} us, '
          f'p99 {rtt_us[int(0.99 * len(rtt_us))]:.0f} us -> lockstep RTF at 10 kHz <= '
          f'{100.0 / median:.2f}')


if __name__ == '__main__':
    main()
