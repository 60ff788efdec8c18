"""Path tracking planners: the waypoints for the next day, and where the glider will surface.

Both planners predict the same schedule from a fix: the glider drifts at the
surface for `surface_time_s`, dives for `surfacing_interval_s`, surfaces and
drifts again, and so on while the next dive would start inside the horizon
(24 h / 4 h 12 min gives 6 legs; never more than the rules' max_waypoints).
Every leg is predicted as the glider will fly it, with the one glider model
(`engine.gplan.predict` over `engine.glider`): for the next dive with the current
estimate it reported (`glider_current`, or none), for later dives with what it
will have measured, the flow averaged along the predicted dive before.

Every waypoint is fitted to the configured safety rules (`engine.gplan.rules`):
the first within max_first_waypoint_km of the fix, each next within max_leg_km of
the one before, inside the operating area, out of exclusion areas, and no leg
crossing one; the glider's predicted track keeps clear of exclusion areas too. A
waypoint that breaks a rule is pulled back along its line, then turned away; when
nothing fits the list stops there, with a warning.

`plan_genios` gives each leg one waypoint that makes the glider fly the flow-
cancelling heading toward the active target (NAVIGATION.md section 2), the
heading found with the flow averaged along the leg's own predicted path
(iterated until the heading the glider is predicted to fly is the one the flow
it meets calls for: in uniform flow that is Zermelo's heading, in a tide the
heading that ends the leg on the line to the target). The waypoint lies along
that heading beyond the predicted dive's DR midpoint (with current correction on:
on the line the glider will make good by its own estimate), 1.5 x the dive's
dead-reckoned distance + 1 km from the dive position, so that the glider does not
achieve it before surfacing, unless a limit pulls it in: then it may, and heads
for the next waypoint (or, at the end of the list, surfaces), and the prediction
follows it there. A waypoint that would be no further than twice the waypoint
radius from the glider as it dives sets no heading: the list stops there.

Legs after the first assume GENIoS uploads the next plan at each surfacing (it
does), the rest of this list from the waypoint designed for that dive (or from
wherever the glider has got to along it). A glider that gets no new file keeps
steering for waypoint 1 until it achieves it, then for waypoint 2, and so on:
roughly the plan, lagging. The legs are designed in order, each flown with the
list known so far; when a waypoint is achieved mid-dive the whole horizon is then
flown again with the finished list, so the prediction, the next surfacing above
all, is of the list the glider will really fly.

Virtual mooring, once a leg would reach the target (its predicted track passes
within the radius, or overshoots it): the leg becomes station keeping. Flying a
fixed heading for hours would carry the glider through and past the target, so
instead its single waypoint sits at the target or at an offset from it, and the
glider's goto_list circles it (the list loops). For the next dive, the offset is
chosen by predicting each candidate (the target, and rings of offsets around it)
as the glider will fly it and keeping the one whose track stays closest to the
target on average: the offset absorbs what the tide will do to the glider and
what its own lagging current estimate will get wrong. Later station-keeping legs
are predicted with the target itself, and the file ends at the first of them
(a list that starts on station is that one waypoint, looped, so a glider that
hears nothing new keeps circling the station; see TRAVERSE_ONCE and LOOP).

Line control, once a leg would reach the active target: the target itself becomes
that leg's waypoint, followed by a heading waypoint toward the next target, so
the glider turns at the end of the line mid-dive instead of flying on past it.

`plan_naive` is the pilot without flow information: the targets themselves as
waypoints (active target first), and where a target is beyond the limits,
intermediate waypoints along the straight line to it, as the goto_list will fly
them. It loops the list when the targets all fit and the way back to the first
does too; otherwise the glider flies it once.

Line control switches to the next target when the predicted track comes within
`Mission.radius_m` of the active one; `Plan.target_index` is the target active
at the predicted next surfacing (the engine passes it back with the next fix).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from engine.flow.base import FlowField, FlowStatus
from engine.geo import LocalFrame
from engine.glider.dive import DiveFlight
from engine.glider.goto_list import GotoList
from engine.glider.integrate import MAX_DT_S, Path
from engine.gplan.heading import flow_cancelling_heading, mean_heading_deg
from engine.gplan.model import GliderModel, Leg, Mission, Plan
from engine.gplan.predict import INTEGRATORS, Predictor
from engine.gplan.rules import RuleFit
from engine.safety import SafetyRules
from engine.slocum.goto import MAX_WAYPOINTS as GOTO_FILE_MAX_WAYPOINTS

WAYPOINT_FACTOR = 1.5
WAYPOINT_MARGIN_M = 1000.0
HEADING_TOL_M = 10.0      # stop iterating once the heading moves the leg's end by less than this
MAX_HEADING_ITERATIONS = 6
# Station-keeping aim points tried for the next dive: the target, and rings of offsets around it.
STATION_RINGS_M = (300.0, 700.0, 1500.0, 3000.0)
STATION_DIRECTIONS = 8
# num_legs_to_run for the goto file. A list of far heading waypoints is flown once: a glider
# that hears nothing new for a whole horizon then surfaces and calls, instead of flying back
# to a day-old first waypoint. A station point (or the naive targets) is looped, so the
# goto_list keeps circling it (or shuttling between the targets).
TRAVERSE_ONCE, LOOP = -2, -1
NO_RULES = SafetyRules()


def plan_genios(fix: tuple[float, float], fix_time_s: float, mission: Mission, target_index: int,
                glider: GliderModel, flow: FlowField, horizon_s: float = 24 * 3600,
                glider_current: tuple[float, float] | None = None, *, rules: SafetyRules = NO_RULES,
                dt_s: float = MAX_DT_S, integrator: str = "sweeps") -> Plan:
    """Flow-cancelling waypoints for the next `horizon_s` from a fix, within `rules`, and the predicted surfacing.

    `glider_current` is the glider's own depth-averaged current estimate (m_water_vx/vy),
    used only to model how it aims off when `glider.current_correction` is on.
    `integrator` "stepwise" runs the plain one-step-at-a-time RK4 (same answer, slower).
    """
    return _Planner("genios", fix, fix_time_s, mission, target_index, glider, flow, horizon_s,
                    glider_current, rules, dt_s, integrator).run()


def plan_naive(fix: tuple[float, float], fix_time_s: float, mission: Mission, target_index: int,
               glider: GliderModel, horizon_s: float = 24 * 3600, *, flow: FlowField | None = None,
               glider_current: tuple[float, float] | None = None, rules: SafetyRules = NO_RULES,
               dt_s: float = MAX_DT_S, integrator: str = "sweeps") -> Plan:
    """Aim straight at the target, no flow knowledge, within `rules`: the baseline.

    The waypoints never depend on the flow. The prediction uses still water
    (what that pilot expects) unless `flow` is given, e.g. to see what the naive
    waypoints would really do.
    """
    return _Planner("naive", fix, fix_time_s, mission, target_index, glider, flow, horizon_s,
                    glider_current, rules, dt_s, integrator).run()


def _angle_diff(a: float, b: float) -> float:
    return (a - b + math.pi) % math.tau - math.pi


@dataclass
class _Dive:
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


class _Planner:
    """One planning call's working state (the public functions are pure; this never outlives them)."""

    def __init__(self, controller, fix, fix_time_s, mission, target_index, glider, flow, horizon_s,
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
        self.controller, self.mission, self.glider = controller, mission, glider
        self.fix = (float(fix[0]), float(fix[1]))
        self.fix_time_s, self.horizon_s, self.dt_s = float(fix_time_s), float(horizon_s), float(dt_s)
        self.index = self.start_index = target_index
        self.frame = LocalFrame(*self.fix)
        self.predict = Predictor(glider, flow, self.frame, dt_s=self.dt_s, integrator=integrator)
        self.has_flow = flow is not None
        self.fit = RuleFit(rules, self.frame)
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
        if self.controller == "naive":
            dives, file_waypoints, legs_to_run = self._design_naive()
        else:
            dives, file_waypoints, legs_to_run = self._design_genios()
        for problem in self.fit.list_problems(file_waypoints, legs_to_run):
            self.warnings.append(f"{problem}: the safety check will refuse this plan")
        return self._plan(dives, file_waypoints, legs_to_run)

    def _plan(self, dives, file_xy, legs_to_run) -> Plan:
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
        return Plan(controller=self.controller, waypoints=tuple(self._latlon(*w) for w in file_xy),
                    num_legs_to_run=legs_to_run, legs=tuple(legs), predicted_surfacing=surfacing,
                    target_index=self.index, warnings=tuple(dict.fromkeys(self.warnings)))

    def _dive(self, x, y, t, points, legs_to_run, index=0):
        goto = self.predict.goto(points, legs_to_run, x, y, t, index)
        return self.predict.dive(x, y, t, goto, self.estimate)

    # --- GENIoS: design, then the prediction of the finished list ----------------------------

    def _design_genios(self):
        g = self.glider
        x, y, t = 0.0, 0.0, self.fix_time_s
        planned: list[tuple[float, float]] = []    # the list, as designed so far
        dives: list[_Dive] = []
        station_from = None
        count = self.leg_count()
        for k in range(count):
            drift = self.predict.drift(x, y, t, g.surface_time_s)
            x, y = drift.end
            t += g.surface_time_s
            self.index = self._advance_targets(drift.x[1:], drift.y[1:])
            if station_from is not None:
                d = self._station_leg(k, x, y, t, planned, choose_offset=False, in_file=False)
            else:
                d = self._genios_leg(k, x, y, t, planned)
                if d is not None and self._arrives(d.path):
                    if self.mission.kind == "virtual_mooring":
                        station = self._station_leg(k, x, y, t, planned, choose_offset=(k == 0), in_file=True)
                        if station is not None:
                            d, station_from = station, k
                    else:
                        d = self._turn_leg(k, x, y, t, planned) or d
                if d is None:
                    if k == 0:
                        d = self._unfitted_leg(x, y, t)
                    else:
                        self.warnings.append(f"planned {k} of {count} legs: {self._stop_reason}")
                        break
            d.drift, d.x, d.y, d.t = drift, x, y, t
            if d.kind in ("heading", "turn") or (d.kind == "station" and station_from == k):
                d.first = len(planned)
                planned.extend(d.points)
            dives.append(d)
            self.index = self._advance_targets(d.path.x[1:], d.path.y[1:])
            x, y = d.path.end
            t += d.path.duration_s
            self.estimate = d.path.mean_flow()  # what the glider will measure over this dive
        if station_from == 0:
            file_xy, legs_to_run = [dives[0].waypoint], LOOP
        else:
            last = len(planned) if station_from is None else dives[station_from].first + 1
            # A turn adds a waypoint; what falls beyond max_waypoints is the far end of the forecast.
            file_xy, legs_to_run = planned[:min(last, self.fit.max_waypoints)], TRAVERSE_ONCE
        if any(d.flight.achieved for d in dives if d.kind in ("heading", "turn")):
            dives = self._fly_again(dives, planned, file_xy, legs_to_run)
        return dives, file_xy, legs_to_run

    def _fly_again(self, dives, planned, file_xy, legs_to_run):
        """The horizon once more with the finished list: a waypoint achieved mid-dive leads to the next one."""
        g = self.glider
        x, y, t = 0.0, 0.0, self.fix_time_s
        self.estimate = self.first_estimate
        carried: GotoList | None = None
        out = []
        for k, d in enumerate(dives):
            drift = self.predict.drift(x, y, t, g.surface_time_s)
            x, y = drift.end
            t += g.surface_time_s
            if d.kind == "station":
                flight, path = self._dive(x, y, t, [d.waypoint], LOOP)
                carried = None
            else:
                points, legs = (file_xy, legs_to_run) if k == 0 else (planned, TRAVERSE_ONCE)
                index = d.first
                if carried is not None:
                    if carried.completed and carried.index >= index:
                        self.warnings.append(f"the glider would fly the whole list by leg {k}: "
                                             f"the prediction ends there")
                        break
                    index = max(index, carried.index)
                flight, path = self._dive(x, y, t, points, legs, index)
                carried = flight.goto
            out.append(_Dive(kind=d.kind, points=d.points, waypoint=d.waypoint, target_index=d.target_index,
                             feasible=d.feasible, note=d.note, law_note=d.law_note, drift=drift, x=x, y=y, t=t,
                             flight=flight, path=path, first=d.first))
            x, y = path.end
            t += path.duration_s
            self.estimate = path.mean_flow()
        problem = self.fit.track_problem(out[0].path.x, out[0].path.y)
        if problem:
            self.warnings.append(f"leg 1, flying the whole list: {problem}")
        return out

    def _genios_leg(self, k, x, y, t, planned):
        g = self.glider
        target = self.targets_xy[self.index]
        first = not planned
        previous = planned[-1] if planned else (0.0, 0.0)   # the fix is the frame's origin
        # first guess of the leg's mean flow: the flow here over the leg's hours
        times = t + np.linspace(0.0, g.surfacing_interval_s, 9)
        u, v, _ = self.predict.flow.sample(np.full(9, x), np.full(9, y), times)
        command = flow_cancelling_heading((x, y), target, (float(np.mean(u)), float(np.mean(v))), g.speed_mps)[0]
        for _ in range(MAX_HEADING_ITERATIONS):
            waypoint, note, pulled = self._heading_waypoint(k, x, y, command, previous, first)
            if waypoint is None:
                return None
            flight, path = self._dive(x, y, t, [waypoint], TRAVERSE_ONCE)
            # the heading the flow met along this very path calls for, against what was flown
            wanted, feasible, law_note = flow_cancelling_heading((x, y), target, path.mean_flow(), g.speed_mps)
            error = _angle_diff(wanted, math.atan2(path.water_x, path.water_y))
            if abs(error) * g.speed_mps * g.surfacing_interval_s < HEADING_TOL_M:
                break
            command += error
        if pulled:
            if flight.achieved:
                pulled += f": the glider achieves it mid-dive and heads on for waypoint {k + 2}"
            if first:
                self.warnings.append(pulled)
        notes = [n for n in (law_note, note, pulled) if n]
        problem = self.fit.problem(previous, waypoint, first=first) or self.fit.track_problem(path.x, path.y)
        if problem:
            fitted = self._fitted(k, x, y, t, waypoint, previous, first, problem, (x, y))
            if fitted is None:
                return None
            waypoint, flight, path, fit_note = fitted
            notes.append(fit_note)
            _, feasible, law_note = flow_cancelling_heading((x, y), target, path.mean_flow(), g.speed_mps)
        if math.hypot(target[0] - x, target[1] - y) <= self.mission.radius_m:
            notes.insert(0, f"within {self.mission.radius_m:g} m of the target: station keeping")
        return _Dive("heading", (waypoint,), waypoint, self.index, feasible, "; ".join(notes), law_note,
                     flight=flight, path=path)

    def _fitted(self, k, x, y, t, wanted, previous, first, problem, anchor, *, then=()):
        """The first rule-fitting candidate for `wanted` whose predicted track is clear, flown; None if none."""
        def problem_of(w):
            return self.fit.problem(previous, w, first=first)

        for candidate, how in self.fit.candidates(anchor, wanted, problem_of, first=first and not then):
            flight, path = self._dive(x, y, t, [*then, candidate], TRAVERSE_ONCE)
            if self.fit.track_problem(path.x, path.y) is None:
                what = f"waypoint {k + 1}" if not then else "the onward waypoint"
                return candidate, flight, path, f"{what} {how or 'moved'} ({problem})"
        self._stop_reason = f"no waypoint {k + 1} fits the safety rules ({problem})"
        return None

    def _unfitted_leg(self, x, y, t):
        """Nothing fits as waypoint 1: plan toward the target anyway and say so (the safety check will refuse it)."""
        self.warnings.append(self._stop_reason)
        g = self.glider
        target = self.targets_xy[self.index]
        psi = flow_cancelling_heading((x, y), target, (0.0, 0.0), g.speed_mps)[0]
        reach = WAYPOINT_FACTOR * g.speed_mps * g.surfacing_interval_s + WAYPOINT_MARGIN_M
        waypoint = (x + reach * math.sin(psi), y + reach * math.cos(psi))
        flight, path = self._dive(x, y, t, [waypoint], TRAVERSE_ONCE)
        return _Dive("heading", (waypoint,), waypoint, self.index, True, self._stop_reason, flight=flight, path=path)

    def _heading_waypoint(self, k, x, y, psi, previous, first):
        """The waypoint that makes the glider fly heading `psi` from (x, y), and a note if a limit moved it.

        Its dead reckoning moves at v = s·(sin psi, cos psi) + its estimate. With current
        correction it makes good the direction to the waypoint, so the waypoint goes on
        that line (or, when its estimate beats it head-on, square to psi: saturated, its
        correction heads psi into the current); without, it points at the waypoint from
        its DR position, so the waypoint goes along psi beyond the dive's DR midpoint
        (the heading then swings symmetrically about psi, and the iteration in
        `_genios_leg` absorbs the rest). It is pulled in along that line to stay within
        the distance limit of `previous` (the fix, for waypoint 1), and the third value
        then says so. None when no waypoint within the limit is further than twice the
        waypoint radius from (x, y).
        """
        g, tau = self.glider, self.glider.surfacing_interval_s
        hx, hy = math.sin(psi), math.cos(psi)
        cx, cy = self.estimate if self.estimate is not None else (0.0, 0.0)
        vx, vy = g.speed_mps * hx + cx, g.speed_mps * hy + cy
        dr_speed = math.hypot(vx, vy)
        notes = []
        dx, dy = hx, hy
        if g.current_correction and self.estimate is not None:
            if g.speed_mps + cx * hx + cy * hy > 1e-3:
                dx, dy = vx / dr_speed, vy / dr_speed
            else:
                # its estimate beats it head-on: its correction flies psi only saturated, toward a
                # waypoint square to psi (the side nearer the target)
                tx, ty = self.targets_xy[self.index]
                side = 1.0 if hy * (tx - x) - hx * (ty - y) >= 0 else -1.0
                dx, dy = side * hy, -side * hx
            flown = flow_cancelling_heading((0.0, 0.0), (dx, dy), self.estimate, g.speed_mps)[0]
            if abs(_angle_diff(flown, psi)) > math.radians(1.0):
                notes.append(f"the glider's own current correction will not fly {math.degrees(psi):.0f} deg "
                             f"(it will fly {math.degrees(flown):.0f})")
        mid_x, mid_y = x + 0.5 * vx * tau, y + 0.5 * vy * tau
        beyond_m = (WAYPOINT_FACTOR - 0.5) * dr_speed * tau + WAYPOINT_MARGIN_M
        # the farthest point mid + b·d within the budget of the previous waypoint: |a + b·d| = budget
        budget = self.fit.budget_m(first)
        ax, ay = mid_x - previous[0], mid_y - previous[1]
        ad = ax * dx + ay * dy
        disc = ad * ad - (ax * ax + ay * ay) + budget ** 2
        limit_m = -ad + math.sqrt(disc) if disc >= 0 else -math.inf
        if limit_m < beyond_m:
            beyond_m = limit_m
            point = (mid_x + beyond_m * dx, mid_y + beyond_m * dy)
            if not math.isfinite(beyond_m) or math.hypot(point[0] - x, point[1] - y) < 2 * g.waypoint_radius_m:
                name = self.fit.limit_name(first)
                self._stop_reason = (f"no waypoint {k + 1} within {name} {self.fit.limit_m(first) / 1000:g} of "
                                     f"{'the fix' if first else f'waypoint {k}'} is more than "
                                     f"{2 * g.waypoint_radius_m:g} m ahead of the glider as it dives")
                return None, "", None
            pulled = (f"waypoint {k + 1} is pulled in to {self.fit.distance_m(previous, point) / 1000:.1f} km "
                      f"from {'the fix' if first else f'waypoint {k}'} ({self.fit.limit_name(first)} "
                      f"{self.fit.limit_m(first) / 1000:g})")
            return point, "; ".join(notes), pulled
        return (mid_x + beyond_m * dx, mid_y + beyond_m * dy), "; ".join(notes), None

    # --- arriving: station keeping (virtual mooring), turning (line control) ----------------------

    def _arrives(self, path: Path) -> bool:
        """Would this leg reach the target, or fly through and past it?"""
        tx, ty = self.targets_xy[self.index]
        d = np.hypot(path.x - tx, path.y - ty)
        closest, r = int(np.argmin(d)), self.mission.radius_m
        passes_by = 0 < closest < len(d) - 1 and d[closest] < min(d[0], d[-1]) - r
        return bool(d[closest] <= r or passes_by)

    def _turn_leg(self, k, x, y, t, planned):
        """Line control: a leg that reaches the active target goes through it and on toward the next.

        Flying a far heading waypoint would carry the glider hours past the end of the
        line; instead the target itself is the waypoint, followed by a heading waypoint
        toward the next target, so the goto_list turns at the target mid-dive. None when
        the target itself is not a waypoint the rules allow here.
        """
        g = self.glider
        tx, ty = self.targets_xy[self.index]
        previous = planned[-1] if planned else (0.0, 0.0)
        if self.fit.problem(previous, (tx, ty), first=not planned) is not None:
            return None
        nxt = self.mission.next_index(self.index)
        times = t + np.linspace(0.0, g.surfacing_interval_s, 9)
        u, v, _ = self.predict.flow.sample(np.full(9, tx), np.full(9, ty), times)
        psi, feasible, law_note = flow_cancelling_heading(
            (tx, ty), self.targets_xy[nxt], (float(np.mean(u)), float(np.mean(v))), g.speed_mps)
        reach = WAYPOINT_FACTOR * g.speed_mps * g.surfacing_interval_s + WAYPOINT_MARGIN_M
        budget = self.fit.budget_m(False)
        onward = (tx + min(reach, budget) * math.sin(psi), ty + min(reach, budget) * math.cos(psi))
        notes = [f"through target {self.index + 1} and on toward target {nxt + 1}"]
        flight, path = self._dive(x, y, t, [(tx, ty), onward], TRAVERSE_ONCE)
        problem = self.fit.problem((tx, ty), onward, first=False) or self.fit.track_problem(path.x, path.y)
        points = ((tx, ty), onward)
        if problem:
            fitted = self._fitted(k, x, y, t, onward, (tx, ty), False, problem, (tx, ty), then=((tx, ty),))
            if fitted is None:
                points = ((tx, ty),)
                flight, path = self._dive(x, y, t, points, TRAVERSE_ONCE)
                notes.append(f"no onward waypoint fits the safety rules ({problem}): the glider surfaces at the target")
            else:
                points = ((tx, ty), fitted[0])
                flight, path = fitted[1], fitted[2]
                notes.append(fitted[3])
        return _Dive("turn", points, (tx, ty), self.index, feasible, "; ".join(filter(None, (*notes, law_note))),
                     law_note, flight=flight, path=path)

    def _station_leg(self, k, x, y, t, planned, *, choose_offset: bool, in_file: bool):
        """Station keeping: circle the best aim point; None if no candidate point fits the rules (in the file)."""
        tx, ty = self.targets_xy[self.index]
        candidates = [(tx, ty)]
        if choose_offset:
            angles = np.arange(STATION_DIRECTIONS) * (math.tau / STATION_DIRECTIONS)
            candidates += [(tx + r * math.sin(a), ty + r * math.cos(a)) for r in STATION_RINGS_M for a in angles]
        previous = planned[-1] if planned else (0.0, 0.0)
        best = None
        for wx, wy in candidates:
            if in_file and self.fit.problem(previous, (wx, wy), first=not planned) is not None:
                continue
            flight, path = self._dive(x, y, t, [(wx, wy)], LOOP)
            if in_file and self.fit.track_problem(path.x, path.y) is not None:
                continue
            cost = float(np.mean(np.hypot(path.x - tx, path.y - ty)))  # time-averaged distance
            if best is None or cost < best[0]:
                best = (cost, (wx, wy), flight, path)
        if best is None:
            return None
        cost, waypoint, flight, path = best
        offset = math.hypot(waypoint[0] - tx, waypoint[1] - ty)
        note = (f"station keeping: aiming {offset:.0f} m off the target against the predicted flow "
                f"(predicted mean distance {cost:.0f} m)" if offset > 0 else
                f"station keeping at the target (predicted mean distance {cost:.0f} m)")
        return _Dive("station", (waypoint,), waypoint, self.index, True, note, flight=flight, path=path)

    # --- the naive baseline ------------------------------------------------------------------

    def _design_naive(self):
        g = self.glider
        x, y, t = 0.0, 0.0, self.fix_time_s
        dives = []
        goto = None
        file_xy = legs_to_run = None
        for k in range(self.leg_count()):
            surfaced = (x, y)
            drift = self.predict.drift(x, y, t, g.surface_time_s)
            x, y = drift.end
            t += g.surface_time_s
            self.index = self._advance_targets(drift.x[1:], drift.y[1:])
            if goto is None or goto.completed:
                # a new naive plan: from the fix (later: the surfacing predicted before this dive)
                points, mode = self._naive_list(surfaced, quiet=k > 0)
                if file_xy is None:
                    file_xy, legs_to_run = points, mode
                goto = self.predict.goto(points, mode, x, y, t)
            waypoint = goto.current_xy
            flight, path = self.predict.dive(x, y, t, goto, self.estimate)
            goto = flight.goto
            feasible, note = True, ""
            if self.has_flow:  # only to tell the pilot what the flow did to the naive glider
                target = self.targets_xy[self.index]
                if math.hypot(target[0] - x, target[1] - y) > 1.0:
                    _, feasible, note = flow_cancelling_heading((x, y), target, path.mean_flow(), g.speed_mps)
            dives.append(_Dive("naive", (), waypoint, self.index, feasible, note, note, drift=drift, x=x, y=y, t=t,
                               flight=flight, path=path))
            self.index = self._advance_targets(path.x[1:], path.y[1:])
            x, y = path.end
            t += path.duration_s
            self.estimate = path.mean_flow()
        return dives, file_xy, legs_to_run

    def _naive_list(self, start_xy, *, quiet: bool):
        """The targets from the active one on, with waypoints along the straight line where a limit needs them."""
        n = len(self.targets_xy)
        order = [self.index] if self.mission.kind == "virtual_mooring" else [(self.index + i) % n for i in range(n)]
        points: list[tuple[float, float]] = []
        warnings = []
        previous, reached_all = start_xy, True
        for target_index in order:
            target, start, before = self.targets_xy[target_index], previous, len(points)
            where = "the fix" if not points else f"waypoint {len(points)}"
            name, limit_km = self.fit.limit_name(not points), self.fit.limit_m(not points) / 1000
            while len(points) < self.fit.max_waypoints and previous != target:
                first = not points
                d = math.hypot(target[0] - previous[0], target[1] - previous[1])
                step = min(self.fit.budget_m(first), d)
                wanted = target if self.fit.problem(previous, target, first=first) is None or step == d else (
                    previous[0] + step / d * (target[0] - previous[0]), previous[1] + step / d * (target[1] - previous[1]))
                problem = lambda w, a=previous, f=first: self.fit.problem(a, w, first=f)  # noqa: E731
                got = next(self.fit.candidates(previous, wanted, problem, first=first), None)
                if got is None:
                    warnings.append(f"no waypoint {len(points) + 1} toward target {target_index + 1} fits the "
                                    f"safety rules ({problem(wanted)}): the list stops there")
                    break
                point, how = got
                if how:
                    warnings.append(f"waypoint {len(points) + 1} {how} to fit the safety rules")
                points.append(point)
                previous = point
            added = len(points) - before
            if added > 1 or previous != target:
                gap_km = self.fit.distance_m(start, target) / 1000
                if previous == target:
                    first_km = self.fit.distance_m(start, points[before]) / 1000
                    warnings.append(f"target {target_index + 1} is {gap_km:.1f} km from {where} and {name} is "
                                    f"{limit_km:g}: heading for a point {first_km:.1f} km along the way "
                                    f"({added - 1} waypoint{'s' if added > 2 else ''} before the target)")
                elif len(points) >= self.fit.max_waypoints:
                    short_km = self.fit.distance_m(previous, target) / 1000
                    warnings.append(f"target {target_index + 1} is {gap_km:.1f} km from {where}: the list stops "
                                    f"{short_km:.1f} km short of it ({len(points)} waypoints, each leg within "
                                    f"max_leg_km {self.fit.rules.max_leg_km:g})")
            if previous != target:
                reached_all = False
                break
        if not points:   # nothing fits: the targets as they are, and the check will say why
            points = [self.targets_xy[i] for i in order]
        # a mooring's list ends at its target (looping back would leave it); a line's goes round again
        loops = reached_all and (len(points) == 1 or self.mission.kind == "line_control" and self.fit.problem(
            points[-1], points[0], first=False) is None)
        if not quiet:
            self.warnings.extend(warnings)
        return points, LOOP if loops else TRAVERSE_ONCE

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
