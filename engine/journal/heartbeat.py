"""Each glider's live health, in a small file beside the journal: what `engine status` reads first.

The journal holds the history; this file holds "now" (the last cycle's time, its error,
the outage in progress), rewritten by the engine after every cycle. It lives outside
the journal on purpose: when the journal itself cannot be written (locked by a backup,
a full disk, a read-only file) the pilot must still be told, and status must not call
a glider "ok" that is not. Atomic (temp file + rename) and not fsynced: it is rewritten
in seconds, and a crash loses nothing the journal does not have.
"""
from __future__ import annotations

import json
import os
from pathlib import Path


def health_path(state_dir: Path | str, glider: str) -> Path:
    return Path(state_dir) / "health" / f"{glider}.json"


def write_health(path: Path, health: dict) -> bool:
    """Replace the health file; False (never an exception) when it cannot be written."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp.write_text(json.dumps(health, sort_keys=True), encoding="utf-8")
        os.replace(tmp, path)
        return True
    except OSError:
        try:
            tmp.unlink()
        except OSError:
            pass
        return False


def read_health(path: Path) -> dict | None:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None
