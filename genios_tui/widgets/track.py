"""The Track pane: the braille plot of genios_tui.render.track, redrawn when its scene or size changes."""
from __future__ import annotations

from rich.text import Text
from textual.widget import Widget

from genios_tui.render.track import TrackScene, render_track
from genios_tui.widgets.styles import LAYER_STYLES


class TrackPane(Widget):
    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.border_title = "Track"
        self.scene: TrackScene | None = None
        self.plot = None

    def show(self, scene: TrackScene | None) -> None:
        if scene != self.scene:
            self.scene = scene
            self.refresh()

    def render(self) -> Text:
        size = self.content_size
        if self.scene is None or size.width <= 0 or size.height <= 0:
            return Text("waiting for the engine", style="dim")
        self.plot = render_track(self.scene, size.width, size.height)
        text = Text(no_wrap=True)
        for i, (line, layers) in enumerate(zip(self.plot.lines, self.plot.layers)):
            if i:
                text.append("\n")
            for char, layer in zip(line, layers):
                text.append(char, LAYER_STYLES.get(layer, ""))
        return text
