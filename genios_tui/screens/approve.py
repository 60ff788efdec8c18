"""Manual mode's gate: the proposed goto file's diff from the last uploaded one, the file, and `y` to upload."""
from __future__ import annotations

from rich.text import Text
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Vertical, VerticalScroll
from textual.screen import ModalScreen
from textual.widgets import Static

from genios_tui.render.goto_diff import goto_diff


def _diff_text(lines: list[str]) -> Text:
    text = Text(no_wrap=True)
    for i, line in enumerate(lines):
        style = ("green" if line.startswith("+") and not line.startswith("+++") else
                 "red" if line.startswith("-") and not line.startswith("---") else
                 "dim" if line.startswith(("@@", "---", "+++", "(")) else "")
        text.append(("\n" if i else "") + line, style)
    return text


class ApproveScreen(ModalScreen[bool]):
    BINDINGS = [Binding("y", "answer(True)", "Upload it"), Binding("n", "answer(False)", "Not now"),
                Binding("escape", "answer(False)", "Cancel", show=False)]

    def __init__(self, glider: str, plan: dict, previous: dict | None):
        super().__init__()
        self.glider, self.plan, self.previous = glider, plan, previous

    def compose(self) -> ComposeResult:
        plan, previous = self.plan, self.previous
        against = f"plan #{previous['plan_id']} ({previous['state']})" if previous else "nothing before"
        with Vertical(id="approve"):
            yield Static(f"Upload plan #{plan['id']} to {self.glider}? {plan['reason']}", id="question")
            with VerticalScroll(id="files"):
                # What changes first: that is what the pilot approves; the whole file follows.
                yield Static(Text(f"changes from the last uploaded file, {against}:", style="bold"))
                yield Static(_diff_text(goto_diff(previous["goto_text"] if previous else None, plan["goto_text"],
                                                  previous_name=against, proposed_name=f"plan #{plan['id']}")),
                             id="diff")
                yield Static(Text(f"\ngoto_l10.ma, proposed (plan #{plan['id']}):", style="bold"))
                yield Static(Text(plan["goto_text"].rstrip("\n"), no_wrap=True), id="goto")
            yield Static("y: upload it   n or Esc: not now   (arrows/PgUp/PgDn scroll)", id="keys")

    def on_mount(self) -> None:
        self.query_one("#files").focus()

    def action_answer(self, yes: bool) -> None:
        self.dismiss(yes)
