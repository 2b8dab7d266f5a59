"""TableState and ValveCommand cross a process boundary unchanged (issue 2)."""
from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).parent / 'nodes'))
from state_publisher import expected_state  # noqa: E402

pytestmark = pytest.mark.graph

COUNT = 50


@pytest.mark.parametrize('n_act', [6, 8])
def test_table_state_and_valve_command_round_trip(processes, tmp_path, n_act):
    out = tmp_path / 'received.jsonl'
    subscriber = processes.start_node_script('state_subscriber', str(COUNT), str(out))
    publisher = processes.start_node_script('state_publisher', str(COUNT), str(n_act))
    _, err = subscriber.communicate(timeout=60)
    assert subscriber.returncode == 0, err
    processes.stop_all()
    assert publisher.returncode == 0, publisher.stderr

    records = [json.loads(line) for line in out.read_text().splitlines()]
    states = [r['msg'] for r in records if r['topic'] == 'table_state']
    commands = [r['msg'] for r in records if r['topic'] == 'valve_command']
    assert [s['step'] for s in states] == list(range(COUNT))
    assert [c['step'] for c in commands] == list(range(COUNT))
    for k, (state, command) in enumerate(zip(states, commands, strict=True)):
        want = expected_state(k, n_act)
        stamp = state['header']['stamp']
        assert stamp['sec'] * 10**9 + stamp['nanosec'] == want.stamp_ns
        assert state['header']['frame_id'] == 'R'
        for field in ('position', 'velocity', 'acceleration', 'pressure', 'spool'):
            np.testing.assert_array_equal(state[field], getattr(want, field), err_msg=field)
        assert command['header']['stamp'] == stamp
        np.testing.assert_array_equal(command['command'],
                                      np.linspace(-10, 10, n_act) * (-1) ** k)
        assert command['saturated'] is (k % 2 == 1)
