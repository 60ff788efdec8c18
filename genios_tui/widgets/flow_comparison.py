"""The Flow comparison pane: depth-averaged currents, fast ones highlighted.

Until the engine compares forecasts with what the glider met (the flow issue), it shows
the glider's own depth-averaged estimates, one per dive, newest first.
"""
from __future__ import annotations

from genios_tui.render.limits import FAST_CURRENT_MPS
from genios_tui.render.panes import FLOW_COLUMNS, flow_rows
from genios_tui.widgets.table_pane import TablePane


SUBTITLE = f"glider's own; > {FAST_CURRENT_MPS:g} m/s flagged"


class FlowComparison(TablePane):
    TITLE = "Flow comparison"
    COLUMNS = FLOW_COLUMNS
    EMPTY = "no current estimate yet"

    def on_mount(self) -> None:     # (Textual runs TablePane's on_mount too: it adds the columns)
        self.border_subtitle = SUBTITLE

    def show(self, glider: dict | None) -> None:
        self.show_rows(flow_rows(glider) if glider else [])
        if self.rows_shown:
            self.border_subtitle = SUBTITLE
