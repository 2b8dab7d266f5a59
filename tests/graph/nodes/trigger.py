"""Test node: call a std_srvs/Trigger service once and print the response as one JSON line.

Usage: trigger.py SERVICE [TIMEOUT_S]. Prints {"t_call": ..., "t": ..., "success": ...,
"message": ..., "attempts": n} (time.monotonic() [s] when the first request went out and
when the response arrived) and exits 0; exits 1 with a line on stderr when the service does
not appear or answer within TIMEOUT_S (default 30).

A request is sent again when ATTEMPT_S pass without a response: a client that sees the
service can still send its request before the server's response writer has matched the
client's reader (discovery is not symmetric, and slow on a busy machine), and that
response is lost. The services called here (arm, stop) answer a repeated call the same.
"""
import json
import sys
import time

import rclpy
from std_srvs.srv import Trigger

ATTEMPT_S = 5.0   # without a response for this long, the request is sent again [s]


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
        t_call, futures = time.monotonic(), []
        sent = t_call
        while not any(f.done() for f in futures):
            now = time.monotonic()
            if now >= deadline:
                print(f'service {service}: no response within {timeout_s} s ({len(futures)} '
                      'requests)', file=sys.stderr)
                return 1
            if not futures or now >= sent + ATTEMPT_S:
                futures.append(client.call_async(Trigger.Request()))
                sent = now
            rclpy.spin_once(node, timeout_sec=0.01)
        future = next(f for f in futures if f.done())
        response = future.result()
        print(json.dumps({'t_call': t_call, 't': time.monotonic(),
                          'success': response.success, 'message': response.message,
                          'attempts': len(futures)}),
              flush=True)
        return 0
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    sys.exit(main())
