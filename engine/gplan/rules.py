"""Planning inside the safety rules: what the planner writes is what the safety check lets through.

The rules are the configured `engine.checks.safety.SafetyRules`, the ones the check applies
to every goto file before it is uploaded. The planner fits its waypoints to them
rather than to limits of its own:

- waypoint 1 within max_first_waypoint_km of the fix, each next one within
  max_leg_km of the one before (and the last back to the first, for a list that
  loops). The planner aims LIMIT_MARGIN inside each limit when it places a point
  (it works in a flat frame, the check on the sphere, and the file rounds) and
  checks with the check's own distance;
- at most max_waypoints (and never more than a goto file holds);
- every waypoint inside the operating area and outside every exclusion area; no leg
  (the one from the fix to waypoint 1 included) crossing an exclusion area or cutting
  out of the operating area: judged with the check's own geometry
  (`engine.checks.safety.point_in_polygon`, `segment_crosses_polygon`).

Positions are judged as the file will hold them (rounded to 0.0001 minute), so a
waypoint fitted against a boundary is not rounded across it.

The check sees straight legs between waypoints; the glider flies curves between
them (its dive starts where the surface drift left it, the flow sets it), and a
waypoint hugging a boundary leaves the next leg nowhere to go. So the planner also
keeps a clearance: its waypoints and legs that far from every exclusion area and
its waypoints that far inside the operating area (or no closer than the leg's
start already is), and the glider's predicted track that far from exclusion areas
and inside the operating area (`track_problem`). The clearance is CLEARANCE_M, or how
far the glider's fixes have lately landed from the engine's predictions of them
(`GliderModel.track_uncertainty_m`, learned: `engine.glider.vehicle`), whichever is more:
a glider that goes where it is predicted to may pass 300 m from a box, one whose fixes
land 800 m off may not.

A waypoint that breaks a rule is fitted by one deterministic rule (`candidates`):
shorten it along its line from the anchor (GENIoS: the glider's dive position;
naive: the waypoint before), to no less than half that line; failing that, turn the
line away by 15° clockwise, 15° anticlockwise, 30°, ... up to 90°, each shortened the
same way (for waypoint 1, on round to 180°: the glider must always have somewhere
to go, even backed into a corner of its area). The first candidate that fits is
taken, with a note saying what was done and why; when none does, the list stops
there with a warning.
"""
from __future__ import annotations

import math
from typing import Callable, Iterator

import numpy as np

from engine.geo import LocalFrame, distance_m
from engine.checks.safety import SafetyRules, point_in_polygon, segment_crosses_polygon
from engine.slocum.goto import MAX_WAYPOINTS as GOTO_FILE_MAX_WAYPOINTS
from engine.slocum.positions import ddmm_to_deg, format_ddmm

LIMIT_MARGIN_M = 500.0       # aim this far inside a distance limit ...
LIMIT_MARGIN_FRACTION = 0.02  # ... or 2 % of it, whichever is less
ROUNDING_M = 1.0             # what the file's DDMM.MMMM rounding may add to a distance (0.1 m) and then some
CLEARANCE_M = 300.0
TURN_STEP_DEG = 15
WIDEST_TURN_DEG = 90          # ... and 180 for waypoint 1: a glider must always have somewhere to go
MIN_FRACTION = 0.5
BISECTIONS = 12

XY = tuple[float, float]


class RuleFit:
    """The safety rules in the planner's frame (metres about the fix, which is the origin)."""

    def __init__(self, rules: SafetyRules, frame: LocalFrame, clearance_m: float = CLEARANCE_M):
        for name in ("max_first_waypoint_km", "max_leg_km"):
            value = getattr(rules, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not (math.isfinite(value) and value > 0):
                raise ValueError(f"the safety rule {name} is {value!r}, not a positive distance")
        count = rules.max_waypoints
        if isinstance(count, bool) or not isinstance(count, (int, float)) or not (count >= 1 and float(count).is_integer()):
            raise ValueError(f"the safety rule max_waypoints is {count!r}, not a count of at least 1")
        self.rules = rules
        self.frame = frame
        self.clearance_m = max(CLEARANCE_M, float(clearance_m))   # wider when the glider is predicted less well
        self.fix = (float(frame.lat0), float(frame.lon0))
        self.max_waypoints = min(int(count), GOTO_FILE_MAX_WAYPOINTS)
        self.area = rules.operating_area
        self.exclusions = tuple(rules.exclusion_areas)
        self._area_xy = self._polygon_xy(self.area) if self.area is not None else None
        self._exclusions_xy = [self._polygon_xy(p) for p in self.exclusions]

    # --- distances -------------------------------------------------------------------------

    def limit_m(self, first: bool) -> float:
        return 1000.0 * (self.rules.max_first_waypoint_km if first else self.rules.max_leg_km)

    def limit_name(self, first: bool) -> str:
        return "max_first_waypoint_km" if first else "max_leg_km"

    def budget_m(self, first: bool) -> float:
        """How far from the fix (first) or the waypoint before a waypoint is placed."""
        limit = self.limit_m(first)
        return limit - min(LIMIT_MARGIN_M, LIMIT_MARGIN_FRACTION * limit)

    def latlon(self, xy) -> tuple[float, float]:
        lat, lon = self.frame.to_latlon(xy[0], xy[1])
        return float(lat), float(lon)

    def on_file(self, xy) -> tuple[float, float]:
        """(lat, lon) of a waypoint as the goto file will hold it; the fix (the origin) as it is."""
        if xy[0] == 0.0 and xy[1] == 0.0:
            return self.fix
        lat, lon = self.latlon(xy)
        return (ddmm_to_deg(float(format_ddmm(lat)), limit=90.0), ddmm_to_deg(float(format_ddmm(lon)), limit=180.0))

    def distance_m(self, a_xy, b_xy) -> float:
        """As the safety check measures it: great-circle metres between the positions."""
        return float(distance_m(*self.latlon(a_xy), *self.latlon(b_xy)))

    # --- the rules -------------------------------------------------------------------------

    def problem(self, prev_xy, w_xy, *, first: bool) -> str | None:
        """The rule waypoint `w_xy` breaks as the next after `prev_xy` (the fix when `first`), or None."""
        a, b = self.on_file(prev_xy), self.on_file(w_xy)
        d = float(distance_m(*a, *b))
        limit = self.limit_m(first)
        if d > limit - ROUNDING_M:
            what = "the fix" if first else "the waypoint before"
            return f"{d / 1000:.1f} km from {what}: more than {self.limit_name(first)} {limit / 1000:g}"
        return self.area_problem(a, b) or self.clearance_problem(prev_xy, w_xy)

    def clearance_problem(self, prev_xy, w_xy) -> str | None:
        """The planner's own margin (its clearance) from exclusion areas, and inside the operating area."""
        px, py, wx, wy = float(prev_xy[0]), float(prev_xy[1]), float(w_xy[0]), float(w_xy[1])
        for k, poly in enumerate(self._exclusions_xy, start=1):
            start = _point_to_edges(px, py, poly)
            allowed = min(self.clearance_m, start) - ROUNDING_M
            if _point_to_edges(wx, wy, poly) < allowed:
                return f"within {self.clearance_m:.0f} m of exclusion area {k}"
            if _segment_to_edges(px, py, wx, wy, poly) < allowed:
                return f"the leg to it passes within {self.clearance_m:.0f} m of exclusion area {k}"
        if self._area_xy is not None:
            allowed = min(self.clearance_m, _point_to_edges(px, py, self._area_xy)) - ROUNDING_M
            if _point_to_edges(wx, wy, self._area_xy) < allowed:
                return f"within {self.clearance_m:.0f} m of the operating area's edge"
        return None

    def point_problem(self, lat: float, lon: float) -> str | None:
        """A position against the operating and exclusion areas."""
        if self.area is not None and not point_in_polygon(lat, lon, self.area):
            return "outside the operating area"
        for k, zone in enumerate(self.exclusions, start=1):
            if point_in_polygon(lat, lon, zone):
                return f"inside exclusion area {k}"
        return None

    def area_problem(self, a, b) -> str | None:
        """Waypoint b, and the leg a -> b, against the operating and exclusion areas ((lat, lon) ends)."""
        where = self.point_problem(*b)
        if where:
            return where
        if self.area is not None and point_in_polygon(*a, self.area) \
                and segment_crosses_polygon(a, b, self.area, touching=False):
            return "the leg to it leaves the operating area"
        for k, zone in enumerate(self.exclusions, start=1):
            if segment_crosses_polygon(a, b, zone, touching=True):
                return f"the leg to it crosses exclusion area {k}"
        return None

    def list_problems(self, waypoints_xy, num_legs_to_run: int) -> list[str]:
        """Everything in a whole list the safety check would refuse (the planner's own last look)."""
        out = []
        if not 1 <= len(waypoints_xy) <= self.max_waypoints:
            out.append(f"{len(waypoints_xy)} waypoints: max_waypoints is {self.rules.max_waypoints}")
        points = [(0.0, 0.0), *waypoints_xy]
        for i, (a, b) in enumerate(zip(points, points[1:])):
            p = self.problem(a, b, first=(i == 0))
            if p:
                out.append(f"waypoint {i + 1} is {p}")
        if num_legs_to_run == -1 and len(waypoints_xy) > 1:
            p = self.problem(waypoints_xy[-1], waypoints_xy[0], first=False)
            if p:
                out.append(f"looping back, waypoint 1 is {p}")
        return out

    # --- the glider's predicted track --------------------------------------------------------

    def track_problem(self, xs, ys) -> str | None:
        """Does a predicted track come too near an exclusion area, or leave the operating area?"""
        if not self._exclusions_xy and self._area_xy is None:
            return None
        xs, ys = np.asarray(xs, dtype=float), np.asarray(ys, dtype=float)
        for k, poly in enumerate(self._exclusions_xy, start=1):
            d = np.where(_inside(xs, ys, poly), 0.0, _distance_to_edges(xs, ys, poly))
            allowed = min(self.clearance_m, float(d[0]))
            if float(d.min()) < allowed - 1.0:
                return (f"the predicted track comes within {float(d.min()):.0f} m of exclusion area {k} "
                        f"(the planner keeps {self.clearance_m:.0f} m)")
        if self._area_xy is not None:
            inside = _inside(xs, ys, self._area_xy)
            if inside[0] and not inside.all():
                return "the predicted track leaves the operating area"
        return None

    # --- fitting -------------------------------------------------------------------------------

    def candidates(self, anchor_xy, wanted_xy, problem: Callable[[XY], str | None], *,
                   first: bool = False) -> Iterator[tuple[XY, str]]:
        """Waypoints to try instead of `wanted_xy`, in order, each with what was done (see the module)."""
        ax, ay = anchor_xy
        dx, dy = wanted_xy[0] - ax, wanted_xy[1] - ay
        widest = 180 if first else WIDEST_TURN_DEG
        turns = [a for step in range(TURN_STEP_DEG, widest + 1, TURN_STEP_DEG) for a in (step, -step)]
        for turn in (0, *dict.fromkeys(t if t != -180 else 180 for t in turns)):
            c, s = math.cos(math.radians(turn)), math.sin(math.radians(turn))
            ex, ey = dx * c + dy * s, -dx * s + dy * c          # turned clockwise by `turn`
            fraction = self._farthest(anchor_xy, (ex, ey), problem)
            if fraction is None:
                continue
            point = tuple(wanted_xy) if turn == 0 and fraction == 1.0 else (ax + fraction * ex, ay + fraction * ey)
            how = [] if turn == 0 else [f"turned {abs(turn)}° {'clockwise' if turn > 0 else 'anticlockwise'}"]
            if fraction < 1.0:
                how.append(f"pulled back to {fraction * math.hypot(ex, ey) / 1000:.1f} km")
            yield point, " and ".join(how)

    def _farthest(self, anchor, d, problem) -> float | None:
        """The largest fraction in [MIN_FRACTION, 1] of the line anchor + f·d that fits (bisection), or None."""
        if problem((anchor[0] + d[0], anchor[1] + d[1])) is None:
            return 1.0
        if problem((anchor[0] + MIN_FRACTION * d[0], anchor[1] + MIN_FRACTION * d[1])) is not None:
            return None
        lo, hi = MIN_FRACTION, 1.0
        for _ in range(BISECTIONS):
            mid = 0.5 * (lo + hi)
            if problem((anchor[0] + mid * d[0], anchor[1] + mid * d[1])) is None:
                lo = mid
            else:
                hi = mid
        return lo

    def _polygon_xy(self, polygon) -> np.ndarray:
        lats = np.array([float(p[0]) for p in polygon])
        lons = np.array([float(p[1]) for p in polygon])
        x, y = self.frame.to_xy(lats, lons)
        return np.column_stack([x, y])


def _inside(xs, ys, poly: np.ndarray) -> np.ndarray:
    """Points inside a polygon of frame metres (ray casting, vectorised over the points)."""
    inside = np.zeros(xs.shape, dtype=bool)
    for (x1, y1), (x2, y2) in zip(poly, np.roll(poly, -1, axis=0)):
        straddles = (y1 > ys) != (y2 > ys)
        if y1 == y2:
            continue
        crossing = x1 + (ys - y1) * (x2 - x1) / (y2 - y1)
        inside ^= straddles & (crossing > xs)
    return inside


def _distance_to_edges(xs, ys, poly: np.ndarray) -> np.ndarray:
    """Distance from each point to the nearest edge of a polygon, metres."""
    best = np.full(xs.shape, np.inf)
    for (x1, y1), (x2, y2) in zip(poly, np.roll(poly, -1, axis=0)):
        ex, ey = x2 - x1, y2 - y1
        length2 = ex * ex + ey * ey
        u = np.clip(((xs - x1) * ex + (ys - y1) * ey) / length2, 0.0, 1.0) if length2 > 0 else np.zeros(xs.shape)
        best = np.minimum(best, np.hypot(xs - (x1 + u * ex), ys - (y1 + u * ey)))
    return best


def distance_to_edge_m(lat: float, lon: float, polygon) -> float:
    """How far (lat, lon) is from the nearest edge of a polygon of (lat, lon) vertices, metres, in the planner's
    geometry (the frame about the point), inside or out."""
    frame = LocalFrame(float(lat), float(lon))
    x, y = frame.to_xy(np.array([float(v[0]) for v in polygon]), np.array([float(v[1]) for v in polygon]))
    return _point_to_edges(0.0, 0.0, np.column_stack([x, y]))


def _point_to_edges(x: float, y: float, poly: np.ndarray) -> float:
    return float(_distance_to_edges(np.array([x]), np.array([y]), poly)[0])


def _segment_to_edges(x1: float, y1: float, x2: float, y2: float, poly: np.ndarray) -> float:
    """Least distance from the segment (x1, y1)-(x2, y2) to the polygon's edges (0 if it crosses one)."""
    best = math.inf
    for (a, b), (c, d) in zip(poly, np.roll(poly, -1, axis=0)):
        best = min(best, _segments_distance(x1, y1, x2, y2, float(a), float(b), float(c), float(d)))
    return best


def _segments_distance(ax, ay, bx, by, cx, cy, dx, dy) -> float:
    def side(ox, oy, px, py, qx, qy):
        return (px - ox) * (qy - oy) - (py - oy) * (qx - ox)

    if side(ax, ay, bx, by, cx, cy) * side(ax, ay, bx, by, dx, dy) < 0 and \
            side(cx, cy, dx, dy, ax, ay) * side(cx, cy, dx, dy, bx, by) < 0:
        return 0.0

    def to_segment(px, py, ox, oy, qx, qy):
        ex, ey = qx - ox, qy - oy
        length2 = ex * ex + ey * ey
        u = 0.0 if length2 == 0 else min(1.0, max(0.0, ((px - ox) * ex + (py - oy) * ey) / length2))
        return math.hypot(px - (ox + u * ex), py - (oy + u * ey))

    return min(to_segment(ax, ay, cx, cy, dx, dy), to_segment(bx, by, cx, cy, dx, dy),
               to_segment(cx, cy, ax, ay, bx, by), to_segment(dx, dy, ax, ay, bx, by))
