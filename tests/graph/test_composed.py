"""The in-process layouts record what separate processes do, byte for byte.

composed: every node in one process; loop: plant and controller in one process (the
lockstep hop in-process), setpoint node and recorder as their own processes.
"""
from __future__ import annotations

import pytest
from test_graph_run import CONTROL_TOPICS, control_payloads, hydrotest_up

pytestmark = pytest.mark.graph


@pytest.fixture(scope='module')
def processes_run(module_ros_env, tmp_path_factory):
    bag = tmp_path_factory.mktemp('processes') / 'bag'
    hydrotest_up(module_ros_env, bag, '--layout', 'processes')
    return control_payloads(bag)


@pytest.mark.parametrize('layout', ['composed', 'loop'])
def test_layout_records_the_same_control_topics_as_processes(processes_run, ros_env, tmp_path,
                                                             layout):
    bag = tmp_path / layout
    proc = hydrotest_up(ros_env, bag, '--layout', layout)
    assert f'({layout}, lockstep)' in proc.stdout, proc.stdout
    got = control_payloads(bag)
    assert len(got['/hydrotest/table_state']) == 2000
    for topic in CONTROL_TOPICS:
        assert len(got[topic]) == len(processes_run[topic]), topic
        assert got[topic] == processes_run[topic], f'{topic}: payloads or log times differ'
