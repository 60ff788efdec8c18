"""The dockserver side the simulated glider talks to: one glider's SFMC folder tree.

`<root>/<glider>/{logs,to-glider,from-glider,archive}`. Logs are appended to as
the connection goes on (a real log grows while the call lasts). At the pickup
moment the glider takes every file in `to-glider`, as `dockzr -archive *`
does: each is moved to `archive/YYYYMMDDTHHMMSS_<name>`. The shell glob `*`
skips dot files, so a dot-named file (or folder) is never sent.
"""
from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from engine.dockserver.base import ARCHIVE, FROM_GLIDER, GLIDER_FOLDERS, LOGS, TO_GLIDER
from engine.gsim.dialog_writer import archive_name


@dataclass(frozen=True)
class ReceivedFile:
    """A file the glider took from to-glider: its bytes and its name in archive/."""

    name: str
    data: bytes
    archived_as: str


class DockserverTree:
    """One glider's folders under `root` (created if missing)."""

    def __init__(self, root: Path | str, glider: str):
        self.root = Path(root)
        self.glider = glider
        self.glider_dir = self.root / glider
        for folder in GLIDER_FOLDERS:
            (self.glider_dir / folder).mkdir(parents=True, exist_ok=True)
        self.logs_dir = self.glider_dir / LOGS
        self.to_glider_dir = self.glider_dir / TO_GLIDER
        self.from_glider_dir = self.glider_dir / FROM_GLIDER
        self.archive_dir = self.glider_dir / ARCHIVE

    def append_log(self, name: str, data: bytes) -> None:
        """Add `data` to the end of log `name`, flushed so a reader sees it at once."""
        with open(self.logs_dir / name, "ab") as f:
            f.write(data)

    def queued(self) -> list[str]:
        """What `dockzr -archive *` would send now: plain files, no dot files, by name."""
        try:
            entries = sorted(os.scandir(self.to_glider_dir), key=lambda e: e.name)
        except FileNotFoundError:
            return []
        return [e.name for e in entries if not e.name.startswith(".") and e.is_file()]

    def take_to_glider(self, transfer_s: float) -> list[ReceivedFile]:
        """Send every queued file: read it, move it to archive/ with the transfer-time stamp."""
        received = []
        for name in self.queued():
            src = self.to_glider_dir / name
            try:
                data = src.read_bytes()
            except FileNotFoundError:      # withdrawn between listing and sending
                continue
            archived = archive_name(name, transfer_s)
            os.replace(src, self.archive_dir / archived)
            received.append(ReceivedFile(name, data, archived))
        return received
