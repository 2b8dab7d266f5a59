"""The `hydrotest` command: a `ros2 run` stand-in and the project's user verbs.

Verbs are thin argparse wrappers over plain functions (ros2cli style).
"""
from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from hydrotest_bringup.errors import ExecutableNotFoundError
from hydrotest_bringup.executables import find_executable
from hydrotest_bringup.study_cli import add_study_parser


def _run(args: argparse.Namespace) -> int:
    """`hydrotest run PKG EXE [args...]`: replace this process by the node, like `ros2 run`."""
    try:
        path = find_executable(args.package, args.executable)
    except ExecutableNotFoundError as exc:
        print(f'hydrotest run: {exc}', file=sys.stderr)
        return 2
    os.execv(path, [str(path), *args.argv])
    return 0  # not reached: execv replaces the process


def _up(args: argparse.Namespace) -> int:
    """`hydrotest up`: one test through the graph, then the grades from the bag."""
    from hydrotest_bringup.graph import GraphConfig, Layout, run_graph
    from hydrotest_bringup.reporting import print_bag_grades

    cfg = GraphConfig(rig=args.rig, case=args.case, signal_set=args.signal_set,
                      signal=args.signal, duration_s=args.duration_s, dt=args.dt,
                      bandwidth_hz=args.bandwidth_hz,
                      time_mode=args.time_mode, wall_rate_hz=args.wall_rate_hz,
                      bag=None if args.no_record else Path(args.bag), overwrite=args.overwrite,
                      layout=Layout(args.layout), timeout_s=args.timeout_s)
    result = run_graph(cfg)
    print(f'{result.steps} steps in {result.wall_s:.2f} s wall: real-time factor '
          f'{result.real_time_factor:.3f} ({cfg.layout.value}, {cfg.time_mode})')
    print('per step [us]: ' + ', '.join(f'{phase} {us:.1f}'
                                        for phase, us in result.us_per_step.items()))
    if result.bag is not None:
        print_bag_grades(result.bag)
    return 0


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

    up = verbs.add_parser('up', help='run one test through the ROS graph and grade the bag',
                          description='Start plant, controller, setpoint node and recorder '
                                      '(as separate processes, or composed in one), run the '
                                      'test signal, stop everything with SIGINT, grade the bag.')
    up.add_argument('--rig', default='nominal_l8', help='nominal_l6, nominal_l8 or a rig file')
    up.add_argument('--case', default='II', choices=['I', 'II', 'III', 'IV'])
    up.add_argument('--signal-set', default='standard', help='standard, large or a file')
    up.add_argument('--signal', default='', help="signal of the set ('': its default)")
    up.add_argument('--duration-s', type=float, default=0.0,
                    help='test length [s] (0: the whole signal plus 0.1 s settling)')
    up.add_argument('--dt', type=float, default=1e-4, help='control period [s]')
    up.add_argument('--bandwidth-hz', type=float, default=20.0,
                    help='closed-loop triple pole [Hz]')
    up.add_argument('--time-mode', default='lockstep', choices=['lockstep', 'wall'])
    up.add_argument('--wall-rate-hz', type=float, default=1000.0)
    up.add_argument('--layout', default='processes', choices=['processes', 'composed'])
    up.add_argument('--bag', default='bags/up', help='bag directory to record to')
    up.add_argument('--overwrite', action='store_true', help='replace an existing bag')
    up.add_argument('--no-record', action='store_true', help='run without the recorder')
    up.add_argument('--timeout-s', type=float, default=600.0)
    up.set_defaults(func=_up)

    add_study_parser(verbs)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point of the `hydrotest` console script."""
    args = build_parser().parse_args(argv)
    return int(args.func(args))


if __name__ == '__main__':
    sys.exit(main())
