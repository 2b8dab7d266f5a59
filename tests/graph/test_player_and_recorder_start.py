"""The player's and the recorder's start-up as a user meets it from a terminal (issue 12)."""
from __future__ import annotations

from pathlib import Path

import pytest

pytestmark = pytest.mark.graph

REFERENCE_BAG = Path(__file__).resolve().parents[2] / 'bags' / 'reference'


def test_the_player_plays_on_when_the_reader_it_waited_for_leaves(processes, tmp_path):
    """wait_for_subscribers starts playback once; a reader that leaves must not stall it."""
    reader = processes.start_node_script('state_subscriber', '50', str(tmp_path / 'got.jsonl'))
    player = processes.start('hydrotest', 'run', 'hydrotest_bringup', 'player', '--ros-args',
                             '-p', f'bag_path:={REFERENCE_BAG}', '-p', 'rate:=1.0',
                             '-p', 'wait_for_subscribers:=1')
    reader.communicate(timeout=120)  # took its 50 messages and left: the player goes on
    assert reader.returncode == 0
    _, err = player.communicate(timeout=120)
    assert 'replayed' in err and player.returncode == 0, err[-2000:]


def test_the_recorder_refuses_an_existing_bag_with_the_ros_syntax_of_the_fix(processes,
                                                                             tmp_path):
    bag = tmp_path / 'bag'
    bag.mkdir()
    recorder = processes.start('hydrotest', 'run', 'hydrotest_bringup', 'recorder',
                               '--ros-args', '-p', f'bag_path:={bag}')
    _, err = recorder.communicate(timeout=120)
    assert recorder.returncode == 2
    assert err.strip().splitlines()[-1].endswith(f'bag {bag} exists (-p overwrite:=true '
                                                 'replaces it)'), err
