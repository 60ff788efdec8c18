"""Did the glider reach the target its plan counted as reached? Its fixes say, not the prediction.

A line-control plan whose first dive is predicted through the active target counts the target
reached: its target index moves on to the next one, and the engine keeps that when the plan is
uploaded. The glider turns where its dead reckoning achieves the turn point, which the planner
placed from the forecast; where the forecast is wrong there (a jet it lacks, a tide it has
wrong), the glider turns somewhere else. On the forecast-error sweep's `jet-across` it turned
580-770 m from the far end every time, and so never reached it in a week, each plan heading
back for the other end as if it had.

At the next fix the dive is rebuilt as the glider's own navigation sees it (`closest_approach_m`):
it achieved its first waypoint (the turn point) by dead reckoning, which runs on the current
estimate it dived with, so it was truly there plus what that estimate got wrong until then: the
new estimate (the dive's mean current, which the fixes measure) less the old, times the time it
took (the waypoint's distance over the speed its dead reckoning made good toward it). The dive
is the fix before, that point, the fix after; the target was reached when it passes within the
radius. This does not depend on when the glider turned (its speed, a waypoint achieved early),
which moving the prediction by its miss did: that misjudged two turns of 15 (a target passed at
96 m and 377 m taken for 610 m and 708 m). When the target was not reached the engine says so in
one line ("target 2 not reached: ...; heading for it again") and the next plan heads for it
again (`engine.run.cycle`).
"""
from __future__ import annotations

import math

from engine.geo import LocalFrame, distance_to_polyline
from engine.glider.steering import made_good

NOT_REACHED = "target not reached"


def closest_approach_m(start: tuple[float, float, float], end: tuple[float, float, float],
                       turn: tuple[float, float], before: tuple[float, float], after: tuple[float, float],
                       speed_mps: float, surface_s: float, target: tuple[float, float]) -> float:
    """How close the dive from fix `start` to fix `end` (lat, lon, POSIX s) came to `target`, by the glider's own
    navigation: `turn` its first waypoint (lat, lon), `before`/`after` its current estimates (u, v m/s) at the
    two fixes, `speed_mps` its speed through the water, `surface_s` its time at the surface before diving."""
    frame = LocalFrame(start[0], start[1])
    tx, ty = (float(v) for v in frame.to_xy(*turn))
    ex, ey = (float(v) for v in frame.to_xy(end[0], end[1]))
    px, py = (float(v) for v in frame.to_xy(*target))
    underwater = end[2] - start[2] - surface_s
    points = [(0.0, 0.0), (ex, ey)]
    reach = math.hypot(tx, ty)
    if reach > 0 and underwater > 0:
        dx, dy = tx / reach, ty / reach
        along = before[0] * dx + before[1] * dy
        side = before[0] * dy - before[1] * dx
        toward = float(made_good(along, side, speed_mps))      # its dead reckoning toward the point
        if toward > 0 and reach / toward < underwater:
            took = reach / toward
            points.insert(1, (tx + (after[0] - before[0]) * took, ty + (after[1] - before[1]) * took))
    return float(distance_to_polyline(px, py, points, closed=False))
