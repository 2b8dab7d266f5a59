"""TimeBase: simulated time as observed, or the system clock."""
from __future__ import annotations

import time

import pytest

from hydrotest_model.enums import TimeMode
from hydrotest_ros.time_base import TimeBase


def test_simulated_time_is_the_newest_stamp_seen_and_restarts_at_zero():
    clock = TimeBase(TimeMode.LOCKSTEP)
    assert clock.simulated and clock.now_ns() == 0
    clock.observe(300)
    clock.observe(200)       # an older stamp (another topic) does not move it back
    assert clock.now_ns() == 300
    assert (clock.now().sec, clock.now().nanosec) == (0, 300)
    clock.restart()
    assert clock.now_ns() == 0


def test_wall_time_is_the_system_clock_whatever_was_observed():
    clock = TimeBase(TimeMode.WALL)
    clock.observe(5)
    before = time.time_ns()
    now = clock.now_ns()
    assert not clock.simulated and before <= now <= time.time_ns()


def test_an_unknown_time_mode_names_the_allowed_ones():
    with pytest.raises(ValueError, match=r"time_mode: 'sim' is not one of \['lockstep', 'wall'\]"):
        TimeMode.parse('sim')
