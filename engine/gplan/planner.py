"""What both tracking planners share: the schedule, the glider's estimate, the plan they return.

Both predict the same schedule from a fix: the glider drifts at the surface for
`surface_time_s`, dives for `surfacing_interval_s`, surfaces and drifts again, and
so on while the next dive would start inside the horizon (24 h / 4 h 12 min gives 6
legs; never more than the rules' max_waypoints). Every leg is predicted as the
glider will fly it, with the one glider model (`engine.gplan.predict` over
`engine.glider`): for the next dive with the current estimate it reported
(`glider_current`, or none), for later dives with what it will have measured, the
flow averaged along the predicted dive before.

Every waypoint is fitted to the configured safety rules (`engine.gplan.rules`), and
the finished list is checked against them once more: anything the safety check would
refuse is a warning that says so.

Line control switches to the next target when the predicted track comes within
`Mission.radius_m` of the active one; `Plan.target_index` is the target active at the
predicted next surfacing (the engine passes it back with the next fix).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from engine.flow.base import FlowStatus
from engine.geo import LocalFrame
from engine.glider.dive import DiveFlight
from engine.glider.integrate import MAX_DT_S, Path
from engine.gplan.heading import mean_heading_deg
from engine.gplan.model import Leg, Plan
from engine.gplan.predict import INTEGRATORS, Predictor
from engine.gplan.rules import RuleFit
from engine.checks.safety import SafetyRules
from engine.slocum.goto import MAX_WAYPOINTS as GOTO_FILE_MAX_WAYPOINTS

# num_legs_to_run for the goto file. A list of far heading waypoints is flown once: a glider
# that hears nothing new for a whole horizon then surfaces and calls, instead of flying back
# to a day-old first waypoint. A station point (or the naive targets) is looped, so the
# goto_list keeps circling it (or shuttling between the targets).
TRAVERSE_ONCE, LOOP = -2, -1
NO_RULES = SafetyRules()


@dataclass
class PlannedDive:
    """One predicted leg: the drift before it, the dive, what it was designed to do."""

    kind: str                      # "heading" | "turn" | "station" | "naive"
    points: tuple                  # the waypoints it adds to the list (heading, turn) or flies (station, naive)
    waypoint: tuple[float, float]  # the waypoint the leg works with (Leg.waypoint)
    target_index: int
    feasible: bool
    note: str
    law_note: str = ""
    drift: Path | None = None
    x: float = 0.0                 # where and when it dives
    y: float = 0.0
    t: float = 0.0
    flight: DiveFlight | None = None
    path: Path | None = None
    first: int = 0                 # index in the planned list of its first waypoint (heading, turn)


class Planner:
    """One planning call's working state (the public functions are pure; this never outlives them).

    Subclasses give `planner` (its word) and `design()`: (dives, file waypoints, num_legs_to_run).
    """

    planner = ""

    def __init__(self, fix, fix_time_s, mission, target_index, glider, flow, horizon_s,
                 glider_current, rules, dt_s, integrator):
        if not 0 < dt_s <= MAX_DT_S:
            raise ValueError(f"dt_s must be in (0, {MAX_DT_S:g}] s, got {dt_s!r}")
        if not horizon_s > 0:
            raise ValueError(f"horizon_s must be positive, got {horizon_s!r}")
        if integrator not in INTEGRATORS:
            raise ValueError(f"integrator must be one of {', '.join(INTEGRATORS)}, not {integrator!r}")
        if not 0 <= target_index < len(mission.targets):
            raise ValueError(f"target_index {target_index} is not one of the mission's "
                             f"{len(mission.targets)} targets")
        self.mission, self.glider = mission, glider
        self.fix = (float(fix[0]), float(fix[1]))
        self.fix_time_s, self.horizon_s, self.dt_s = float(fix_time_s), float(horizon_s), float(dt_s)
        self.index = self.start_index = target_index
        self.frame = LocalFrame(*self.fix)
        self.predict = Predictor(glider, flow, self.frame, dt_s=self.dt_s, integrator=integrator)
        self.has_flow = flow is not None
        self.fit = RuleFit(rules, self.frame, clearance_m=glider.track_uncertainty_m)
        self.targets_xy = [tuple(map(float, self.frame.to_xy(lat, lon))) for lat, lon in mission.targets]
        self.warnings: list[str] = []
        self._stop_reason = ""
        for i, (lat, lon) in enumerate(mission.targets):
            where = self.fit.point_problem(lat, lon)
            if where:
                self.warnings.append(f"target {i + 1} is {where}: the glider can get only as near as the "
                                     "safety rules allow")
        self.first_estimate = self.estimate = self._first_estimate(glider_current)

    def _first_estimate(self, glider_current):
        """The glider's current estimate for its next dive (None: it has none, as before its first dive)."""
        if glider_current is None:
            if self.glider.current_correction:
                self.warnings.append("current correction is on but the glider's current estimate is unknown: "
                                     "assuming it has none for the next dive")
            return None
        u, v = (float(c) if c is not None else math.nan for c in glider_current)
        if not (math.isfinite(u) and math.isfinite(v) and math.hypot(u, v) < 5.0):
            self.warnings.append(f"glider current estimate ({u!r}, {v!r}) m/s is not usable: "
                                 "assuming it has none for the next dive")
            return None
        return (u, v)

    # --- the schedule -----------------------------------------------------------------------

    def leg_count(self) -> int:
        g, most = self.glider, self.fit.max_waypoints
        cycle = g.surfacing_interval_s + g.surface_time_s
        wanted = max(1, math.ceil((self.horizon_s - g.surface_time_s) / cycle))
        if wanted > most:
            why = (f"max_waypoints is {self.fit.rules.max_waypoints}" if most < GOTO_FILE_MAX_WAYPOINTS else
                   f"the goto file holds at most {most} waypoints")
            self.warnings.append(f"the horizon needs {wanted} legs; planned the first {most} ({why})")
        return min(wanted, most)

    def run(self) -> Plan:
        self.index = self._advance_targets(np.zeros(1), np.zeros(1))  # already there at the fix?
        self.start_index = self.index
        dives, file_waypoints, legs_to_run = self.design()
        for problem in self.fit.list_problems(file_waypoints, legs_to_run):
            self.warnings.append(f"{problem}: the safety check will refuse this plan")
        return self._plan(dives, file_waypoints, legs_to_run)

    def _plan(self, dives, file_xy, legs_to_run) -> Plan:
        self.dives = dives   # what the arrival prediction flies on from (engine.gplan.route.predict_arrival)
        legs = []
        for k, d in enumerate(dives):
            self._flow_warnings(k, d.drift, d.path)
            legs.append(Leg(
                start_time_s=d.t, end_time_s=d.t + d.path.duration_s,
                start=self._latlon(d.x, d.y), end=self._latlon(*d.path.end),
                heading_deg=mean_heading_deg(d.flight.headings_rad) if len(d.flight.headings_rad) else 0.0,
                waypoint=self._latlon(*d.waypoint), target_index=d.target_index,
                feasible=d.feasible, note=d.note,
            ))
            if not d.feasible:
                self.warnings.append(f"leg {k + 1}: {d.law_note}")
        first = dives[0]
        self.index = self.start_index
        self.index = self._advance_targets(first.drift.x[1:], first.drift.y[1:])
        self.index = self._advance_targets(first.path.x[1:], first.path.y[1:])
        surfacing = (*self._latlon(*first.path.end), first.t + first.path.duration_s)
        return Plan(planner=self.planner, waypoints=tuple(self._latlon(*w) for w in file_xy),
                    num_legs_to_run=legs_to_run, legs=tuple(legs), predicted_surfacing=surfacing,
                    target_index=self.index, warnings=tuple(dict.fromkeys(self.warnings)),
                    arrival_s=self._arrival(dives))

    def _arrival(self, dives) -> float | None:
        """When the predicted track first comes within the radius of the target active at the fix (None: not
        within the horizon)."""
        tx, ty = self.targets_xy[self.start_index]
        for d in dives:
            for path in (d.drift, d.path):
                inside = np.flatnonzero(np.hypot(path.x - tx, path.y - ty) <= self.mission.radius_m)
                if inside.size:
                    return float(path.t[inside[0]])
        return None

    def _dive(self, x, y, t, points, legs_to_run, index=0, known=None):
        goto = self.predict.goto(points, legs_to_run, x, y, t, index)
        return self.predict.dive(x, y, t, goto, self.estimate, known=known)

    def _dives(self, x, y, t, lists, legs_to_run):
        """`_dive` for each list of points (candidates from one place), integrated together."""
        return self.predict.dives(x, y, t, [self.predict.goto(p, legs_to_run, x, y, t) for p in lists], self.estimate)

    # --- bookkeeping -------------------------------------------------------------------------

    def _advance_targets(self, xs, ys) -> int:
        """Line control: the active target after passing points (xs, ys), switching at each within the radius."""
        index = self.index
        if self.mission.kind != "line_control":
            return index
        start = 0
        while start < len(xs):
            tx, ty = self.targets_xy[index]
            inside = np.flatnonzero(np.hypot(xs[start:] - tx, ys[start:] - ty) <= self.mission.radius_m)
            if inside.size == 0:
                break
            index = self.mission.next_index(index)
            start += int(inside[0]) + 1
        return index

    def _flow_warnings(self, k, drift: Path, dive: Path) -> None:
        worst = max(drift.worst_status, dive.worst_status)
        if worst == FlowStatus.OK:
            return
        steps = drift.steps + dive.steps
        fraction = (drift.not_ok_steps + dive.not_ok_steps) / steps if steps else 0.0
        what = "outside the flow field" if worst == FlowStatus.OUTSIDE else "without flow data"
        self.warnings.append(f"leg {k + 1}: {fraction:.0%} of the predicted track is {what}; "
                             "the flow there was taken as zero")

    def _latlon(self, x, y) -> tuple[float, float]:
        lat, lon = self.frame.to_latlon(x, y)
        return float(lat), float(lon)
