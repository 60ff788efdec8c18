"""The glider's steering: the heading that makes good the direction to its waypoint.

Headings are compass headings, radians clockwise from north; x is east, y north,
so a through-water velocity is s·(sin ψ, cos ψ). The law is docs/navigation.md section 2
in compass form, with c the current the glider allows for:

    ψ = ψ_LOS + asin(c⊥ / s)      c⊥: the component of c to the left of the line

so that through-water velocity plus c points along the line. With its current
correction off (or no estimate yet) the glider allows for nothing and points at
the waypoint (c = 0). The planner's flow-cancelling heading is the same law with
the forecast flow for c (`engine.gplan.heading`).

One saturation rule: |c⊥| > s, no heading holds the line, and the glider heads
straight across it into the cross-current (ψ_LOS ± 90°). At |c⊥| = s the law gives
the same ±90°, so the heading never jumps.

One rule on the waypoint (closer than ON_WAYPOINT_M, no direction to make good):
head into the current it allows for, which holds it there best; with nothing to
allow for, north.
"""
from __future__ import annotations

import math

import numpy as np

ON_WAYPOINT_M = 1e-3


def wrap_heading(rad: float) -> float:
    """A heading in [0, 2π) (a tiny negative angle must not come back as 2π)."""
    r = rad % math.tau
    return 0.0 if r >= math.tau else r


def line_components(pos_xy, target_xy, flow_uv) -> tuple[float, float, float]:
    """(line bearing rad, f∥ along the line, f⊥ to its left) of the flow on the line pos -> target."""
    dx, dy = target_xy[0] - pos_xy[0], target_xy[1] - pos_xy[1]
    dist = math.hypot(dx, dy)
    ex, ey = dx / dist, dy / dist
    fx, fy = flow_uv
    return math.atan2(ex, ey), fx * ex + fy * ey, -fx * ey + fy * ex


def saturated(cross_mps: float, speed_mps: float) -> bool:
    """The one saturation rule: a cross-current faster than the glider cannot be cancelled."""
    return abs(cross_mps) > speed_mps


def made_good(f_along, f_cross, speed_mps):
    """sqrt(s² − f⊥²) + f∥, the ground speed along a line when the heading cancels the cross-flow, for arrays
    too (the A* search's edges, the glider's dead reckoning toward a waypoint); where the cross-flow beats the
    glider (`saturated`) it is f∥ alone."""
    return f_along + np.sqrt(np.maximum(speed_mps * speed_mps - f_cross * f_cross, 0.0))


def heading_rad(dx: float, dy: float, speed_mps: float, current: tuple[float, float] | None) -> float:
    """Heading in [0, 2π) to make good the direction (dx, dy) metres east/north, allowing for `current`.

    `current` None: point straight at it (correction off, or no estimate yet).
    `speed_mps` must be positive.
    """
    dist = math.hypot(dx, dy)
    if dist < ON_WAYPOINT_M:
        if current is not None and (current[0] or current[1]):
            return wrap_heading(math.atan2(-current[0], -current[1]))
        return 0.0
    ex, ey = dx / dist, dy / dist
    los = math.atan2(ex, ey)
    if current is None:
        return wrap_heading(los)
    cross = -current[0] * ey + current[1] * ex
    if cross > speed_mps or -cross > speed_mps:
        return wrap_heading(los + math.copysign(math.pi / 2, cross))
    return wrap_heading(los + math.asin(cross / speed_mps))
