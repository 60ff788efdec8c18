"""Distances, bearings and a local east/north metre frame on a spherical Earth.

Good to well under 0.5 % over the tens of kilometres a glider covers between
surfacings, which is far below the GPS, current and model errors we fight.
Everything is vectorised over numpy arrays; scalars work too.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property
from typing import Sequence

import numpy as np

EARTH_RADIUS_M = 6_371_008.8  # mean radius (IUGG)
M_PER_DEG_LAT = float(np.pi * EARTH_RADIUS_M / 180.0)  # metres in a degree of latitude


def wrap_lon_deg(lon):
    """Longitude (or a longitude difference) in [-180, 180]; values already inside come back unchanged."""
    lon = np.asarray(lon, dtype=float)
    return lon - 360.0 * np.rint(lon / 360.0)     # (np.round to 0 decimals, without its wrapper: per flow sample)


def distance_m(lat1, lon1, lat2, lon2):
    """Great-circle (haversine) distance in metres."""
    p1, p2 = np.radians(lat1), np.radians(lat2)
    dp = p2 - p1
    dl = np.radians(np.asarray(lon2) - np.asarray(lon1))
    a = np.sin(dp / 2) ** 2 + np.cos(p1) * np.cos(p2) * np.sin(dl / 2) ** 2
    return 2 * EARTH_RADIUS_M * np.arcsin(np.sqrt(np.clip(a, 0.0, 1.0)))


def bearing_deg(lat1, lon1, lat2, lon2):
    """Initial true bearing from point 1 to point 2, degrees clockwise from north in [0, 360)."""
    p1, p2 = np.radians(lat1), np.radians(lat2)
    dl = np.radians(np.asarray(lon2) - np.asarray(lon1))
    x = np.sin(dl) * np.cos(p2)
    y = np.cos(p1) * np.sin(p2) - np.sin(p1) * np.cos(p2) * np.cos(dl)
    return np.degrees(np.arctan2(x, y)) % 360.0


def destination(lat, lon, bearing, range_m):
    """The point `range_m` metres from (lat, lon) along true `bearing` (degrees)."""
    p1, l1 = np.radians(lat), np.radians(lon)
    b = np.radians(bearing)
    d = np.asarray(range_m) / EARTH_RADIUS_M
    p2 = np.arcsin(np.sin(p1) * np.cos(d) + np.cos(p1) * np.sin(d) * np.cos(b))
    l2 = l1 + np.arctan2(np.sin(b) * np.sin(d) * np.cos(p1), np.cos(d) - np.sin(p1) * np.sin(p2))
    return np.degrees(p2), (np.degrees(l2) + 540.0) % 360.0 - 180.0


@dataclass(frozen=True)
class LocalFrame:
    """East/north metres about an origin (equirectangular tangent plane).

    Integrate glider motion here, never in raw degrees: a metre east is a
    different number of degrees at every latitude. Longitudes are taken the
    short way round, so a frame near the antimeridian puts 179.9 E and 179.9 W
    a few kilometres apart, not most of the way round the Earth.
    """

    lat0: float
    lon0: float

    m_per_deg_lat = M_PER_DEG_LAT

    @cached_property   # a frame is asked for it at every flow sample: worked out once
    def m_per_deg_lon(self) -> float:
        return M_PER_DEG_LAT * float(np.cos(np.radians(self.lat0)))

    def to_xy(self, lat, lon):
        """(lat, lon) degrees -> (x east, y north) metres."""
        x = wrap_lon_deg(np.asarray(lon) - self.lon0) * self.m_per_deg_lon
        y = (np.asarray(lat) - self.lat0) * M_PER_DEG_LAT
        return x, y

    def east_scale(self, y):
        """Frame metres east per metre really travelled east, at frame northing y (metres).

        The frame's east metres are the origin latitude's: cos(lat0) / cos(lat), 1 on the origin's
        parallel, 0.997 30 km south of 32 N (1.003 north). A glider or a current moving u m/s east
        moves u x this frame metres a second; over a dive that is centimetres, over a 200 km route
        that bends 40 km off the origin's parallel it is 0.3 % of the speed.
        """
        lat = np.radians(self.lat0 + np.asarray(y, dtype=float) / M_PER_DEG_LAT)
        return float(np.cos(np.radians(self.lat0))) / np.cos(lat)

    def to_latlon(self, x, y):
        """(x east, y north) metres -> (lat, lon) degrees, longitude within [-180, 180]."""
        lat = self.lat0 + np.asarray(y) / M_PER_DEG_LAT
        lon = wrap_lon_deg(self.lon0 + np.asarray(x) / self.m_per_deg_lon)
        return lat, lon


def toward_deg(u: float, v: float) -> float:
    """Which way a current flows: the true bearing it sets toward, degrees in [0, 360) (east u, north v)."""
    return math.degrees(math.atan2(u, v)) % 360.0


def along_across(u, v, along_deg: float):
    """(along, across) components of east/north velocities: along toward bearing `along_deg`, across
    toward `along_deg` + 90 (for a coast angle: along-shore and cross-shore, offshore positive)."""
    a = math.radians(along_deg)
    u, v = np.asarray(u, dtype=float), np.asarray(v, dtype=float)
    return u * math.sin(a) + v * math.cos(a), u * math.cos(a) - v * math.sin(a)


# ---------------------------------------------------------------------------- polygons (lat, lon vertices)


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


def point_segment_distance(px, py, ax, ay, bx, by):
    """Distance from the point(s) (px, py) to the segment (ax, ay)-(bx, by), in one metre frame.

    The one point-to-segment distance: px, py may be arrays (numpy out) or floats (a float out, without
    numpy's cost per call in the planner's loops); the segment's ends are numbers.
    """
    dx, dy = bx - ax, by - ay
    length2 = dx * dx + dy * dy
    u = 0.0 if length2 == 0 else ((px - ax) * dx + (py - ay) * dy) / length2
    if isinstance(px, np.ndarray) or isinstance(py, np.ndarray):
        u = np.clip(u, 0.0, 1.0)
        return np.hypot(px - (ax + u * dx), py - (ay + u * dy))
    u = min(1.0, max(0.0, float(u)))
    return math.hypot(float(px) - (ax + u * dx), float(py) - (ay + u * dy))


def distance_to_polyline(xs, ys, points, *, closed: bool):
    """Least distance of each point (xs, ys) to the line through `points` ((x, y) in the same frame), segment by
    segment; `closed` adds the segment from the last point back to the first (a polygon, a looped line)."""
    xs, ys = np.asarray(xs, dtype=float), np.asarray(ys, dtype=float)
    best = np.full(xs.shape, np.inf)
    for (ax, ay), (bx, by) in _segments_of(points, closed):
        best = np.minimum(best, point_segment_distance(xs, ys, ax, ay, bx, by))
    return best


def _segments_of(points, closed: bool) -> list:
    """The line through `points` as segments ((ax, ay), (bx, by)) of floats; `closed` adds the last back to the first
    (a lone point: one segment of no length)."""
    pts = [(float(x), float(y)) for x, y in points]
    return list(zip(pts, pts[1:] + pts[:1])) if closed else list(zip(pts, pts[1:])) or [(pts[0], pts[0])]


def distance_to_edges(xs, ys, poly: np.ndarray) -> np.ndarray:
    """Distance from each point to the nearest edge of a polygon, metres."""
    return distance_to_polyline(xs, ys, poly, closed=True)


def distance_to_edge_m(lat: float, lon: float, polygon) -> float:
    """How far (lat, lon) is from the nearest edge of a polygon of (lat, lon) vertices, metres, in the planner's
    geometry (the frame about the point), inside or out."""
    frame = LocalFrame(float(lat), float(lon))
    x, y = frame.to_xy(np.array([float(v[0]) for v in polygon]), np.array([float(v[1]) for v in polygon]))
    return point_to_edges(0.0, 0.0, np.column_stack([x, y]))


def point_to_edges(x: float, y: float, poly: np.ndarray) -> float:
    """Distance from one point to the nearest edge of a polygon, metres: `distance_to_edges` on point_segment_distance's
    float path (the planner's rule checks ask this of single waypoints thousands of times a plan; through numpy's
    one-element arrays each took 7 x as long: 49 us against 7 on a pentagon)."""
    px, py = float(x), float(y)
    return min(point_segment_distance(px, py, ax, ay, bx, by) for (ax, ay), (bx, by) in _segments_of(poly, True))
