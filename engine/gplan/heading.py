"""The flow-cancelling heading (docs/navigation.md section 2): stay on the line to the target.

It is the glider's own steering law (`engine.glider.steering.heading_rad`, one
saturation rule, one rule on the waypoint) with the forecast flow in place of the
glider's estimate, plus what the pilot is told: whether the line can be held, and
why not. Headings are compass headings (radians clockwise from north). In uniform
steady flow this is Zermelo's time-optimal heading; the speed made good along the
line is sqrt(s² − f⊥²) + f∥.
"""
from __future__ import annotations

import math

import numpy as np

from engine.glider.steering import ON_WAYPOINT_M, heading_rad, line_components, made_good, saturated


def speed_made_good_mps(f_along: float, f_cross: float, speed_mps: float) -> float:
    """Ground speed along the line when the heading cancels the cross-flow (NaN if it cannot)."""
    if saturated(f_cross, speed_mps):
        return math.nan
    return float(made_good(f_along, f_cross, speed_mps))


def flow_cancelling_heading(pos_xy, target_xy, flow_uv, speed_mps) -> tuple[float, bool, str]:
    """(heading rad clockwise from north in [0, 2π), feasible, note) to hold the line pos -> target.

    Positions are east/north metres, flow (u, v) m/s. When the cross-flow beats
    the glider the heading saturates (straight across the line, into the cross-
    flow) and `feasible` is False; likewise when even the cancelling heading
    makes no progress along the line (a head current). On the target itself the
    glider faces the current.
    """
    if not speed_mps > 0:
        raise ValueError(f"glider speed must be positive, got {speed_mps!r}")
    fx, fy = float(flow_uv[0]), float(flow_uv[1])
    dx, dy = target_xy[0] - pos_xy[0], target_xy[1] - pos_xy[1]
    heading = heading_rad(dx, dy, speed_mps, (fx, fy))
    if math.hypot(dx, dy) < ON_WAYPOINT_M:
        return heading, True, ""
    _, f_along, f_cross = line_components(pos_xy, target_xy, (fx, fy))
    if saturated(f_cross, speed_mps):
        return heading, False, (
            f"cross-flow {abs(f_cross):.2f} m/s beats the glider ({speed_mps:.2f}): heading saturated")
    if speed_made_good_mps(f_along, f_cross, speed_mps) <= 0:
        return heading, False, (
            f"head current {-f_along:.2f} m/s along the line beats the glider "
            f"({math.sqrt(speed_mps ** 2 - f_cross ** 2):.2f} after cancelling the cross-flow): no heading makes progress")
    return heading, True, ""


def mean_heading_deg(headings_rad) -> float:
    """Circular mean of compass headings, degrees in [0, 360)."""
    return math.degrees(math.atan2(float(np.mean(np.sin(headings_rad))), float(np.mean(np.cos(headings_rad))))) % 360.0
