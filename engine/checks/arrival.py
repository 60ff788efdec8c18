"""Did the glider reach the target its plan counted as reached? Its fixes say, not the prediction.

A line-control plan whose first dive is predicted through the active target counts the target
reached: its target index moves on to the next one, and the engine keeps that when the plan is
uploaded. The glider turns where its dead reckoning achieves the turn point, which the planner
placed from the forecast; where the forecast is wrong there (a jet it lacks, a tide it has
wrong), the glider turns somewhere else. On the forecast-error sweep's `jet-across` it turned
580-770 m short of the far end every time, and so never reached it in a week, each plan
heading back for the other end as if it had.

At the next fix the dive is rebuilt from its prediction and the fix (`closest_approach_m`): the
predicted path (the glider's own dead reckoning steering its goto list, through the corrected
forecast), moved by the prediction's miss at the fix spread evenly over the dive (what the
forecast still got wrong, taken as steady). The target was reached when that path passes within
its radius. When it was not, the engine says so in one line ("target 2 not reached: ...; heading
for it again") and the next plan heads for it again (`engine.run.cycle`). Measured against the
true track on `jet-across` (8 checks): within 70 m of the true closest approach in seven, and
once 610 m where the glider truly passed 96 m from the target (a tide turning mid-dive): it then
flew back through the target, a few hours lost, where counting a turn 580 m short as an arrival
lost the far end for two days.
"""
from __future__ import annotations

import numpy as np

from engine.geo import LocalFrame, distance_to_polyline
from engine.gplan.next_fix import NextFix

NOT_REACHED = "target not reached"


def closest_approach_m(prediction: NextFix, start: tuple[float, float, float], end: tuple[float, float, float],
                       target: tuple[float, float]) -> float:
    """How close the dive from `start` to `end` (lat, lon, POSIX s: the fixes) came to `target`, by the fixes.

    `prediction`: the dive as predicted from `start`; its miss at `end` is spread evenly over the dive.
    """
    frame = LocalFrame(start[0], start[1])
    t0, t1 = start[2], end[2]
    times = np.asarray(prediction.times_s, dtype=float)
    times = np.concatenate([[t0], times[(times > t0) & (times < t1)], [t1]])
    x, y = frame.to_xy(np.interp(times, prediction.times_s, prediction.lats),
                       np.interp(times, prediction.times_s, prediction.lons))
    ex, ey = (float(v) for v in frame.to_xy(end[0], end[1]))
    share = (times - t0) / max(t1 - t0, 1.0)
    x, y = x + share * (ex - x[-1]), y + share * (ey - y[-1])
    tx, ty = (float(v) for v in frame.to_xy(*target))
    return float(distance_to_polyline(tx, ty, list(zip(x, y)), closed=False))
