"""A one-line progress bar on a terminal's stderr, for work that takes more than a moment.

Silent when stderr is not a terminal (a pipe, a log file, systemd's journal: no
carriage returns in logs) and for the first `delay_s` (a quick report prints
nothing but its result). Otherwise one line, rewritten in place:

    genios report: [##########----------]  3/7 offsets.png
"""
from __future__ import annotations

import sys
import time
from typing import TextIO

BAR_WIDTH = 20
DELAY_S = 0.5


class TerminalProgress:
    """A `progress(done, total, what)` callable for write_report; call `close()` when the work ends."""

    def __init__(self, prefix: str, stream: TextIO | None = None, *, delay_s: float = DELAY_S,
                 clock=time.monotonic):
        self.prefix = prefix
        self.stream = stream if stream is not None else sys.stderr
        self.delay_s = delay_s
        self.clock = clock
        self.started = clock()
        self.shown = False
        self._width = 0
        try:
            self.enabled = self.stream.isatty()
        except (AttributeError, ValueError):
            self.enabled = False

    def __call__(self, done: int, total: int, what: str) -> None:
        if not self.enabled or self.clock() - self.started < self.delay_s:
            return
        filled = BAR_WIDTH * done // max(total, 1)
        line = f"{self.prefix}: [{'#' * filled}{'-' * (BAR_WIDTH - filled)}] {done:>2}/{total} {what}"
        self._write("\r" + line.ljust(self._width))
        self._width = len(line)
        self.shown = True

    def close(self) -> None:
        """Clear the bar's line, so what is printed next starts on a clean line."""
        if self.shown:
            self._write("\r" + " " * self._width + "\r")
            self.shown = False

    def _write(self, text: str) -> None:
        try:
            self.stream.write(text)
            self.stream.flush()
        except (OSError, ValueError):
            self.enabled = False
