"""Exceptions of the test-signal library. Messages name the file, the key and the allowed range."""
from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from hydrotest_setpoints.units import Range


class SignalError(ValueError):
    """A signal parameter is invalid (wrong type, inconsistent, or out of range)."""


class ParameterRangeError(SignalError):
    """A signal parameter lies outside its allowed range.

    Carries the parameter's name, its value and range (SI, or the unit of the
    name's suffix) so that the signal-set loader can restate it in the units of
    the file's key.
    """

    def __init__(self, name: str, value: float, allowed: Range, unit: str) -> None:
        self.name = name
        self.value = value
        self.allowed = allowed
        self.unit = unit
        super().__init__(f'{name} = {value:g}{_spaced(unit)} out of range; allowed: '
                         f'{allowed.describe(unit=unit)}')


class SignalSetFileError(SignalError):
    """A signal-set YAML file is malformed: unknown or missing key, wrong type, bad value."""


class PlaybackFileError(SignalError):
    """A time-history CSV file is malformed: unknown column, non-numeric cell, not at rest."""


def _spaced(unit: str) -> str:
    return f' {unit}' if unit else ''
