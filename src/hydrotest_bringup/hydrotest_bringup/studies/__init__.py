"""Offline studies: the paper's Tables 2 and 3, and the large-motion sweep (no ROS).

- :mod:`~hydrotest_bringup.studies.tables`: the rows with the paper's grades;
- :mod:`~hydrotest_bringup.studies.runner`: simulate and grade rows;
- :mod:`~hydrotest_bringup.studies.report`: table printer and JSON records;
- :mod:`~hydrotest_bringup.studies.sweep`: how Case II's and IV's errors grow with the
  amplitude and rate of large motions.
"""
from hydrotest_bringup.studies.runner import RunResult, run_study, simulate_run
from hydrotest_bringup.studies.tables import TABLE2, TABLE3, TABLES, Run, SignalLevel, Table

__all__ = ['TABLE2', 'TABLE3', 'TABLES', 'Run', 'RunResult', 'SignalLevel', 'Table', 'run_study',
           'simulate_run']
