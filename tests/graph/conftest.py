"""Fixtures for tests that start ROS 2 processes.

Every test graph gets its own ROS_DOMAIN_ID so that graphs running in parallel
(or left over) never cross-talk, DDS stays on loopback (the hydrotest_msgs
environment hook, checked here), and every process is stopped with SIGINT so
that Fast DDS releases its shared-memory files.
"""
from __future__ import annotations

import itertools
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

NODES = Path(__file__).parent / 'nodes'
_domain_ids = itertools.count()


def _fresh_domain_id() -> int:
    """A domain id in 1..100 unique within this pytest process (varied by pid across runs)."""
    return 1 + (os.getpid() + next(_domain_ids)) % 100


def _graph_environment() -> dict[str, str]:
    env = dict(os.environ)
    assert env.get('ROS_AUTOMATIC_DISCOVERY_RANGE') == 'LOCALHOST', \
        'tests must run in the hydrotest environment (scripts/env.sh): DDS not on loopback'
    assert Path(env.get('FASTRTPS_DEFAULT_PROFILES_FILE', '')).is_file()
    env['ROS_DOMAIN_ID'] = str(_fresh_domain_id())
    env['PYTHONUNBUFFERED'] = '1'
    return env


@pytest.fixture
def domain_id() -> int:
    """A ROS domain id of this test's own, for rclpy in the test process itself."""
    return _fresh_domain_id()


@pytest.fixture
def ros_env() -> dict[str, str]:
    """The environment for one test graph: own domain id, loopback-only DDS."""
    return _graph_environment()


@pytest.fixture(scope='module')
def module_ros_env() -> dict[str, str]:
    """Like ros_env, for a graph that several tests of a module share."""
    return _graph_environment()


class Processes:
    """Processes of one test; stopped with SIGINT (then SIGKILL as a last resort) at teardown."""

    def __init__(self, env: dict[str, str]) -> None:
        self.env = env
        self._procs: list[subprocess.Popen] = []

    def start(self, *cmd: str | os.PathLike, **kwargs) -> subprocess.Popen:
        """Start a command in the test graph's environment (stdout/stderr captured as text)."""
        streams = {'stdout': subprocess.PIPE, 'stderr': subprocess.PIPE, **kwargs}
        proc = subprocess.Popen([str(c) for c in cmd], env=self.env, text=True,
                                stdin=subprocess.DEVNULL, **streams)
        self._procs.append(proc)
        return proc

    def start_node_script(self, name: str, *args: str) -> subprocess.Popen:
        """Start tests/graph/nodes/<name>.py with this interpreter."""
        return self.start(sys.executable, NODES / f'{name}.py', *args)

    def stop_all(self, timeout_s: float = 10.0) -> None:
        """SIGINT every process still running and wait for it."""
        for proc in self._procs:
            if proc.poll() is None:
                proc.send_signal(signal.SIGINT)
        for proc in self._procs:
            try:
                proc.communicate(timeout=timeout_s)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.communicate()


@pytest.fixture
def processes(ros_env):
    procs = Processes(ros_env)
    yield procs
    procs.stop_all()



@pytest.fixture(scope='module')
def module_processes(module_ros_env):
    """Processes of a graph that several tests of a module share (module_ros_env)."""
    procs = Processes(module_ros_env)
    yield procs
    procs.stop_all()
