"""Each glider's heartbeat: a small file beside the journal, rewritten after every cycle, that `engine status`,
the watchdog and the alerts read first.

The journal holds the history; this file holds "now" (the last cycle's time, its error,
the outage in progress), rewritten by the engine after every cycle. It lives outside
the journal on purpose: when the journal itself cannot be written (locked by a backup,
a full disk, a read-only file) the pilot must still be told, and status must not call
a glider "ok" that is not. Atomic (temp file + rename) and not fsynced: it is rewritten
in seconds, and a crash loses nothing the journal does not have.
"""
from __future__ import annotations

import json
from pathlib import Path

from engine.files import write_atomically


FOLDER = "heartbeat"
OLD_FOLDER = "health"   # before the heartbeat had its name; still read, so an upgrade keeps its last beat


def heartbeat_path(state_dir: Path | str, glider: str) -> Path:
    return Path(state_dir) / FOLDER / f"{glider}.json"


def write_heartbeat(path: Path, beat: dict) -> bool:
    """Replace the heartbeat file; False (never an exception) when it cannot be written."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        write_atomically(path, json.dumps(beat, sort_keys=True), fsync=False)
        return True
    except OSError:
        return False


def read_heartbeat(path: Path) -> dict | None:
    path = Path(path)
    old = path.parent.parent / OLD_FOLDER / path.name
    try:
        data = json.loads((path if path.exists() or not old.exists() else old).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None
