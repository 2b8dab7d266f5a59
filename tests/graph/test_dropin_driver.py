"""Drop-in: the unchanged controller node controls a driver it has never seen (issue 5).

tests/graph/nodes/standin_driver.py is written only from the message definitions
and the driver contract: it shares no code with the plant or the model.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from hydrotest_setpoints.signal_set import load_signal_set, signal_set_path
from hydrotest_setpoints.signals import sample

# Wall-time tests depend on scheduling on a shared 2-core machine: a run that a noisy
# neighbour delays is retried (twice) instead of failing the suite. Lockstep tests are
# deterministic and are never retried.
pytestmark = [pytest.mark.graph, pytest.mark.flaky(reruns=2, reruns_delay=1)]

RIG_FILE = (Path(__file__).resolve().parents[2] / 'src' / 'hydrotest_model' / 'hydrotest_model'
            / 'rigs' / 'nominal_l8.yaml')
STEPS, RATE_HZ = 2000, 1000.0


def test_controller_controls_a_standin_driver_in_wall_time(processes):
    processes.start('hydrotest', 'run', 'hydrotest_controller', 'controller')
    processes.start('hydrotest', 'run', 'hydrotest_setpoints', 'setpoints', '--ros-args',
                    '-p', f'dt:={1.0 / RATE_HZ}', '-p', 'expected_subscribers:=1',
                    '-p', 'publish_setpoint:=false')
    driver = processes.start_node_script('standin_driver', str(RIG_FILE), str(STEPS),
                                         str(RATE_HZ))
    summary = json.loads(driver.stdout.readline())
    assert summary['commands_finite'], summary
    assert summary['stamps_copied'], summary  # every ValveCommand carried its state's stamp
    assert summary['answered'] >= 0.95 * STEPS, summary  # wall time: a few late answers are allowed
    assert summary['last_answered_step'] >= STEPS - 10, summary
    # it is controlled: the stand-in table responds to the burst in x and stays bounded. The
    # stand-in (ideal flow sources, no oil column) is not the model the law inverts, and wall-
    # time jitter changes the response from run to run (x peaks of 2-4x the reference seen),
    # so the bounds are about boundedness, not tracking quality.
    reference = sample(load_signal_set(signal_set_path('standard')).signal(), 1.0 / RATE_HZ,
                       STEPS)
    reference_peak = np.max(np.abs(reference[:, 0, :]), axis=0)
    assert summary['peak'][0] > 0.3 * reference_peak[0], summary
    assert max(summary['peak']) < 10.0 * reference_peak.max(), summary
