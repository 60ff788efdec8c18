"""The Glider status pane: where the glider is, how it is, what the engine thinks of it."""
from __future__ import annotations

from datetime import datetime

from textual.widgets import Static

from genios_tui.render.panes import status_rows
from genios_tui.widgets.styles import rows_text

TITLE = "Glider status"


class GliderStatus(Static):
    def __init__(self, **kwargs):
        super().__init__("waiting for the engine", **kwargs)
        self.border_title = TITLE
        self.rows: list | None = None

    def show(self, glider: dict | None, now: datetime) -> None:
        rows = status_rows(glider, now) if glider else [[("waiting for the engine", "dim")]]
        if rows != self.rows:       # the same picture is never redrawn
            self.rows = rows
            self.update(rows_text(rows))
