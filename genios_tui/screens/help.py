"""F1: every key, what the symbols of the Track pane mean, and what quitting does (nothing to the engine)."""
from __future__ import annotations

from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import VerticalScroll
from textual.screen import ModalScreen
from textual.widgets import Static

HELP = """\
The engine runs on its own: this screen watches it and asks it.

Keys
  m       switch AUTONOMOUS <-> MANUAL (asks first; y confirms); the badge
          changes when the engine has made the change, not before
  a       manual mode: the proposed goto file and its diff from the last
          one uploaded; y uploads it
  r       ask the engine to poll the dockserver now
  g       pick another glider (when the engine flies several)
  Ctrl+P  the command palette: the same actions by name
  F1      this help          Esc  close a window
  q       quit this screen: the engine keeps flying the glider
  Tab     move between panes; arrows and PgUp/PgDn scroll the tables

Track pane (north up)
  @  the newest fix      o  older fixes       1-8  the plan's waypoints
  T  a target, with its radius drawn around it
  dotted: the predicted track; solid: the glider's track between fixes;
  edges: the operating area. The bar at the bottom is the scale.

Values out of their safe range are in bold red; worth a look in yellow.
When the engine is unreachable the panes are dimmed, show the last state
the engine sent, and the screen reconnects by itself.
Esc, F1 or q close this help.
"""


class HelpScreen(ModalScreen[None]):
    BINDINGS = [Binding("escape,f1,q", "close", "Close")]

    def compose(self) -> ComposeResult:
        with VerticalScroll(id="help"):
            yield Static(HELP, id="help-text")

    def action_close(self) -> None:
        self.dismiss(None)
