"""The `hydrotest` command: a `ros2 run` stand-in and the project's user verbs.

Verbs are thin argparse wrappers over plain functions (ros2cli style).
"""
from __future__ import annotations

import argparse
import os
import sys

from hydrotest_bringup.errors import ExecutableNotFoundError
from hydrotest_bringup.executables import find_executable


def _run(args: argparse.Namespace) -> int:
    """`hydrotest run PKG EXE [args...]`: replace this process by the node, like `ros2 run`."""
    try:
        path = find_executable(args.package, args.executable)
    except ExecutableNotFoundError as exc:
        print(f'hydrotest run: {exc}', file=sys.stderr)
        return 2
    os.execv(path, [str(path), *args.argv])
    return 0  # not reached: execv replaces the process


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of all verbs."""
    parser = argparse.ArgumentParser(
        prog='hydrotest',
        description='hydrotest: emulated multi-axis servo-hydraulic test facility (ROS 2 Jazzy).')
    verbs = parser.add_subparsers(dest='verb', required=True, metavar='VERB')
    run = verbs.add_parser(
        'run', help='run an installed node executable (like `ros2 run PKG EXE`)',
        description='Run lib/<PKG>/<EXE> from the ament index, like `ros2 run`. '
                    'Arguments after EXE (e.g. --ros-args -p name:=value) go to the node.')
    run.add_argument('package', metavar='PKG')
    run.add_argument('executable', metavar='EXE')
    run.add_argument('argv', nargs=argparse.REMAINDER, metavar='...')
    run.set_defaults(func=_run)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the `hydrotest` console script."""
    args = build_parser().parse_args(argv)
    return int(args.func(args))


if __name__ == '__main__':
    sys.exit(main())
