"""The last check before a goto file leaves the building.

The text that will be uploaded is parsed back with the project's own goto parser and
the parsed result is judged, so a writer bug (lat/lon order, rounding, a dropped row)
is caught here rather than at sea. Every problem is one sentence naming the waypoint
(numbered from 1, as the pilot counts rows) and the rule's setting name. The check
never raises: anything it cannot judge is a problem, and a problem means send nothing.

Which waypoint is "first": the one the glider heads for on loading the file, i.e.
`initial_wpt` when it is an index, the closest one for -2, and the first row for -1
or when absent (a freshly loaded list has nothing achieved yet).
Legs include the closing leg from the last waypoint back to the first when the list
loops (num_legs_to_run -1, or more legs than the list has).
Rows beyond num_waypoints (parse warnings) are a problem too: GENIoS never writes them.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from engine.flow.base import MAX_CURRENT_MPS
from engine.geo import distance_m
from engine.slocum.goto import GotoFile, GotoFileError, parse_goto
from engine.slocum.positions import ddmm_to_deg

Polygon = tuple[tuple[float, float], ...]


@dataclass(frozen=True)
class SafetyRules:
    max_first_waypoint_km: float = 30.0  # first waypoint from the last good GPS fix
    max_leg_km: float = 30.0  # each waypoint-to-waypoint leg
    max_waypoints: int = 8
    operating_area: Polygon | None = None  # (lat, lon) vertices; every waypoint must be inside
    exclusion_areas: tuple[Polygon, ...] = ()  # every waypoint, and every leg, must be outside each
    max_fix_age_h: float = 6.0  # a fix older than this is never planned from, nor a plan made from it uploaded
    max_forecast_age_h: float = 48.0  # a forecast issued longer ago than this is never planned on
    max_current_mps: float = MAX_CURRENT_MPS  # the strongest believable current (engine.checks.plausibility)
    max_distance_from_deployment_km: float = 300.0  # a fix farther from the area / targets is implausible


@dataclass(frozen=True)
class SafetyVerdict:
    ok: bool
    problems: tuple[str, ...]  # one pilot-readable sentence each
    goto: GotoFile | None  # the parsed-back file (None if it did not parse)


# ---------------------------------------------------------------------------- geometry


def _distance_km(lat1: float, lon1: float, lat2: float, lon2: float) -> float:
    return float(distance_m(lat1, lon1, lat2, lon2)) / 1000.0


def point_in_polygon(lat: float, lon: float, polygon: Sequence[tuple[float, float]]) -> bool:
    """Is (lat, lon) inside the polygon of (lat, lon) vertices? A point on an edge counts as inside.

    Longitudes are unwrapped about the first vertex, so a polygon across the 180th
    meridian works (one that encloses a pole does not). Fewer than three vertices or a
    non-finite coordinate is never inside.
    """
    vertices = [(float(a), float(b)) for a, b in polygon]
    if len(vertices) < 3 or not all(math.isfinite(v) for p in vertices + [(lat, lon)] for v in p):
        return False
    ref = vertices[0][1]

    def unwrap(x: float) -> float:
        return (x - ref + 180.0) % 360.0 - 180.0 + ref

    x, y = unwrap(lon), lat
    points = [(unwrap(b), a) for a, b in vertices]
    inside = False
    for (x1, y1), (x2, y2) in zip(points, points[1:] + points[:1]):
        if _on_segment(x, y, x1, y1, x2, y2):
            return True
        if (y1 > y) != (y2 > y):  # the edge straddles the horizontal line through the point
            crossing = x1 + (y - y1) * (x2 - x1) / (y2 - y1)
            if crossing > x:
                inside = not inside
    return inside


def segment_crosses_polygon(a: tuple[float, float], b: tuple[float, float],
                            polygon: Sequence[tuple[float, float]], *, touching: bool) -> bool:
    """Does the straight leg a-b, (lat, lon) ends, cross an edge of the polygon?

    Legs are at most tens of kilometres, where a straight line in (lon, lat) is
    within metres of the glider's track. `touching` counts a leg that only touches
    an edge or a vertex (right for an exclusion area, which must not be grazed).
    Longitudes are unwrapped about the leg's start, as in point_in_polygon.
    """
    ref = a[1]

    def xy(p):
        return ((float(p[1]) - ref + 180.0) % 360.0 - 180.0 + ref, float(p[0]))

    p1, p2 = xy(a), xy(b)
    points = [xy(v) for v in polygon]
    return any(_segments_meet(p1, p2, q1, q2, touching=touching) for q1, q2 in zip(points, points[1:] + points[:1]))


def self_crossing(polygon: Sequence[tuple[float, float]]) -> tuple[int, int] | None:
    """Two edges of the polygon of (lat, lon) vertices that cross or touch, or None for a simple polygon.

    Edge k runs from vertex k to vertex k + 1 (the last back to vertex 0); the pair
    returned is (i, j), i < j, the first found. Edges next to each other share their
    vertex and nothing more: one folding back along the other counts. Give the
    vertices without repeats (a closing copy of the first included); longitudes are
    unwrapped about the first vertex, as in point_in_polygon.
    """
    ref = float(polygon[0][1])
    pts = [((float(v[1]) - ref + 180.0) % 360.0 - 180.0 + ref, float(v[0])) for v in polygon]
    n = len(pts)
    ends = [(pts[k], pts[(k + 1) % n]) for k in range(n)]
    box = np.array([(min(a[0], b[0]), max(a[0], b[0]), min(a[1], b[1]), max(a[1], b[1])) for a, b in ends])
    for i, (p1, p2) in enumerate(ends):
        # only the edges whose boxes overlap this one's can meet it (a long coastline stays fast)
        near = np.flatnonzero((box[i + 1:, 0] <= box[i, 1]) & (box[i + 1:, 1] >= box[i, 0])
                              & (box[i + 1:, 2] <= box[i, 3]) & (box[i + 1:, 3] >= box[i, 2])) + i + 1
        for j in near.tolist():
            q1, q2 = ends[j]
            if j == i + 1:           # q1 is p2: does either edge run back along the other?
                if _touches(_side(p1, p2, q2), p1, p2, q2) or _touches(_side(q1, q2, p1), q1, q2, p1):
                    return i, j
            elif i == 0 and j == n - 1:  # q2 is p1
                if _touches(_side(p1, p2, q1), p1, p2, q1) or _touches(_side(q1, q2, p2), q1, q2, p2):
                    return i, j
            elif _segments_meet(p1, p2, q1, q2, touching=True):
                return i, j
    return None


def _segments_meet(p1, p2, q1, q2, *, touching: bool) -> bool:
    """Do the segments p1-p2 and q1-q2 ((x, y) ends) cross, or (`touching`) touch?"""
    d1, d2 = _side(q1, q2, p1), _side(q1, q2, p2)
    d3, d4 = _side(p1, p2, q1), _side(p1, p2, q2)
    if d1 * d2 < 0 and d3 * d4 < 0:
        return True  # a proper crossing
    return touching and (_touches(d1, q1, q2, p1) or _touches(d2, q1, q2, p2)
                         or _touches(d3, p1, p2, q1) or _touches(d4, p1, p2, q2))


def _side(o, p, q) -> float:
    """Which side of o->p the point q is on (the sign of the cross product), 0 when on the line."""
    value = (p[0] - o[0]) * (q[1] - o[1]) - (p[1] - o[1]) * (q[0] - o[0])
    return 0.0 if abs(value) < 1e-15 else value


def _touches(side: float, o, p, q) -> bool:
    return side == 0.0 and min(o[0], p[0]) <= q[0] <= max(o[0], p[0]) and min(o[1], p[1]) <= q[1] <= max(o[1], p[1])


def _on_segment(x, y, x1, y1, x2, y2, eps: float = 1e-12) -> bool:
    cross = (x2 - x1) * (y - y1) - (y2 - y1) * (x - x1)
    if abs(cross) > eps * max(1.0, abs(x2 - x1) + abs(y2 - y1)):
        return False
    return min(x1, x2) - eps <= x <= max(x1, x2) + eps and min(y1, y2) - eps <= y <= max(y1, y2) + eps


# ---------------------------------------------------------------------------- the check


def _where(lat: float, lon: float) -> str:
    return f"({lat:.4f}, {lon:.4f})"


def _is_polygon(polygon) -> bool:
    try:
        vertices = [(float(a), float(b)) for a, b in polygon]
    except (TypeError, ValueError):
        return False
    return len(vertices) >= 3 and all(
        math.isfinite(a) and math.isfinite(b) and abs(a) <= 90 and abs(b) <= 180 for a, b in vertices)


def _rules_problems(rules: SafetyRules) -> list[str]:
    """Rules that cannot be checked against: a NaN limit would let everything through."""
    problems = []
    for name in ("max_first_waypoint_km", "max_leg_km"):
        value = getattr(rules, name)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not (math.isfinite(value) and value > 0):
            problems.append(f"the safety rule {name} is {value!r}, not a positive distance")
    count = rules.max_waypoints
    if isinstance(count, bool) or not isinstance(count, (int, float)) or not (
            count >= 1 and float(count).is_integer()):
        problems.append(f"the safety rule max_waypoints is {count!r}, not a count of at least 1")
    if rules.operating_area is not None and not _is_polygon(rules.operating_area):
        problems.append("the safety rule operating_area is not a polygon of at least three (lat, lon) vertices")
    for k, area in enumerate(rules.exclusion_areas):
        if not _is_polygon(area):
            problems.append(f"the safety rule exclusion_areas[{k}] is not a polygon of at least three "
                            "(lat, lon) vertices")
    return problems


def _first_index(goto: GotoFile, fix: tuple[float, float]) -> int:
    initial = goto.arg("initial_wpt")
    if initial == -2:
        return min(range(len(goto.waypoints)),
                   key=lambda i: _distance_km(*fix, goto.waypoints[i].lat, goto.waypoints[i].lon))
    if initial is not None and 0 <= initial < len(goto.waypoints):
        return int(initial)
    return 0


def _legs(goto: GotoFile) -> list[tuple[int, int]]:
    n = len(goto.waypoints)
    legs = [(i, i + 1) for i in range(n - 1)]
    runs = goto.arg("num_legs_to_run", -1)
    if n > 1 and (runs == -1 or runs >= n):  # the list wraps round to its first waypoint
        legs.append((n - 1, 0))
    return legs


def _swapped(lat: float, lon: float, fix: tuple[float, float], reach_km: float) -> tuple[float, float] | None:
    """(as written, swapped) km from the fix when only the swapped reading is within reach."""
    if abs(lon) > 90.0:
        return None
    written = _distance_km(*fix, lat, lon)
    swapped = _distance_km(*fix, lon, lat)
    return (written, swapped) if swapped <= reach_km < written else None


def _judge(goto: GotoFile, fix: tuple[float, float] | None, rules: SafetyRules) -> list[str]:
    wpts = goto.waypoints
    n = len(wpts)
    unusable = [
        f"waypoint {number} ({w.lat!r}, {w.lon!r}) is not a finite position within ±90 lat, ±180 lon"
        for number, w in enumerate(wpts, start=1)
        if not (math.isfinite(w.lat) and math.isfinite(w.lon) and abs(w.lat) <= 90 and abs(w.lon) <= 180)
    ]
    if unusable:  # distances to such points mean nothing
        return unusable
    problems = [f"{w} (refused: GENIoS never writes such rows)" for w in goto.warnings]
    if not 1 <= n <= rules.max_waypoints:
        problems.append(f"the file has {n} waypoints: waypoint {rules.max_waypoints + 1} and beyond break "
                        f"max_waypoints {rules.max_waypoints}" if n else "the file has no waypoints")

    if fix is not None:
        reach_km = rules.max_first_waypoint_km + max(n - 1, 0) * rules.max_leg_km
        for number, w in enumerate(wpts, start=1):
            swap = _swapped(w.lat, w.lon, fix, reach_km)
            if swap:
                problems.append(
                    f"waypoint {number} {_where(w.lat, w.lon)} looks like latitude and longitude are swapped "
                    f"(lat/lon swap check): it is {swap[0]:.1f} km from the last GPS fix {_where(*fix)}, "
                    f"but read the other way round it would be {swap[1]:.1f} km"
                )
        first = _first_index(goto, fix)
        w = wpts[first]
        km = _distance_km(*fix, w.lat, w.lon)
        if not km <= rules.max_first_waypoint_km:
            problems.append(
                f"waypoint {first + 1} {_where(w.lat, w.lon)}, the first the glider heads for, is {km:.1f} km "
                f"from the last GPS fix {_where(*fix)}: more than max_first_waypoint_km "
                f"{rules.max_first_waypoint_km:g} km"
            )

    for a, b in _legs(goto):
        km = _distance_km(wpts[a].lat, wpts[a].lon, wpts[b].lat, wpts[b].lon)
        if not km <= rules.max_leg_km:
            back = " back" if b < a else ""
            problems.append(f"the leg from waypoint {a + 1}{back} to waypoint {b + 1} is {km:.1f} km: "
                            f"more than max_leg_km {rules.max_leg_km:g} km")

    problems += _leg_area_problems(goto, fix, rules)
    for number, w in enumerate(wpts, start=1):
        if rules.operating_area is not None and not point_in_polygon(w.lat, w.lon, rules.operating_area):
            problems.append(f"waypoint {number} {_where(w.lat, w.lon)} is outside the operating area (operating_area)")
        for k, area in enumerate(rules.exclusion_areas, start=1):
            if point_in_polygon(w.lat, w.lon, area):
                problems.append(f"waypoint {number} {_where(w.lat, w.lon)} is inside exclusion area {k} "
                                f"(exclusion_areas[{k - 1}])")
    return problems


def _leg_area_problems(goto: GotoFile, fix: tuple[float, float] | None, rules: SafetyRules) -> list[str]:
    """Legs between allowed waypoints must not cut across an exclusion area or out of the operating area."""
    wpts = goto.waypoints
    legs = [(f"the leg from waypoint {a + 1}{' back' if b < a else ''} to waypoint {b + 1}",
             (wpts[a].lat, wpts[a].lon), (wpts[b].lat, wpts[b].lon)) for a, b in _legs(goto)]
    if fix is not None and wpts:
        first = _first_index(goto, fix)
        legs.insert(0, (f"the leg from the last GPS fix to waypoint {first + 1}", fix,
                        (wpts[first].lat, wpts[first].lon)))
    problems = []
    for what, a, b in legs:
        area = rules.operating_area
        if area is not None and point_in_polygon(*a, area) and point_in_polygon(*b, area) \
                and segment_crosses_polygon(a, b, area, touching=False):
            problems.append(f"{what} leaves the operating area between its ends (operating_area)")
        for k, zone in enumerate(rules.exclusion_areas, start=1):
            if segment_crosses_polygon(a, b, zone, touching=True):
                problems.append(f"{what} crosses exclusion area {k} (exclusion_areas[{k - 1}])")
    return problems


def _waypoint_row(text: str, line: int) -> int | None:
    """Which waypoint row (from 1) a file line is, if it is inside <start:waypoints>."""
    row, inside = 0, False
    if text.startswith("\ufeff"):
        text = text[1:]
    for n, raw in enumerate(text.split("\n"), start=1):
        code = raw.partition("#")[0].strip().lower()
        if code == "<start:waypoints>":
            inside = True
        elif code == "<end:waypoints>":
            inside = False
        elif inside and code:
            row += 1
        if n == line:
            return row if inside and code and not code.startswith("<") else None
    return None


def _swapped_reading(text: str, line: int) -> tuple[float, float] | None:
    """The (lat, lon) the row on `line` gives when read 'lat lon' instead of 'lon lat', if any."""
    fields = text.split("\n")[line - 1].partition("#")[0].split()
    if len(fields) != 2:
        return None
    try:
        return ddmm_to_deg(float(fields[0]), limit=90.0), ddmm_to_deg(float(fields[1]), limit=180.0)
    except ValueError:
        return None


def _parse_problem(text: str, exc: GotoFileError, fix, rules: SafetyRules) -> str:
    row = _waypoint_row(text, exc.line)
    where = f"waypoint {row} ({exc.source}:{exc.line})" if row else f"{exc.source}:{exc.line}"
    hint = ""
    swapped = _swapped_reading(text, exc.line) if row and exc.message.startswith("latitude") else None
    if swapped and fix is not None:
        reach_km = rules.max_first_waypoint_km + (rules.max_waypoints - 1) * rules.max_leg_km
        if not _distance_km(*fix, *swapped) <= reach_km:
            swapped = None  # a bad latitude, not a swapped one
    if swapped:
        hint = (f"; latitude and longitude look swapped (lat/lon swap check: rows are 'lon lat', "
                f"read the other way round it is {_where(*swapped)})")
    return f"{where}: the file does not parse back: {exc.message}{hint}"


def check_goto_text(text: str, *, last_fix: tuple[float, float], rules: SafetyRules,
                    source: str = "goto_l10.ma") -> SafetyVerdict:
    """Parse `text` back and judge it against `rules`. Never raises; ok only if no problem."""
    goto = None
    try:
        problems = _rules_problems(rules)
        rules_ok = not problems
        fix = None
        try:
            fix = (float(last_fix[0]), float(last_fix[1]))
        except (TypeError, ValueError, IndexError):
            pass
        if fix is None or not (math.isfinite(fix[0]) and math.isfinite(fix[1])
                               and abs(fix[0]) <= 90 and abs(fix[1]) <= 180):
            problems.append(f"the last GPS fix {last_fix!r} is not a valid position: "
                            "the first-waypoint and swap checks cannot be made")
            fix = None
        try:
            goto = parse_goto(text, source=source)
        except GotoFileError as exc:
            problems.append(_parse_problem(text, exc, fix if rules_ok else None, rules))
        if goto is not None and rules_ok:
            problems.extend(_judge(goto, fix, rules))
    except Exception as exc:  # the guard fails closed, whatever it was handed
        problems = [f"the safety check could not judge this file ({type(exc).__name__}: {exc}); nothing is sent"]
        problems[0] = problems[0].replace("\n", " ")
    return SafetyVerdict(ok=not problems, problems=tuple(problems), goto=goto)
