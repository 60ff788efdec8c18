"""The glider's onboard goto_list behaviour, as the firmware runs it.

A waypoint list (from a goto file, a plan or the simulator's configuration) with a
current index. The glider steers at the current waypoint from where it *believes*
it is (dead reckoning underwater, the GPS fix at the surface); a waypoint is
achieved when that position is within `list_when_wpt_dist_m` of it. Then the index
advances, wrapping or stopping per `num_legs_to_run`:

    -1  loop forever (after the last waypoint comes the first)
    -2  traverse once: done when the last waypoint of the list is achieved
     N  done after N waypoints achieved

Once done the list is `completed` and steers nothing more (c_wpt stays on the last
waypoint achieved); what the glider does then is the mission's business (gsim: climb
and wait at the surface for a new file).

`initial_wpt`, applied when a list is loaded: an index, -1 one after the last
achieved (of whatever list was flying), -2 the closest to the glider.
Only `list_stop_when` 7 (stop when within `list_when_wpt_dist`) is modelled.

Geometry is planar in a local metre frame (good to well under a percent over the
tens of kilometres of a shelf mission).
"""
from __future__ import annotations

import copy
import math
from dataclasses import dataclass
from typing import NamedTuple


class WaypointListError(ValueError):
    """A goto list this glider model will not fly; str() says why."""


@dataclass(frozen=True)
class WaypointList:
    """What a goto file tells the behaviour. Waypoints are (lat, lon) decimal degrees."""

    waypoints: tuple[tuple[float, float], ...]
    num_legs_to_run: int = -1
    initial_wpt: int = 0
    list_stop_when: int = 7
    list_when_wpt_dist_m: float = 100.0
    source: str = "configuration"

    def __post_init__(self):
        if not self.waypoints:
            raise WaypointListError(f"{self.source}: no waypoints")
        if self.num_legs_to_run == 0 or self.num_legs_to_run < -2:
            raise WaypointListError(
                f"{self.source}: num_legs_to_run {self.num_legs_to_run} (must be -1, -2 or > 0)")
        if self.initial_wpt < -2 or self.initial_wpt >= len(self.waypoints):
            raise WaypointListError(
                f"{self.source}: initial_wpt {self.initial_wpt} (must be -2, -1 or 0..{len(self.waypoints) - 1})")
        if self.list_stop_when != 7:
            raise WaypointListError(
                f"{self.source}: list_stop_when {self.list_stop_when} is not simulated (only 7)")
        if not self.list_when_wpt_dist_m > 0:
            raise WaypointListError(f"{self.source}: list_when_wpt_dist {self.list_when_wpt_dist_m:g} m (must be > 0)")

    @classmethod
    def from_goto_file(cls, goto) -> "WaypointList":
        """From an `engine.slocum.goto.GotoFile`."""
        def arg(name, default):
            value = goto.arg(name, default)
            return default if value is None else value

        return cls(
            waypoints=tuple((w.lat, w.lon) for w in goto.waypoints),
            num_legs_to_run=int(arg("num_legs_to_run", -1)),
            initial_wpt=int(arg("initial_wpt", 0)),
            list_stop_when=int(arg("list_stop_when", 7)),
            list_when_wpt_dist_m=float(arg("list_when_wpt_dist", 100.0)),
            source=getattr(goto, "source", "goto file"),
        )


class Achieved(NamedTuple):
    """A waypoint reached: which, where it is, and whether that completed the list.

    (A named tuple: a glider circling one looped waypoint achieves it every step.)
    """

    index: int
    lat: float
    lon: float
    completed: bool


class GotoList:
    """The behaviour's state. Positions in are (x, y) metres of `frame` (anything with to_xy(lat, lon))."""

    def __init__(self, wlist: WaypointList, frame, x: float, y: float, t_s: float):
        self.frame = frame
        self.wlist = wlist
        self.index = 0
        self.completed = False
        self.legs_done = 0
        self.last_achieved: int | None = None       # index in the list that was flying then
        self.last_achieved_latlon: tuple[float, float] | None = None
        self.last_achieved_s: float | None = None
        self.current_since_s = t_s
        self._xy: list[tuple[float, float]] = []
        self.load(wlist, x, y, t_s)

    def copy(self) -> "GotoList":
        return copy.copy(self)   # _xy is replaced on load, never changed in place

    def load(self, wlist: WaypointList, x: float, y: float, t_s: float) -> None:
        """Fly `wlist` from now; `initial_wpt` is resolved against the glider's position."""
        self._xy = [tuple(float(c) for c in self.frame.to_xy(lat, lon)) for lat, lon in wlist.waypoints]
        n = len(wlist.waypoints)
        if wlist.initial_wpt >= 0:
            index = wlist.initial_wpt
        elif wlist.initial_wpt == -1:
            index = 0 if self.last_achieved is None else (self.last_achieved + 1) % n
        else:
            index = min(range(n), key=lambda i: math.hypot(self._xy[i][0] - x, self._xy[i][1] - y))
        self.wlist = wlist
        self.index = index
        self.completed = False
        self.legs_done = 0
        self.current_since_s = t_s

    @property
    def radius_m(self) -> float:
        return self.wlist.list_when_wpt_dist_m

    @property
    def waypoints_xy(self) -> tuple[tuple[float, float], ...]:
        return tuple(self._xy)

    @property
    def current_latlon(self) -> tuple[float, float]:
        return self.wlist.waypoints[self.index]

    @property
    def current_xy(self) -> tuple[float, float]:
        return self._xy[self.index]

    def distance_m(self, x: float, y: float) -> float:
        wx, wy = self._xy[self.index]
        return math.hypot(wx - x, wy - y)

    def check(self, x: float, y: float, t_s: float) -> Achieved | None:
        """Achieve (at most) the current waypoint if (x, y) is close enough; advance the index."""
        if self.completed or self.distance_m(x, y) > self.wlist.list_when_wpt_dist_m:
            return None
        return self.achieve(t_s)

    def achieve(self, t_s: float) -> Achieved:
        """The current waypoint is reached (the caller has checked the distance): advance or complete."""
        n = len(self.wlist.waypoints)
        achieved = self.index
        self.last_achieved = achieved
        self.last_achieved_latlon = self.wlist.waypoints[achieved]
        self.last_achieved_s = t_s
        self.legs_done += 1
        legs = self.wlist.num_legs_to_run
        if (legs == -2 and achieved == n - 1) or (legs > 0 and self.legs_done >= legs):
            self.completed = True   # c_wpt stays on the last waypoint
        else:
            self.index = (achieved + 1) % n
            self.current_since_s = t_s
        lat, lon = self.wlist.waypoints[achieved]
        return Achieved(achieved, lat, lon, self.completed)
