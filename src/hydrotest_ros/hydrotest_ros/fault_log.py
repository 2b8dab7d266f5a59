"""FaultLog: one log line per kind of fault and second, however fast the faults come.

At 10 kHz a bad input repeats every 100 us; rclpy's throttling is per call site, so one
reporting function would swallow every kind but the first. This keeps the first line of
each kind at once and then at most one per `period_s`, counting what it left out.
"""
from __future__ import annotations

import time
from collections.abc import Callable


class FaultLog:
    """Rate-limited fault lines per kind (e.g. 'state', 'chunk', 'command')."""

    def __init__(self, log: Callable[[str], None], period_s: float = 1.0) -> None:
        self._log = log
        self._period_s = period_s
        self._last: dict[str, float] = {}
        self._suppressed: dict[str, int] = {}
        self.last_text = ''

    def report(self, kind: str, text: str) -> None:
        """Remember `text` as the last fault; log it unless `kind` was logged < period ago."""
        self.last_text = text
        now = time.monotonic()
        if now - self._last.get(kind, -float('inf')) < self._period_s:
            self._suppressed[kind] = self._suppressed.get(kind, 0) + 1
            return
        suppressed = self._suppressed.pop(kind, 0)
        self._last[kind] = now
        self._log(text + (f' ({suppressed} more of this kind since the last report)'
                          if suppressed else ''))
