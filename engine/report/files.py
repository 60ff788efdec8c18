"""Report files appear whole: each is written beside its final name and renamed in.

A pilot's browser, Google Earth or the TUI reading the folder while the engine
refreshes it sees the previous report or the new one, never half a file; a render
killed mid-way leaves only a temporary file, removed by the next report.
"""
from __future__ import annotations

import time
from pathlib import Path

from engine.files import replaced_atomically

TMP_MARK = ".genios-tmp-"
LEFTOVER_AGE_S = 600.0   # older than any render: another report writing right now is left alone


def replace_atomically(path: Path):
    """Yields a temporary path beside `path` (marked as the report's); renamed over `path` on success."""
    return replaced_atomically(path, prefix=TMP_MARK)


def remove_leftovers(folder: Path) -> None:
    """Temporary files of a report that was killed while writing."""
    for leftover in Path(folder).glob(TMP_MARK + "*"):
        try:
            if time.time() - leftover.stat().st_mtime > LEFTOVER_AGE_S:
                leftover.unlink()
        except OSError:
            pass
