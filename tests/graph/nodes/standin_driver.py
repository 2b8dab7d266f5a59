"""A stand-in valve driver, written only from hydrotest_msgs and DESIGN.md section 3.

It does not import the plant or the model package: it is what a hardware team
would write first. Its "rig" is a table on 8 ideal flow-source actuators (no oil
compliance, no valve lag): actuator i extends at `SPEED_PER_VOLT` * u_i, the
table moves by the least-squares inverse of the actuator Jacobian at home, and
the load pressures are the constant ones that carry the weight. It runs in wall
time: every period it publishes TableState of step k and holds the newest
ValveCommand (zero-order hold), nulling it after WATCHDOG_S without one.

Where the controller is late it waits instead of running on (a busy machine slows the
controller, and a table driven by answers to states a second old is a loop with a second's
delay, unbounded): like the plant, its wall clock starts when state 0 is answered (a
controller still taking in the reference answers late); it never runs more than
MAX_LAG_STEPS periods ahead of its newest answer (past that, its clock pauses until the
controller catches up); and after the last period it waits for the last state's answer.
It spins rclpy's EventsExecutor, as the README's driver section asks.
Like the plant, it publishes state 0 only once its expected table_state readers are
matched (the controller; in wall time the setpoint node too, which paces its chunks by the
states; a recorder): state 0 is volatile, a reader matched later never gets it.
Usage: standin_driver.py RIG_YAML STEPS RATE_HZ READERS; prints a JSON line {"event": "running"}
once state 0 is answered and one {"event": "summary", ...} at the end. Its answer latency
percentiles (publication of a state to its command, state 0 aside), `max_command_gap_ms`,
`waits`/`wait_s` (catching up), `stale_periods` (command nulled) and `answer_wait_s` (from
the end of the last period to its answer) measure speed; they are not judged.
"""
import json
import sys
import time

import numpy as np
import rclpy
import yaml
from rclpy.executors import ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

from hydrotest_msgs.msg import TableState, ValveCommand

QOS = QoSProfile(reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_ALL,
                 depth=1000)
SPEED_PER_VOLT = 0.042      # m/s per V: 4.8e-3 m^3/s per mm of spool / A_K, at 0.2 mm/V
WATCHDOG_S = 0.02
MAX_LAG_STEPS = 5           # the newest answer at most this many states old, or wait for it
ANSWER_WAIT_S = 120.0       # deadline for an answer waited for


def home_jacobian(rig: dict) -> np.ndarray:
    """Rows [e_i, a_i x e_i]: actuator rates from table velocity and body rates at home."""
    rows = []
    for joint in rig['actuators']['joints']:
        base, table = np.array(joint['base'], float), np.array(joint['table'], float)
        e = (table - base) / np.linalg.norm(table - base)
        rows.append(np.concatenate([e, np.cross(table, e)]))
    return np.array(rows)


def main() -> None:
    rig = yaml.safe_load(open(sys.argv[1]))
    steps, rate, readers = int(sys.argv[2]), float(sys.argv[3]), int(sys.argv[4])
    J = home_jacobian(rig)
    J_pinv = np.linalg.pinv(J)
    n = J.shape[0]
    # PyYAML reads '1.0e4' (no exponent sign) as a string: convert explicitly
    weight = float(rig['mechanics']['mass']['value']) * float(rig['mechanics']['gravity']['value'])
    area = float(rig['hydraulics']['piston_area']['value'])
    vertical = np.abs(J[:, 2]) > 0.9
    pressure = np.where(vertical, weight / (area * vertical.sum()), 0.0)

    rclpy.init()
    node = rclpy.create_node('standin_driver')
    pub = node.create_publisher(TableState, '/hydrotest/table_state', QOS)
    latest = {'u': np.zeros(n), 'at': 0.0, 'answered': 0, 'stamp_ok': True, 'last_step': -1,
              'max_gap_s': 0.0}
    stamps, sent_at, latency_s = {}, {}, []

    def on_command(msg: ValveCommand) -> None:
        now = time.monotonic()
        if latest['answered']:
            latest['max_gap_s'] = max(latest['max_gap_s'], now - latest['at'])
        latest['u'], latest['at'] = np.asarray(msg.command, dtype=float), now
        if msg.step in sent_at:
            latency_s.append(now - sent_at.pop(msg.step))
        latest['answered'] += 1
        latest['stamp_ok'] &= stamps.get(msg.step) == (msg.header.stamp.sec,
                                                       msg.header.stamp.nanosec)
        latest['last_step'] = msg.step

    node.create_subscription(ValveCommand, '/hydrotest/valve_command', on_command, QOS)
    executor = EventsExecutor()   # what the README's driver section asks for
    executor.add_node(node)

    def spin_until(done, timeout_s: float) -> bool:
        deadline = time.monotonic() + timeout_s
        while not done() and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.01)
        return done()

    z1, z2, z2_old = np.zeros(6), np.zeros(6), np.zeros(6)
    peak, commands_finite, dt = np.zeros(6), True, 1.0 / rate
    try:
        while pub.get_subscription_count() < readers:
            executor.spin_once(timeout_sec=0.05)
        start, stale_periods, waits, wait_s = time.monotonic(), 0, 0, 0.0
        for k in range(steps):
            msg = TableState()
            msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(k * round(dt * 1e9), 10**9)
            stamps[k] = (msg.header.stamp.sec, msg.header.stamp.nanosec)
            msg.header.frame_id = 'R'
            msg.step = k
            msg.position, msg.velocity = z1, z2
            msg.acceleration = (z2 - z2_old) / dt
            msg.pressure = pressure.tolist()
            sent_at[k] = time.monotonic()
            pub.publish(msg)
            if k == 0:  # the wall clock starts with the answer to state 0
                if not spin_until(lambda: latest['answered'] > 0, ANSWER_WAIT_S):
                    raise SystemExit(f'no answer to state 0 within {ANSWER_WAIT_S} s')
                start = time.monotonic() - dt
                print(json.dumps({'event': 'running'}), flush=True)
            while True:  # take what has arrived at least once a period, late or not
                executor.spin_once(timeout_sec=max(0.0, start + (k + 1) * dt
                                                      - time.monotonic()))
                if time.monotonic() >= start + (k + 1) * dt:
                    break
            if latest['last_step'] < k - MAX_LAG_STEPS:  # the controller fell behind
                waited = time.monotonic()
                if not spin_until(lambda k=k: latest['last_step'] >= k - MAX_LAG_STEPS,
                                  ANSWER_WAIT_S):
                    raise SystemExit(f'no answer to state {k - MAX_LAG_STEPS} within '
                                     f'{ANSWER_WAIT_S} s')
                start += time.monotonic() - waited  # the wall clock resumes from here
                waits, wait_s = waits + 1, wait_s + time.monotonic() - waited
            stale = time.monotonic() - latest['at'] > WATCHDOG_S
            stale_periods += stale
            u = np.zeros(n) if stale else latest['u']
            commands_finite &= bool(np.all(np.isfinite(u)))
            z2_old, z2 = z2, J_pinv @ (SPEED_PER_VOLT * np.nan_to_num(u))
            z1 = z1 + z2 * dt
            peak = np.maximum(peak, np.abs(z1))
        ended = time.monotonic()
        spin_until(lambda: latest['last_step'] == steps - 1, ANSWER_WAIT_S)
        latency_ms = 1e3 * np.asarray(latency_s[1:] or [np.nan])  # state 0 waits for readiness
        print(json.dumps({'event': 'summary', 'steps': steps, 'answered': latest['answered'],
                          'latency_ms': {'p50': round(float(np.percentile(latency_ms, 50)), 3),
                                         'p99': round(float(np.percentile(latency_ms, 99)), 3),
                                         'max': round(float(latency_ms.max()), 3)},
                          'max_command_gap_ms': round(1e3 * latest['max_gap_s'], 3),
                          'stamps_copied': bool(latest['stamp_ok']),
                          'last_answered_step': latest['last_step'],
                          'commands_finite': commands_finite, 'peak': peak.tolist(),
                          'stale_periods': stale_periods, 'waits': waits,
                          'wait_s': round(wait_s, 3),
                          'answer_wait_s': round(time.monotonic() - ended, 3)}),
              flush=True)
        while rclpy.ok():
            executor.spin_once(timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()
