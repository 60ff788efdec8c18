"""Two panels over one UTC time axis (the flow and offset figures), dates written compactly."""
from __future__ import annotations

import numpy as np
from matplotlib.dates import AutoDateLocator, ConciseDateFormatter


def to_dates(time_s) -> np.ndarray:
    """POSIX seconds as numpy datetimes (UTC, as matplotlib's dates assume)."""
    return (np.asarray(time_s, dtype=float) * 1000.0).astype("datetime64[ms]")


def time_axis(top, bottom, label: str) -> None:
    """Grid both panels; dates under the bottom one only (they share the axis)."""
    for ax in (top, bottom):
        ax.grid(True, color="#e5e5e5", linewidth=0.6)
    top.tick_params(labelbottom=False)
    top.xaxis.get_offset_text().set_visible(False)
    locator = AutoDateLocator()
    bottom.xaxis.set_major_locator(locator)
    bottom.xaxis.set_major_formatter(ConciseDateFormatter(locator))
    bottom.set_xlabel(label)
