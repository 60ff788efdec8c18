"""Report files appear whole: each is written beside its final name and renamed in.

A pilot's browser, Google Earth or the TUI reading the folder while the engine
refreshes it sees the previous report or the new one, never half a file; a render
killed mid-way leaves only a temporary file, removed by the next report.
"""
from __future__ import annotations

import os
import time
import uuid
from contextlib import contextmanager
from pathlib import Path

TMP_MARK = ".genios-tmp-"
LEFTOVER_AGE_S = 600.0   # older than any render: another report writing right now is left alone


@contextmanager
def replace_atomically(path: Path):
    """Yields a temporary path beside `path`; on success it replaces `path`, on failure it is removed."""
    path = Path(path)
    tmp = path.with_name(f"{TMP_MARK}{os.getpid()}-{uuid.uuid4().hex[:8]}-{path.name}")
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def remove_leftovers(folder: Path) -> None:
    """Temporary files of a report that was killed while writing."""
    for leftover in Path(folder).glob(TMP_MARK + "*"):
        try:
            if time.time() - leftover.stat().st_mtime > LEFTOVER_AGE_S:
                leftover.unlink()
        except OSError:
            pass
