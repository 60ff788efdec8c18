"""Which glider the panes show, when the engine flies several."""
from __future__ import annotations

from textual.app import ComposeResult
from textual.binding import Binding
from textual.screen import ModalScreen
from textual.widgets import OptionList
from textual.widgets.option_list import Option


class GliderPicker(ModalScreen[str | None]):
    BINDINGS = [Binding("escape", "cancel", "Cancel")]

    def __init__(self, gliders: list[tuple[str, str]], current: str | None):
        super().__init__()
        self.gliders, self.current = gliders, current

    def compose(self) -> ComposeResult:
        options = OptionList(*(Option(f"{name}  {mode}", id=name) for name, mode in self.gliders), id="picker")
        options.border_title = "Glider"
        yield options

    def on_mount(self) -> None:
        picker = self.query_one(OptionList)
        names = [name for name, _ in self.gliders]
        if self.current in names:
            picker.highlighted = names.index(self.current)
        picker.focus()

    def on_option_list_option_selected(self, event: OptionList.OptionSelected) -> None:
        self.dismiss(event.option.id)

    def action_cancel(self) -> None:
        self.dismiss(None)
