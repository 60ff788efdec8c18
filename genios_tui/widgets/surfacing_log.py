"""The Surfacing log pane: one row per surfacing, newest first, with what became of its plan."""
from __future__ import annotations

from genios_tui.render.panes import SURFACING_COLUMNS, surfacing_rows
from genios_tui.widgets.table_pane import TablePane


class SurfacingLog(TablePane):
    TITLE = "Surfacing log"
    COLUMNS = SURFACING_COLUMNS
    EMPTY = "no surfacing yet"

    def show(self, glider: dict | None) -> None:
        self.show_rows(surfacing_rows(glider) if glider else [])
