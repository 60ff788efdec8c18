"""The mode badge: AUTONOMOUS, MANUAL or DRY RUN, exactly as the engine last confirmed it.

It is set from the engine's snapshots only, never from a key press: a pilot who pressed
`m` sees the new mode once the engine has it in its journal, not before.
"""
from __future__ import annotations

from textual.widgets import Static

BADGES = {"autonomous": "AUTONOMOUS", "manual": "MANUAL", "dry_run": "DRY RUN"}


class ModeBadge(Static):
    def __init__(self, **kwargs):
        super().__init__(" - ", **kwargs)
        self.mode: str | None = None

    def show(self, mode: str | None) -> None:
        if mode == self.mode:
            return
        for m in BADGES:
            self.set_class(m == mode, f"-{m}")
        self.mode = mode
        self.update(f" {BADGES.get(mode, mode or '-')} ")

    @property
    def label(self) -> str:
        return BADGES.get(self.mode, self.mode or "-")
