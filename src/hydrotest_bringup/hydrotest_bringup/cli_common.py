"""How every `hydrotest` verb ends: one convention for errors and exit codes.

- Bad input or configuration (a missing bag, an unwritable directory, a value out of
  range, a malformed file: what the project's errors modules raise, all subclasses of
  :data:`INPUT_ERRORS`, and the OSErrors of files) and command-line syntax errors: one
  line ``hydrotest <verb>: <reason>`` on stderr, exit code 2, no traceback. The same
  classes a node reports in one line with exit code 2 (``hydrotest_ros.node_main``).
- A run that was set up but did not complete (:class:`~hydrotest_bringup.errors.GraphError`):
  one line ``hydrotest <verb>: <reason>``, exit code 1.
- Anything else is a bug and keeps its traceback.

No ROS imports (the study verbs use this too).
"""
from __future__ import annotations

import argparse
import sys
from typing import NoReturn

from hydrotest_bringup.errors import GraphError

INPUT_ERRORS = (ValueError, LookupError, OSError)
"""Bad input or configuration: exit code 2 (as ``hydrotest_ros.node_main.CONFIG_ERRORS``)."""

EXIT_INPUT = 2
EXIT_RUN_FAILED = 1


class VerbParser(argparse.ArgumentParser):
    """An ArgumentParser whose syntax errors are one line ``<prog>: <reason>``, exit code 2.

    Sub-parsers made by :meth:`add_subparsers` are of this class too, and their prog is
    ``hydrotest <verb>``.
    """

    def error(self, message: str) -> NoReturn:
        """Print ``<prog>: <message> (see <prog> --help)`` on stderr and exit with code 2."""
        print(f'{self.prog}: {message} (see {self.prog} --help)', file=sys.stderr)
        sys.exit(EXIT_INPUT)


def verb_name(args: argparse.Namespace) -> str:
    """``hydrotest <verb>`` with its sub-verb, e.g. ``hydrotest bag recover``."""
    words = [args.verb, getattr(args, 'bag_verb', None), getattr(args, 'study', None)]
    return ' '.join(['hydrotest', *(w for w in words if w)])


def call_verb(args: argparse.Namespace) -> int:
    """Run the parsed verb (``args.func(args)``); report its errors as the module says."""
    try:
        return int(args.func(args))
    except INPUT_ERRORS as exc:
        return _fail(args, exc, EXIT_INPUT)
    except GraphError as exc:
        return _fail(args, exc, EXIT_RUN_FAILED)


def _fail(args: argparse.Namespace, exc: Exception, code: int) -> int:
    print(f'{verb_name(args)}: {reason(exc)}', file=sys.stderr)
    return code


def reason(exc: Exception) -> str:
    """One line for ``exc``: an OSError as ``<file>: <what>``, anything else its message."""
    if isinstance(exc, OSError) and exc.filename is not None and exc.strerror:
        text = f'{exc.filename}: {exc.strerror}'
    else:
        text = str(exc) or type(exc).__name__
    return ' '.join(text.split())
