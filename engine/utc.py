"""UTC times as GENIoS writes them everywhere: ISO 8601 with a `Z`."""
from __future__ import annotations

from datetime import date, datetime, timezone


def utc_iso(t: datetime) -> str:
    return t.astimezone(timezone.utc).isoformat().replace("+00:00", "Z")


def parse_utc(text: str) -> datetime:
    return datetime.fromisoformat(text.replace("Z", "+00:00"))


def aware_utc(t: datetime) -> datetime:
    """`t` in UTC; ValueError when it names no zone (a glider's hours and a shore clock's can differ by many)."""
    if t.tzinfo is None or t.utcoffset() is None:
        raise ValueError(f"time {t.isoformat()} has no time zone (add Z for UTC)")
    try:
        return t.astimezone(timezone.utc)
    except OverflowError:     # 0001-01-01T00:00+01:00 is before the first instant a datetime holds
        raise ValueError(f"time {t.isoformat()} is outside the years 1-9999 in UTC") from None


def given_utc(text: str) -> datetime:
    """A time a pilot typed (ISO 8601 with its zone) as aware UTC; ValueError says in one line what is wrong."""
    s = text.strip()
    try:
        t = parse_utc(s)
    except ValueError:
        raise ValueError(f"{text!r} is not an ISO 8601 time (e.g. 2022-01-15T00:00:00Z)") from None
    try:
        date.fromisoformat(s)
    except ValueError:
        return aware_utc(t)
    raise ValueError(f"{s} is a date: give the time too, e.g. {s}T00:00:00Z")


def from_epoch_s(seconds: float) -> datetime:
    """POSIX seconds (the planner's and the simulator's clock) as an aware UTC datetime."""
    return datetime.fromtimestamp(float(seconds), tz=timezone.utc)
