"""Headless figures: a matplotlib Figure on the Agg canvas, saved whole or not at all.

No pyplot: a Figure with its own FigureCanvasAgg needs no display, touches no global
backend state (the engine's background renderer and a TUI in the same process never
step on each other) and is freed with the figure. matplotlib is imported here and in
the figure modules only, and those are imported only when a report is written, so
`genios --help` and the engine's cycle never pay for it.
"""
from __future__ import annotations

from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from engine.report.files import replace_atomically

DPI = 100
# Every figure's size in pixels (width, height): the tests check each PNG against these.
TRACK_PX = (1200, 1000)
FLOW_PX = (1200, 800)
OFFSETS_PX = (1200, 800)


def new_figure(size_px: tuple[int, int]) -> Figure:
    fig = Figure(figsize=(size_px[0] / DPI, size_px[1] / DPI), dpi=DPI)
    FigureCanvasAgg(fig)
    return fig


def save_png(fig: Figure, path: Path) -> Path:
    """Write the figure at exactly its pixel size (no tight bounding box: the size is part of the contract)."""
    with replace_atomically(path) as tmp:
        fig.savefig(tmp, format="png", dpi=DPI)
    return path
