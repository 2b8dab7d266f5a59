"""Fault battery (issue 6): bad input into the live controller and plant processes.

Each bad input must give a clear log line and a diagnostic, leave the node running, and
put the valves in a safe state (null command) where a command is due. The scenarios run
in order against one controller process (tests/graph/nodes/fault_injector.py plays the
driver); the reference covers steps 0..999 of 2000 until a bad chunk makes the
controller hold from step 1000 on. A state that cannot be decoded does not count as seen:
the next well-formed state of the same step is answered normally.
"""
from __future__ import annotations

import json
import signal

import pytest

pytestmark = pytest.mark.graph

NULL = [0.0] * 8
CONTROLLER_SCENARIOS = [
    {'name': 'good_0', 'kind': 'state', 'step': 0},
    {'name': 'good_1', 'kind': 'state', 'step': 1},
    {'name': 'nan_position', 'kind': 'state', 'step': 2, 'set': ['position', 0, 'nan']},
    {'name': 'inf_pressure', 'kind': 'state', 'step': 3, 'set': ['pressure', 4, 'inf']},
    {'name': 'nan_acceleration', 'kind': 'state', 'step': 4,
     'set': ['acceleration', 5, 'nan']},
    {'name': 'short_pressure', 'kind': 'state', 'step': 5, 'pressure_len': 7},
    {'name': 'truncated', 'kind': 'raw', 'step': 6, 'truncate': 120},
    {'name': 'garbage', 'kind': 'raw', 'garbage': True},
    {'name': 'good_7', 'kind': 'state', 'step': 7},
    {'name': 'repeated_step', 'kind': 'state', 'step': 7},
    {'name': 'older_step', 'kind': 'state', 'step': 3},
    {'name': 'stamp_backwards', 'kind': 'state', 'step': 8, 'stamp_ns': 100},
    {'name': 'good_9', 'kind': 'state', 'step': 9},
    {'name': 'stopped', 'kind': 'state', 'step': 10, 'supervisor': 2},
    {'name': 'hold', 'kind': 'state', 'step': 11, 'supervisor': 1},
    {'name': 'stopped_again', 'kind': 'state', 'step': 12, 'supervisor': 2},
    {'name': 'rearmed_nan', 'kind': 'state', 'step': 13, 'supervisor': 1,
     'set': ['velocity', 2, 'nan']},
    {'name': 'chunk_nan', 'kind': 'chunk', 'start': 1500, 'count': 100,
     'set': ['velocity', 1, 'nan']},
    {'name': 'chunk_short', 'kind': 'chunk', 'start': 1400, 'count': 100, 'short': True},
    {'name': 'chunk_stroke', 'kind': 'chunk', 'start': 1300, 'count': 100,
     'set': ['position', 2, 0.3]},
    {'name': 'chunk_jerk', 'kind': 'chunk', 'start': 1000, 'count': 100,
     'set': ['jerk', 0, 1e9]},
    {'name': 'held_after_bad_chunk', 'kind': 'state', 'step': 1000},
]


@pytest.fixture(scope='module')
def controller_battery(module_processes):
    """Run every controller scenario once: (results by name, controller alive, its log)."""
    controller = module_processes.start('hydrotest', 'run', 'hydrotest_controller',
                                        'controller')
    injector = module_processes.start_node_script('fault_injector',
                                                  json.dumps(CONTROLLER_SCENARIOS))
    out, err = injector.communicate(timeout=240)
    assert injector.returncode == 0, err[-3000:]
    alive = controller.poll() is None
    controller.send_signal(signal.SIGINT)
    _, log = controller.communicate(timeout=30)
    return {r['name']: r for r in map(json.loads, out.splitlines())}, alive, log


def test_the_controller_survives_the_whole_battery(controller_battery):
    results, alive, log = controller_battery
    assert alive, 'the controller died during the fault battery'
    assert [r for r in CONTROLLER_SCENARIOS if r['name'] not in results] == []
    assert 'Traceback' not in log


def test_every_kind_of_fault_has_a_log_line(controller_battery):
    log = controller_battery[2]
    for text in ('must be finite', 'pressure has 7 values, expected 8', 'step unknown',
                 'rejected setpoint chunk at step 1500', 'hold from step'):
        assert text in log, text


def _answer(results, name):
    answer = results[name]['answer']
    assert answer is not None, f'{name}: no ValveCommand'
    return answer


@pytest.mark.parametrize('name', ['good_0', 'good_1', 'good_7', 'good_9'])
def test_good_states_get_a_command(controller_battery, name):
    answer = _answer(controller_battery[0], name)
    assert answer['command'] != NULL and all(abs(u) < 10.0 for u in answer['command'])


@pytest.mark.parametrize(('name', 'text'), [
    ('nan_position', 'must be finite'),
    ('inf_pressure', 'must be finite'),
    ('nan_acceleration', 'must be finite'),
    ('short_pressure', 'pressure has 7 values, expected 8'),
    ('truncated', 'truncated'),
    ('repeated_step', 'is not after step 7'),
    ('older_step', 'step 3'),
    ('stamp_backwards', 'stamp 100 ns'),
    ('rearmed_nan', 'must be finite'),   # a hold ramp from a measured state with a NaN
])
def test_bad_states_are_answered_with_null_valves_and_reported(controller_battery, name, text):
    results = controller_battery[0]
    answer = _answer(results, name)
    assert answer['command'] == NULL, name
    status = results[name]['status']
    assert status['level'] == 2, status            # ERROR on /diagnostics
    assert text in status['values']['last_fault'], status['values']['last_fault']


def test_a_state_without_a_readable_step_is_reported(controller_battery):
    result = controller_battery[0]['garbage']
    assert result['answer'] is None
    assert 'step unknown' in result['status']['values']['last_fault']


def test_the_reply_carries_the_states_stamp(controller_battery):
    results = controller_battery[0]
    assert _answer(results, 'good_7')['stamp_ns'] == 7 * 100_000
    assert _answer(results, 'stamp_backwards')['stamp_ns'] == 100


def test_supervisor_states_stop_and_hold(controller_battery):
    results = controller_battery[0]
    assert _answer(results, 'stopped')['command'] == NULL
    held = _answer(results, 'hold')
    assert held['command'] != NULL                  # held under control, not dropped
    assert results['hold']['status']['values']['hold'] == 'True'


@pytest.mark.parametrize(('name', 'text'), [
    ('chunk_nan', 'rejected setpoint chunk at step 1500'),
    ('chunk_short', 'expected 600 each'),
    ('chunk_stroke', 'stroke'),
    ('chunk_jerk', 'jerk'),
])
def test_bad_chunks_are_rejected_and_reported(controller_battery, name, text):
    status = controller_battery[0][name]['status']
    assert status['level'] == 2
    assert text in status['values']['last_fault'], status['values']['last_fault']


def test_rejected_chunks_are_counted_and_the_controller_holds_from_them(controller_battery):
    results = controller_battery[0]
    assert results['chunk_jerk']['status']['values']['rejected_chunks'] == '4'
    held = _answer(results, 'held_after_bad_chunk')   # no valid setpoint: answered on hold
    assert held['command'] != NULL and all(abs(u) < 10.0 for u in held['command'])


def test_a_signal_beyond_the_rig_is_refused_before_anything_is_published(processes):
    """The setpoint node checks the reference against the rig's envelope at start."""
    proc = processes.start('hydrotest', 'run', 'hydrotest_setpoints', 'setpoints',
                           '--ros-args', '-p', 'amplitude_scale:=100.0')
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 2, err[-2000:]
    assert 'reference outside the envelope of rig nominal_l8' in err
    assert 'stroke of' in err and 'Traceback' not in err
