"""The engine link's state in the top bar: connected (and the engine's clock) or disconnected."""
from __future__ import annotations

from textual.widgets import Static


class LinkState(Static):
    def __init__(self, **kwargs):
        super().__init__("connecting to the engine", **kwargs)
        self.shown = ""

    def show(self, text: str, *, down: bool) -> None:
        self.set_class(down, "-down")
        if text != self.shown:
            self.shown = text
            self.update(text, layout=False)    # its width is the bar's rest: no relayout
