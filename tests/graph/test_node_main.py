"""hydrotest_ros.node_main.run_node: how every hydrotest node starts and stops."""
from __future__ import annotations

import signal

import pytest

pytestmark = pytest.mark.graph


def test_sigint_while_the_node_is_being_built_is_a_normal_stop(processes):
    """`hydrotest up` stops its nodes with SIGINT whenever it gives up, possibly before a
    node's constructor is done: exit 0, no traceback."""
    proc = processes.start_node_script('slow_start', '2')
    assert proc.stdout.readline().strip() == 'building'
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 0, err
    assert 'Traceback' not in err, err
