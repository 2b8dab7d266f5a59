"""The composed layout (one process, plant <-> controller in-process) records what processes do."""
from __future__ import annotations

import pytest
from test_graph_run import CONTROL_TOPICS, control_payloads, hydrotest_up

pytestmark = pytest.mark.graph


def test_composed_run_records_the_same_control_topics_as_processes(ros_env, tmp_path):
    processes, composed = tmp_path / 'processes', tmp_path / 'composed'
    hydrotest_up(ros_env, processes, '--layout', 'processes')
    proc = hydrotest_up(ros_env, composed, '--layout', 'composed')
    assert '(composed, lockstep)' in proc.stdout, proc.stdout
    expected, got = control_payloads(processes), control_payloads(composed)
    assert len(got['/hydrotest/table_state']) == 2000
    for topic in CONTROL_TOPICS:
        assert len(got[topic]) == len(expected[topic]), topic
        assert got[topic] == expected[topic], f'{topic}: payloads or log times differ'
