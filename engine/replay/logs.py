"""The recorded dialog logs a replay feeds the engine: found, named, checked, in the order they were written.

Each SFMC log is one connection, its file name stamped with the connection's start (UTC):
the moment it reached the dockserver, which is when the replay hands it to the engine.
Anything that is not a dialog log is left out with a warning; logs of several vehicles need
`--glider`; a folder that is not there, an empty choice or `--from` after `--to` is one line.
"""
from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime
from pathlib import Path

from engine.errors import UsageError
from engine.slocum.dialog import connection_start_from_name, glider_from_name


@dataclass(frozen=True)
class Recording:
    path: Path
    vehicle: str
    started: datetime        # the connection's start: when the log reached the dockserver


def find_recordings(folders: list[str | Path], *, glider: str | None = None, start: datetime | None = None,
                    end: datetime | None = None) -> tuple[list[Recording], list[str]]:
    """The logs to replay, oldest first, and warnings (one line each) about what was left out."""
    if start is not None and end is not None and start > end:
        raise UsageError(f"--from {start:%Y-%m-%dT%H:%M:%SZ} is after --to {end:%Y-%m-%dT%H:%M:%SZ}: nothing to replay")
    found, warnings = [], []
    for folder in folders:
        folder = Path(folder)
        if not folder.is_dir():
            raise UsageError(f"--logs {folder}: " + ("not a folder" if folder.exists() else "no such folder"))
        for path in sorted(folder.iterdir()):
            if not path.is_file():
                continue
            when, vehicle = connection_start_from_name(path.name), glider_from_name(path.name)
            if path.suffix.lower() != ".log" or when is None or vehicle is None:
                warnings.append(f"{path}: not an SFMC dialog log (<glider>_<YYYYMMDDTHHMMSS>_...log): left out")
                continue
            found.append(Recording(path, vehicle, when))
    if not found:
        raise UsageError(f"--logs {', '.join(map(str, folders))}: no SFMC dialog logs there")
    vehicles = sorted({r.vehicle for r in found})
    if glider is None and len(vehicles) > 1:
        raise UsageError(f"the logs are of {len(vehicles)} vehicles ({', '.join(vehicles)}): say which with --glider")
    glider = glider or vehicles[0]
    if glider not in vehicles:
        raise UsageError(f"no logs of {glider} in {', '.join(map(str, folders))} (they are of {', '.join(vehicles)})")
    chosen = [r for r in found if r.vehicle == glider and (start is None or r.started >= start)
              and (end is None or r.started <= end)]
    if not chosen:
        raise UsageError(f"no logs of {glider} between --from and --to")
    names = {}
    for r in chosen:
        if r.path.name in names:
            raise UsageError(f"{r.path} and {names[r.path.name]} have the same name: one connection, twice?")
        names[r.path.name] = r.path
    return sorted(chosen, key=lambda r: (r.started, r.path.name)), warnings
