"""offsets.png: how far each surfacing was from where the plan flown before it said it would be.

The GENIoS paper's next step: the offset between the expected surfacing position and
the actual one. Top: the offset in metres over time, with its median. Bottom: the
offset east and north (actual minus predicted): a steady sign is a current the
forecast is missing (0.1 m/s unforecast for a 4-hour dive is about 1.4 km).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from engine.report.canvas import OFFSETS_PX, new_figure, save_png
from engine.report.data import MissionRecord
from engine.report.time_axes import time_axis, to_dates


def draw_offsets(mission: MissionRecord, path: Path) -> Path:
    fig = new_figure(OFFSETS_PX)
    top = fig.add_axes((0.09, 0.54, 0.86, 0.36))
    bottom = fig.add_axes((0.09, 0.10, 0.86, 0.36), sharex=top)
    offsets = mission.offsets
    fig.suptitle(f"{mission.glider.name}: surfacing position, predicted vs actual", x=0.09, ha="left", fontsize=12)
    if not offsets:
        top.set_xticks([])
        top.set_yticks([])
        bottom.set_visible(False)
        top.text(0.5, 0.5, "no surfacing has a prediction yet: each is measured against the plan\n"
                 "the glider flew before it, and no plan has been delivered and flown to a surfacing",
                 transform=top.transAxes, ha="center", va="center", fontsize=12)
        return save_png(fig, path)

    t = to_dates([o.surfacing.fix_time.timestamp() for o in offsets])
    miss = np.array([o.offset_m for o in offsets])
    median = float(np.median(miss))
    top.plot(t, miss, color="#ff7f0e", marker="o", markersize=5, linewidth=1.2, label="offset")
    top.axhline(median, color="#555555", linestyle="--", linewidth=1, label=f"median {median:.0f} m")
    top.set_ylim(0, max(float(miss.max()) * 1.15, 10.0))
    top.set_ylabel("offset (m)")
    top.legend(loc="best", fontsize=9)
    top.text(0.01, 0.95, f"{len(offsets)} surfacings with a prediction (from the plan flown before each); "
             f"largest {miss.max():.0f} m",
             transform=top.transAxes, fontsize=9, va="top")

    bottom.axhline(0.0, color="#999999", linewidth=0.8)
    bottom.plot(t, [o.east_m for o in offsets], color="#6a3d9a", marker="o", markersize=4, linewidth=1,
                label="east")
    bottom.plot(t, [o.north_m for o in offsets], color="#17becf", marker="s", markersize=4, linewidth=1,
                label="north")
    bottom.set_ylabel("actual - predicted (m)")
    bottom.legend(loc="best", fontsize=9)
    east, north = float(np.mean([o.east_m for o in offsets])), float(np.mean([o.north_m for o in offsets]))
    bottom.text(0.01, 0.95, f"mean east {east:+.0f} m, north {north:+.0f} m: a steady offset is a current the "
                "forecast misses", transform=bottom.transAxes, fontsize=9, va="top")
    time_axis(top, bottom, "fix time (UTC)")
    return save_png(fig, path)
