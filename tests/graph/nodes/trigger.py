"""Test node: call a std_srvs/Trigger service once and print the response as one JSON line.

Usage: trigger.py SERVICE [TIMEOUT_S]. Prints {"t_call": ..., "t": ..., "success": ...,
"message": ...} (time.monotonic() [s] when the request went out and when the response
arrived) and exits 0; exits 1 with a line on stderr when the service does not appear or
answer within TIMEOUT_S (default 30).
"""
import json
import sys
import time

import rclpy
from std_srvs.srv import Trigger


def main() -> int:
    service, timeout_s = sys.argv[1], float(sys.argv[2]) if len(sys.argv) > 2 else 30.0
    rclpy.init()
    node = rclpy.create_node('test_trigger')
    try:
        client = node.create_client(Trigger, service)
        deadline = time.monotonic() + timeout_s
        if not client.wait_for_service(timeout_sec=timeout_s):
            print(f'service {service} not available within {timeout_s} s', file=sys.stderr)
            return 1
        t_call = time.monotonic()
        future = client.call_async(Trigger.Request())
        rclpy.spin_until_future_complete(node, future,
                                         timeout_sec=max(0.1, deadline - time.monotonic()))
        if not future.done():
            print(f'service {service}: no response within {timeout_s} s', file=sys.stderr)
            return 1
        response = future.result()
        print(json.dumps({'t_call': t_call, 't': time.monotonic(),
                          'success': response.success, 'message': response.message}),
              flush=True)
        return 0
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    sys.exit(main())
