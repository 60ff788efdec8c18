"""The simple predictions of the next fix a motion model must beat, and the floor it cannot go below.

On a dive pair (two consecutive trusted fixes 2 to 14 h apart, the glider surfacing about
every 10 h in the real logs; a shorter gap is a reconnect, a longer one a missed surfacing):

- `persistence_of_position`: the glider surfaces where it last did (how far it moved);
- `straight`: from the first fix at its active waypoint (`c_wpt_lat/lon` reported there) at
  the configured speed, for the time between the fixes less the configured surface time,
  stopping at the waypoint;
- `persistence`: the same, plus the depth-averaged current reported at the first fix over
  that time (what a pilot's dead reckoning does);
- `floor`: what a perfect dead reckoning with that same current would still miss: the change
  between the current reported at the first fix and the one reported for the dive itself
  (at the second), times the dive's time. Below it, only a better current than persistence
  helps (a trend, a tide fit, a forecast).

Pure: numbers in, metres out.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from engine.geo import LocalFrame, distance_m

MIN_PAIR_S = 2 * 3600.0
MAX_PAIR_S = 14 * 3600.0


@dataclass(frozen=True)
class PairFix:
    """One end of a dive pair: the fix and what the glider reported there."""

    time_s: float
    lat: float
    lon: float
    current: tuple[float, float] | None = None      # m_water_vx/vy: its estimate over the dive that ended here
    aim: tuple[float, float] | None = None          # c_wpt_lat/lon: the waypoint it was steering for


def is_pair(a: PairFix, b: PairFix) -> bool:
    return MIN_PAIR_S <= b.time_s - a.time_s <= MAX_PAIR_S


def _moving_s(a: PairFix, b: PairFix, surface_s: float) -> float:
    return max(b.time_s - a.time_s - surface_s, 0.0)


def straight_at(a: PairFix, b: PairFix, speed_mps: float, surface_s: float) -> tuple[float, float] | None:
    """Where `straight` puts the second fix (None without a waypoint at the first)."""
    if a.aim is None:
        return None
    frame = LocalFrame(a.lat, a.lon)
    wx, wy = (float(v) for v in frame.to_xy(*a.aim))
    far = math.hypot(wx, wy)
    run = min(speed_mps * _moving_s(a, b, surface_s), far)
    x, y = (wx * run / far, wy * run / far) if far > 0 else (0.0, 0.0)
    lat, lon = frame.to_latlon(x, y)
    return float(lat), float(lon)


def persistence_at(a: PairFix, b: PairFix, speed_mps: float, surface_s: float) -> tuple[float, float] | None:
    """Where `persistence` puts the second fix (None without a waypoint or a current at the first)."""
    at = straight_at(a, b, speed_mps, surface_s)
    if at is None or a.current is None:
        return None
    frame = LocalFrame(a.lat, a.lon)
    x, y = (float(v) for v in frame.to_xy(*at))
    t = _moving_s(a, b, surface_s)
    lat, lon = frame.to_latlon(x + a.current[0] * t, y + a.current[1] * t)
    return float(lat), float(lon)


def misses(a: PairFix, b: PairFix, speed_mps: float, surface_s: float) -> dict:
    """Each baseline's miss of the second fix, metres (None where it cannot be made)."""
    def miss(at):
        return None if at is None else float(distance_m(b.lat, b.lon, *at))

    floor = None
    if a.current is not None and b.current is not None:
        floor = math.hypot(b.current[0] - a.current[0], b.current[1] - a.current[1]) * _moving_s(a, b, surface_s)
    return {"stay": float(distance_m(a.lat, a.lon, b.lat, b.lon)),
            "straight": miss(straight_at(a, b, speed_mps, surface_s)),
            "persistence": miss(persistence_at(a, b, speed_mps, surface_s)), "floor": floor}


def quantile(values, q: float) -> float | None:
    """The q-quantile by linear interpolation between order statistics (None for no values)."""
    v = sorted(values)
    if not v:
        return None
    pos = q * (len(v) - 1)
    lo = math.floor(pos)
    hi = min(lo + 1, len(v) - 1)
    return v[lo] + (v[hi] - v[lo]) * (pos - lo)
