"""Where the planner tests fly: a fix off Gray's Reef, the planner's frame about it, and points given in its metres."""
from __future__ import annotations

from datetime import datetime, timezone

from engine.geo import LocalFrame
from engine.gplan.model import GliderModel

FIX = (31.4, -80.9)
T0 = datetime(2023, 3, 1, 6, tzinfo=timezone.utc).timestamp()
FRAME = LocalFrame(*FIX)  # the planner works in a frame about the fix too
GLIDER = GliderModel()    # 0.3 m/s, 4 h dives, 12 min at the surface
TAU = GLIDER.surfacing_interval_s


def at_xy(x, y):
    """The (lat, lon) `x` m east and `y` m north of the fix."""
    lat, lon = FRAME.to_latlon(x, y)
    return float(lat), float(lon)


def xy(latlon):
    """A (lat, lon) as (east, north) metres from the fix."""
    x, y = FRAME.to_xy(*latlon)
    return float(x), float(y)
