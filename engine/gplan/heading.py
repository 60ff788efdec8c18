"""The flow-cancelling heading (NAVIGATION.md section 2): stay on the line to the target.

Headings are compass headings: radians or degrees clockwise from north, so a
through-water velocity is s·(sin ψ, cos ψ) east/north. NAVIGATION.md writes the
law as ψ = ψ_LOS − asin(f⊥/s) with angles counter-clockwise; with compass
headings the same law reads ψ = ψ_LOS + asin(f⊥/s), f⊥ being the flow component
to the left of the line. In uniform steady flow this is Zermelo's time-optimal
heading; the speed made good along the line is sqrt(s² − f⊥²) + f∥.
"""
from __future__ import annotations

import math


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


def speed_made_good_mps(f_along: float, f_cross: float, speed_mps: float) -> float:
    """Ground speed along the line when the heading cancels the cross-flow (NaN if it cannot)."""
    if abs(f_cross) > speed_mps:
        return math.nan
    return math.sqrt(speed_mps * speed_mps - f_cross * f_cross) + f_along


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
    if math.hypot(target_xy[0] - pos_xy[0], target_xy[1] - pos_xy[1]) < 1e-6:
        return wrap_heading(math.atan2(-fx, -fy) if (fx or fy) else 0.0), True, ""
    los, f_along, f_cross = line_components(pos_xy, target_xy, (fx, fy))
    if abs(f_cross) > speed_mps:
        heading = los + math.copysign(math.pi / 2, f_cross)
        return wrap_heading(heading), False, (
            f"cross-flow {abs(f_cross):.2f} m/s beats the glider ({speed_mps:.2f}): heading saturated")
    heading = wrap_heading(los + math.asin(f_cross / speed_mps))
    made_good = speed_made_good_mps(f_along, f_cross, speed_mps)
    if made_good <= 0:
        return heading, False, (
            f"head current {-f_along:.2f} m/s along the line beats the glider "
            f"({math.sqrt(speed_mps ** 2 - f_cross ** 2):.2f} after cancelling the cross-flow): no heading makes progress")
    return heading, True, ""
