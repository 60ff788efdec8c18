"""The Glider status pane: where the glider is, how it is, what the engine thinks of it.

One line widget per row, each redrawn only when its own text changes: when a minute
passes only the age line goes down the wire, not the pane (over a slow SSH link at
3 a.m. that is the difference between a few bytes and a screenful).
"""
from __future__ import annotations

from datetime import datetime

from textual.app import ComposeResult
from textual.containers import Vertical
from textual.widgets import Static

from genios_tui.render.panes import status_rows
from genios_tui.widgets.styles import segments_text

TITLE = "Glider status"
ROWS = 12       # more than the pane shows at 80x24 (10): a taller terminal shows them all


class GliderStatus(Vertical):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.border_title = TITLE
        self.rows: list | None = None

    def compose(self) -> ComposeResult:
        for i in range(ROWS):
            yield Static("waiting for the engine" if i == 0 else "", classes="status-row")

    def show(self, glider: dict | None, now: datetime) -> None:
        rows = status_rows(glider, now) if glider else [[("waiting for the engine", "dim")]]
        if rows == self.rows:       # the same picture is never redrawn
            return
        before = self.rows or []
        self.rows = rows
        for i, line in enumerate(self.query(".status-row").results(Static)):
            new = rows[i] if i < len(rows) else []
            old = before[i] if i < len(before) else None
            if new != old:
                line.update(segments_text(new), layout=False)
