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

# Not retried: on a busy machine the stand-in waits for a controller that falls behind (it
# never runs more than MAX_LAG_STEPS ahead of its answers), so what is asserted holds at any
# speed; how often it waited is printed.
pytestmark = pytest.mark.graph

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
    line = driver.stdout.readline()
    assert line, driver.communicate()[1][-3000:]  # the driver ended without a summary
    summary = json.loads(line)
    print(f"stand-in driver: waited {summary['waits']} times ({summary['wait_s']} s) for the "
          f"controller to catch up, {summary['stale_periods']} of {STEPS} periods with the "
          f"command nulled, last answer {summary['answer_wait_s']} s after the last period")
    assert summary['commands_finite'], summary
    assert summary['stamps_copied'], summary  # every ValveCommand carried its state's stamp
    # every state answered, once (the driver waits for the last answer, late or not)
    assert (summary['answered'], summary['last_answered_step']) == (STEPS, STEPS - 1), summary
    # it is controlled: the stand-in table responds to the burst in x and stays bounded. The
    # stand-in (ideal flow sources, no oil column) is not the model the law inverts, and the
    # response depends on how late each answer is applied: with the law in-process and the
    # answer to state k applied k - j = 0..5 periods late (the stand-in's MAX_LAG_STEPS), the
    # x peak is 0.14-0.54 x the reference's for a fixed lag, 0.6-5.6 x for random lag
    # patterns, and no axis exceeds 5.8 x; graph runs: 0.45-4.3 x. So the bounds are about
    # response and boundedness, not tracking quality.
    reference = sample(load_signal_set(signal_set_path('standard')).signal(), 1.0 / RATE_HZ,
                       STEPS)
    reference_peak = np.max(np.abs(reference[:, 0, :]), axis=0)
    print(f"x peak {summary['peak'][0] / reference_peak[0]:.2f} x the reference's")
    assert summary['peak'][0] > 0.05 * reference_peak[0], summary
    assert max(summary['peak']) < 10.0 * reference_peak.max(), summary
