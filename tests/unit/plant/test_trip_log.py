"""The plant logs every supervisor trip at its action's level, WARN and ERROR in any order.

rclpy fixes a call site's severity at its first call: the plant logged both levels through
one call (`log = warning if WARN else error; log(text)`) and the first WARN after an ERROR
(or the other way round) raised ValueError in the wall timer and ended the plant (exit 1).
Seen in the restart test on a busy machine: an acceleration WARN in the hold after a stop.
"""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import rclpy.logging

from hydrotest_plant.plant_node import PlantNode
from hydrotest_plant.supervisor import Action, Trip


def test_warn_and_stop_trips_are_both_logged_in_any_order():
    logger = rclpy.logging.get_logger('test_plant_trip_log')
    published = []
    plant = SimpleNamespace(get_logger=lambda: logger, supervisor=SimpleNamespace(valves_null=True),
                            _null=np.zeros(8), _u=np.ones(8), _faults=SimpleNamespace(last_text=''),
                            _publish_status=lambda: published.append(True))
    stop = Trip(10, 'command_staleness', 0.3, 0.25, 's', Action.STOP)
    warn = Trip(11, 'acceleration', 60.0, 50.0, 'm/s^2', Action.WARN)
    for trips in ([stop], [warn], [stop, warn], [warn]):
        PlantNode._on_trips(plant, trips)
    assert plant._faults.last_text == str(warn) and len(published) == 4
    assert not plant._u.any()  # valves at null once the supervisor says so
