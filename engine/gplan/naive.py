"""The naive baseline: the pilot without flow information, within the safety rules.

`plan_naive` writes the targets themselves as waypoints (active target first) and,
where a target is beyond the limits, intermediate waypoints along the straight line
to it (each fitted to the rules like GENIoS's, `engine.gplan.rules`). A mooring's list
ends at its target and is flown once unless the target is its only waypoint (then
looped, circling it); a line's goes round again when all its targets fit and the way
back to the first does too. The prediction flies that list from dive to dive, as a
pilot sending the same list again would have it; once a list flown once is done, the
next dive starts a new one from the surfacing before it.
"""
from __future__ import annotations

import math

from engine.flow.base import FlowField
from engine.glider.dive import measured_current
from engine.glider.integrate import MAX_DT_S
from engine.gplan.heading import flow_cancelling_heading
from engine.gplan.model import GliderModel, Mission, Plan
from engine.gplan.planner import LOOP, NO_RULES, TRAVERSE_ONCE, PlannedDive, Planner
from engine.checks.safety import SafetyRules


def plan_naive(fix: tuple[float, float], fix_time_s: float, mission: Mission, target_index: int,
               glider: GliderModel, horizon_s: float = 24 * 3600, *, flow: FlowField | None = None,
               glider_current: tuple[float, float] | None = None, rules: SafetyRules = NO_RULES,
               dt_s: float = MAX_DT_S, integrator: str = "sweeps") -> Plan:
    """Aim straight at the target, no flow knowledge, within `rules`: the baseline.

    The waypoints never depend on the flow. The prediction uses still water
    (what that pilot expects) unless `flow` is given, e.g. to see what the naive
    waypoints would really do.
    """
    return _NaivePlanner(fix, fix_time_s, mission, target_index, glider, flow, horizon_s,
                         glider_current, rules, dt_s, integrator).run()


class _NaivePlanner(Planner):
    planner = "naive"

    def design(self):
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
            dives.append(PlannedDive("naive", (), waypoint, self.index, feasible, note, note, drift=drift, x=x, y=y, t=t,
                               flight=flight, path=path))
            self.index = self._advance_targets(path.x[1:], path.y[1:])
            x, y = path.end
            t += path.duration_s
            self.estimate = measured_current(flight, path)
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
