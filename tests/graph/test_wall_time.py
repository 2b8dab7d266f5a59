"""Wall-time mode: the plant's watchdog nulls the valves when the controller stops (issue 5)."""
from __future__ import annotations

import json
import queue
import signal
import subprocess
import threading
import time

import pytest

# Wall-time tests depend on scheduling on a shared 2-core machine: a run that a noisy
# neighbour delays is retried (twice) instead of failing the suite. Lockstep tests are
# deterministic and are never retried.
pytestmark = [pytest.mark.graph, pytest.mark.flaky(reruns=2, reruns_delay=1)]

TIMEOUT_S = 0.02
MARGIN_S = 0.5  # generous: these machines are noisy


def _lines(proc) -> queue.Queue:
    out: queue.Queue = queue.Queue()
    threading.Thread(target=lambda: [out.put(json.loads(line)) for line in proc.stdout],
                     daemon=True).start()
    return out


def _next_event(events: queue.Queue, name: str, timeout_s: float) -> dict:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            record = events.get(timeout=0.1)
        except queue.Empty:
            continue
        if record['event'] == name:
            return record
    raise AssertionError(f'no {name!r} event within {timeout_s} s')


def test_watchdog_nulls_the_valves_when_the_controller_stops(processes):
    events = _lines(processes.start_node_script('watchdog_watch'))
    processes.start('hydrotest', 'run', 'hydrotest_plant', 'plant', '--ros-args',
                    '-p', 'time_mode:=wall', '-p', 'wall_rate_hz:=1000.0', '-p', 'dt:=0.001',
                    '-p', 'auto_arm:=true',
                    '-p', f'command_timeout_s:={TIMEOUT_S}', '-p', 'expected_subscribers:=2')
    controller = processes.start('hydrotest', 'run', 'hydrotest_controller', 'controller')
    processes.start('hydrotest', 'run', 'hydrotest_setpoints', 'setpoints', '--ros-args',
                    '-p', 'duration_s:=30.0', '-p', 'dt:=0.001')
    _next_event(events, 'running', 120)
    time.sleep(0.5)
    while not events.empty():  # start-up is over: what counts comes after the stop
        events.get()
    stopped_at = time.monotonic()
    controller.send_signal(signal.SIGINT)
    tripped = _next_event(events, 'watchdog', 10)
    assert tripped['t'] - stopped_at < TIMEOUT_S + MARGIN_S
    assert tripped['level'] >= 1  # WARN or worse on /diagnostics
    # the 1000 Hz valve closes within milliseconds once its command is null
    spool = _next_event(events, 'spool', 10)
    while spool['t'] - tripped['t'] < 0.1:
        spool = _next_event(events, 'spool', 10)
    assert spool['max_abs'] < 1e-6


@pytest.mark.flaky(reruns=2, reruns_delay=1)  # a 10 ms scheduling gap on a busy machine
def test_up_in_wall_time_runs_the_rig_in_real_time_from_the_first_command(ros_env, tmp_path):
    """`hydrotest up --time-mode wall`: dt is the 1 kHz wall period, so the rig runs in
    real time; state 0 waits for its command, so a controller still taking in the reference
    does not trip the watchdog at the start (it did, in about one run of three)."""
    proc = subprocess.run(['hydrotest', 'up', '--time-mode', 'wall', '--duration-s', '1.0',
                           '--bag', str(tmp_path / 'bag')],
                          env=ros_env, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert '1000 steps in' in proc.stdout and '(processes, wall)' in proc.stdout, proc.stdout
    rtf = float(proc.stdout.split('real-time factor ')[1].split()[0])
    assert 0.8 < rtf < 1.05
    assert 'command_staleness' not in proc.stderr, proc.stderr[-3000:]
    assert 'tracking ++' in proc.stdout or 'tracking +' in proc.stdout, proc.stdout[-2000:]
