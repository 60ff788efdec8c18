"""UTC times as GENIoS writes them everywhere: ISO 8601 with a `Z`."""
from __future__ import annotations

from datetime import datetime, timezone


def utc_iso(t: datetime) -> str:
    return t.astimezone(timezone.utc).isoformat().replace("+00:00", "Z")


def parse_utc(text: str) -> datetime:
    return datetime.fromisoformat(text.replace("Z", "+00:00"))


def from_epoch_s(seconds: float) -> datetime:
    """POSIX seconds (the planner's and the simulator's clock) as an aware UTC datetime."""
    return datetime.fromtimestamp(float(seconds), tz=timezone.utc)
