"""Architecture rules that the code review alone would not keep (STYLE.md, item 1).

Physics, control, signal and supervisor code imports neither rclpy nor message packages: the
nodes are thin wrappers around it, and the same closed loop runs offline.
"""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[2] / 'src'
PURE_PACKAGES = ['hydrotest_model', 'hydrotest_controller', 'hydrotest_setpoints',
                 'hydrotest_plant']
ROS_MODULES = ('rclpy', 'rosidl', 'builtin_interfaces', 'std_msgs', 'diagnostic_msgs',
               'rosgraph_msgs', 'std_srvs', 'hydrotest_msgs', 'hydrotest_ros')
NODE_SUFFIX = '_node.py'


def _imports(path: Path) -> set[str]:
    names = set()
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
    return names


def _pure_modules() -> list[Path]:
    return [path for package in PURE_PACKAGES
            for path in sorted((SRC / package / package).rglob('*.py'))
            if not path.name.endswith(NODE_SUFFIX)]


def test_pure_packages_exist():
    assert _pure_modules(), 'no pure modules found: layout changed?'


@pytest.mark.parametrize('path', _pure_modules(), ids=lambda p: str(p.relative_to(SRC)))
def test_pure_module_imports_no_ros(path):
    ros = sorted(name for name in _imports(path) if name.split('.')[0] in ROS_MODULES)
    assert not ros, f'{path.relative_to(SRC)} imports ROS modules {ros}: move that into a node'
