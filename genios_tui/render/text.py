"""How the panes write times, ages, positions, distances and currents: one way everywhere."""
from __future__ import annotations

import math
from datetime import datetime

from engine.geo import toward_deg  # noqa: F401 (the panes read it here)
from engine.utc import parse_utc


def age(seconds: float | None) -> str:
    """45 s, 12 min, 3 h 05 min, 2 d 4 h: as precise as a pilot reads it."""
    if seconds is None or not math.isfinite(seconds):
        return "-"
    s = max(0, int(seconds))
    if s < 60:
        return f"{s} s"
    if s < 3600:
        return f"{s // 60} min"
    if s < 86400:
        return f"{s // 3600} h {s % 3600 // 60:02d} min"
    return f"{s // 86400} d {s % 86400 // 3600} h"


def position(lat: float, lon: float) -> str:
    return f"{abs(lat):.5f}{'N' if lat >= 0 else 'S'} {abs(lon):.5f}{'E' if lon >= 0 else 'W'}"


def short_position(lat: float, lon: float) -> str:
    return f"{abs(lat):.4f}{'N' if lat >= 0 else 'S'} {abs(lon):.4f}{'E' if lon >= 0 else 'W'}"


def distance(metres: float | None) -> str:
    if metres is None:
        return "-"
    return f"{metres:.0f} m" if metres < 1000 else f"{metres / 1000:.1f} km"


def speed_mps(u: float, v: float) -> float:
    return math.hypot(u, v)


def current(uv) -> str:
    if not uv:
        return "-"
    u, v = uv
    return f"{speed_mps(u, v):.2f} m/s toward {toward_deg(u, v):03.0f}"


def short_current(uv) -> str:
    if not uv:
        return "-"
    u, v = uv
    return f"{speed_mps(u, v):.2f}>{toward_deg(u, v):03.0f}"


def utc_short(iso: str | None) -> str:
    """03-10 04:12Z: month-day hour:minute, UTC."""
    if not iso:
        return "-"
    return parse_utc(iso).strftime("%m-%d %H:%MZ")


def utc_time(iso: str | None) -> str:
    """04:12Z: hour:minute, UTC (where the date is plain from the age beside it)."""
    if not iso:
        return "-"
    return parse_utc(iso).strftime("%H:%MZ")


def seconds_between(earlier_iso: str | None, later: datetime) -> float | None:
    if not earlier_iso:
        return None
    return (later - parse_utc(earlier_iso)).total_seconds()


def parse_seconds(iso: str) -> float:
    """POSIX seconds of an ISO 8601 UTC time."""
    return parse_utc(iso).timestamp()
