"""Resolve installed node executables exactly like `ros2 run` does.

An ament_python package installs its console scripts in ``<prefix>/lib/<pkg>/``;
the prefix comes from the ament index (AMENT_PREFIX_PATH).
"""
from __future__ import annotations

import os
from pathlib import Path

from ament_index_python.packages import PackageNotFoundError, get_package_prefix

from hydrotest_bringup.errors import ExecutableNotFoundError


def package_executables(package: str) -> list[str]:
    """Names of the executables package `package` installs under lib/<package>/."""
    libexec = _libexec_dir(package)
    if not libexec.is_dir():
        return []
    return sorted(p.name for p in libexec.iterdir()
                  if p.is_file() and os.access(p, os.X_OK))


def find_executable(package: str, executable: str) -> Path:
    """Path of ``<prefix>/lib/<package>/<executable>``.

    Raises
    ------
    ExecutableNotFoundError
        If the package is not in the ament index or has no such executable; the
        message lists what the package does provide.
    """
    path = _libexec_dir(package) / executable
    if not (path.is_file() and os.access(path, os.X_OK)):
        available = ', '.join(package_executables(package)) or 'none'
        raise ExecutableNotFoundError(
            f"package '{package}' has no executable '{executable}' "
            f'(available: {available})')
    return path


def _libexec_dir(package: str) -> Path:
    try:
        prefix = get_package_prefix(package)
    except PackageNotFoundError:
        raise ExecutableNotFoundError(
            f"package '{package}' not found in the ament index "
            f"(AMENT_PREFIX_PATH={os.environ.get('AMENT_PREFIX_PATH', '')!r}); "
            'is the workspace built and install/setup.bash sourced?') from None
    return Path(prefix) / 'lib' / package
