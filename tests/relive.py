"""Real dialog logs, relived: the same bytes with their clock moved to now.

The real unit_1033 logs are from January 2025, and the engine never plans from a fix
hours old (max_fix_age_h). Engine tests that need a surfacing "just now" shift every
`Curr Time:` line (weekday recomputed) and the file name's connection stamp by one
offset; positions, sensors and everything else stay byte for byte as the glider sent them.
"""
from __future__ import annotations

import re
from datetime import datetime, timedelta, timezone

_DAYS = ("Mon", "Tue", "Wed", "Thu", "Fri", "Sat", "Sun")
_MONTHS = ("Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep", "Oct", "Nov", "Dec")
_CURR_TIME = re.compile(rb"(Curr Time: )[A-Z][a-z]{2} ([A-Z][a-z]{2}) +(\d{1,2}) (\d\d):(\d\d):(\d\d) (\d{4})")
_STAMP = re.compile(r"_(\d{8}T\d{6})_")

# The moment of the real logs that is placed at "now": just after the second (later) log,
# so both real surfacings are in the past and within the engine's plan age.
REAL_LOGS_NOW = datetime(2025, 1, 26, 12, 5, 0, tzinfo=timezone.utc)


def shift_to_now(now: datetime | None = None) -> timedelta:
    now = now or datetime.now(timezone.utc)
    return timedelta(seconds=round((now - REAL_LOGS_NOW).total_seconds()))


def relive_bytes(data: bytes, shift: timedelta) -> bytes:
    def moved(m: re.Match) -> bytes:
        t = datetime(int(m[7]), _MONTHS.index(m[2].decode()) + 1, int(m[3]), int(m[4]), int(m[5]), int(m[6]),
                     tzinfo=timezone.utc) + shift
        return m[1] + f"{_DAYS[t.weekday()]} {_MONTHS[t.month - 1]} {t.day:2d} {t:%H:%M:%S %Y}".encode()

    return _CURR_TIME.sub(moved, data)


def relive_name(name: str, shift: timedelta) -> str:
    def moved(m: re.Match) -> str:
        t = datetime.strptime(m[1], "%Y%m%dT%H%M%S").replace(tzinfo=timezone.utc) + shift
        return f"_{t:%Y%m%dT%H%M%S}_"

    return _STAMP.sub(moved, name, count=1)
