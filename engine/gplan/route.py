"""Planner `astar`: plan a route through the whole forecast, then track it with the flow-cancelling tracker.

At each surfacing `plan_astar` plans a time-optimal route from the actual fix to
the active target (`engine.gplan.astar`), then designs the goto file exactly as
path tracking does (`engine.gplan.tracking`: every waypoint fitted to the safety
rules, every leg predicted with the one glider model), except that each leg holds
the line to a point on the route instead of to the target: the route point one
surfacing cycle ahead of where the leg starts (its progress along the route is its
nearest point on it). Once a leg would reach the target, station keeping or the
line's turn takes over as in path tracking.
A route whose headings were optimised dive by dive (`Route.per_dive`) is on the
glider's schedule: each leg then holds the line to where the route is when that dive
ends, with its waypoint far out along the heading (`tracking.FAR_SHARE`), so that the
glider holds the heading the route was optimised for. A route that arrives within a few
dives may turn within its first one (`Route.turn`, `engine.gplan.turn`): that dive's
waypoints are the turn point, which the glider achieves by dead reckoning mid-dive, and
the waypoint after it; `plan_astar` keeps the turn only when the glider model flying it
arrives sooner. Whether the route is flown at all is `engine.gplan.choice`'s decision.

The predicted arrival is never the grid's: it is what the glider model flying the
route gives (`predict_arrival`): surfacing after surfacing from the fix, each dive
designed by the same tracker along the same route from where the previous one is
predicted to end (as the engine designs one at every surfacing), surface drift
included, until the predicted track comes within the mission radius of the target.
The engine also plans a new route at every surfacing, which the prediction cannot
afford to; on the jet crossing that recovers some of the grid's excess over the
optimum, so the glider tends to arrive a little sooner than the first plan said.

The route may be energy-optimal (`astar.objective: energy`), but in the loop only at
the glider's one speed (a goto file cannot command a speed; config validation refuses
other `astar.speeds_mps` with `planner: astar`), where its energy is power x time. A
route over several speeds (`genios route --speeds`) is not predicted by the glider
model, which flies one speed: its arrival and energy are the route's own, and the
plan's warnings say so.

When the route planner finds no path the plan says so (`Plan.route.reason`: where
the reachable set ends) and the legs fall back to tracking the target itself.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

from engine.flow.base import FlowField
from engine.glider.energy import SLOCUM
from engine.glider.dive import measured_current
from engine.glider.integrate import MAX_DT_S
from engine.gplan.astar import NOT_SOONER, AstarSettings, Route, plan_route
from engine.gplan.choice import TIE_S
from engine.gplan.model import GliderModel, Mission, Plan
from engine.gplan.planner import NO_RULES, TRAVERSE_ONCE, PlannedDive
from engine.gplan.tracking import _GeniosPlanner
from engine.gplan.turn import turned_route
from engine.settings.planner import PLANNERS
from engine.checks.safety import SafetyRules

ROUTE_MISS_SHARE = 0.3       # a per-dive leg whose line ends further than this share of its way from the route flies
                             # the route's heading (the tidal gate's 2.0 and 0.37; the strong jet's at most 0.27)
ARRIVAL_CYCLES_MARGIN = 1.5   # the arrival prediction flies at most this x the route's surfacing cycles (+ 6)


class _RouteTracker(_GeniosPlanner):
    planner = "track"

    def __init__(self, *args, route: Route | None, **kwargs):
        super().__init__(*args, **kwargs)
        self.route_xyt = None
        self.dives = None
        self._arrived = False
        self._on_schedule = False     # this leg aims where a per-dive route is when the dive ends ...
        self._own_heading = False     # ... and flies the route's heading, not the line (_wanted_heading)
        self._aim_time = 0.0          # when the route is at the aim
        self._route_end = None        # on the dive the route arrives in: where it comes into the target's circle
        if route is not None and route.feasible and len(route.points) >= 2:
            lats = np.array([p[0] for p in route.points])
            lons = np.array([p[1] for p in route.points])
            x, y = self.frame.to_xy(lats, lons)
            ts = np.array([p[2] for p in route.points])
            self.route_xyt = (np.asarray(x, float), np.asarray(y, float), ts)
        self.per_dive = self.far_waypoints = route is not None and route.per_dive and route.feasible
        # a route that turns within its first dive (engine.gplan.turn) does so only in the plan from its own fix
        self.turn_xy = None
        if self.per_dive and route.turn is not None and route.start_time_s == self.fix_time_s:
            self.turn_xy = tuple(tuple(float(c) for c in self.frame.to_xy(*w)) for w in route.turn)

    def _wanted_heading(self, pos, aim, path):
        """Holding the line to the route, as tracking does; but on a per-dive route, where holding it ends the
        dive further from where the route is then than ROUTE_MISS_SHARE of the way there, the route's own
        heading on its schedule for the rest of the leg: the one that puts the glider where the route is when
        the dive ends (the water it must make good, the flow met carrying the rest). On the dive the route
        arrives in: the line to the target, unless that misses the target's circle; then the route's heading
        to where it comes into it. A route that waits for the tide (config/bench-tidal-gate.yaml: its first
        dive holds against the flood in the channel's fringe) is not a line to hold: held, the dives end
        kilometres off the route and the glider never comes in behind it (README, "Waiting for the tide")."""
        wanted = super()._wanted_heading(pos, aim, path)
        if not self._on_schedule or path.duration_s <= 0:
            return wanted
        if not self._own_heading:
            if self._route_end is None:
                miss = math.hypot(float(path.x[-1]) - aim[0], float(path.y[-1]) - aim[1])
                self._own_heading = miss > ROUTE_MISS_SHARE * math.hypot(aim[0] - pos[0], aim[1] - pos[1])
            else:
                tx, ty = self.targets_xy[self.index]
                self._own_heading = not bool(np.any(np.hypot(path.x - tx, path.y - ty) <= self.mission.radius_m))
            if not self._own_heading:
                self._on_schedule = False      # decided for this leg: the line
                return wanted
        if self._route_end is not None:
            aim = self._route_end
        # the flow met until the route is at `aim`: the ground made good then, less the water run so far
        # (the water run grows evenly over a dive)
        span = min(max(self._aim_time - float(path.t[0]), 1.0), path.duration_s)
        at = float(path.t[0]) + span
        share = span / path.duration_s
        flow_x = float(np.interp(at, path.t, path.x)) - pos[0] - share * path.water_x
        flow_y = float(np.interp(at, path.t, path.y)) - pos[1] - share * path.water_y
        wx, wy = aim[0] - pos[0] - flow_x, aim[1] - pos[1] - flow_y
        note = f"{wanted[2]}: flying the route's heading" if wanted[2] else "flying the route's heading"
        return math.atan2(wx, wy) % math.tau, wanted[1], note

    def _genios_leg(self, k, x, y, t, planned):
        if k == 0 and self.turn_xy is not None:
            turned = self._turn_leg_first(x, y, t)
            if turned is not None:
                return turned
        return super()._genios_leg(k, x, y, t, planned)

    def _turn_leg_first(self, x, y, t):
        """The route's first dive as it was searched: the turn point, achieved by dead reckoning mid-dive, then
        the waypoint after it; None (one heading, with a warning) where a safety rule refuses either or the track."""
        w1, w2 = self.turn_xy
        problem = self.fit.problem((0.0, 0.0), w1, first=True) or self.fit.problem(w1, w2, first=False)
        if problem is None:
            flight, path = self._dive(x, y, t, [w1, w2], TRAVERSE_ONCE)
            problem = self.fit.track_problem(path.x, path.y)
        if problem:
            self.warnings.append(f"the route's turn within the first dive is refused ({problem}): one heading instead")
            return None
        note = "turns mid-dive: waypoint 1 is achieved by dead reckoning, then the glider heads for waypoint 2"
        return PlannedDive("turn", (w1, w2), w2, self.index, True, note, flight=flight, path=path)

    def _aim(self, x, y, t):
        self._on_schedule = self._own_heading = False
        self._route_end = None
        if self.route_xyt is None or self.index != self.start_index:
            return super()._aim(x, y, t)
        rx, ry, rt = self.route_xyt
        g = self.glider
        if self.per_dive:
            # a route on the glider's schedule (headings optimised dive by dive): where it is when this dive ends
            ahead = t + g.surfacing_interval_s
            if ahead >= rt[-1]:
                if t < rt[-1]:
                    # the dive it arrives in: the line to the target, unless that misses the target's circle
                    # where the route comes into it (_wanted_heading)
                    self._on_schedule, self._aim_time, self._route_end = True, rt[-1], (float(rx[-1]), float(ry[-1]))
                return super()._aim(x, y, t)
            self._on_schedule, self._aim_time, self._route_end = True, ahead, None
            return float(np.interp(ahead, rt, rx)), float(np.interp(ahead, rt, ry))
        # a grid route spreads the glider's speed over the cycle: its point one cycle ahead of the nearest one
        # progress: the nearest point on the route's segments
        ax, ay, bx, by = rx[:-1], ry[:-1], rx[1:], ry[1:]
        ex, ey = bx - ax, by - ay
        l2 = np.maximum(ex * ex + ey * ey, 1e-12)
        u = np.clip(((x - ax) * ex + (y - ay) * ey) / l2, 0.0, 1.0)
        d = np.hypot(ax + u * ex - x, ay + u * ey - y)
        k = int(np.argmin(d))
        tau = rt[k] + u[k] * (rt[k + 1] - rt[k])
        ahead = tau + g.surfacing_interval_s + g.surface_time_s
        if ahead >= rt[-1]:
            return super()._aim(x, y, t)
        return float(np.interp(ahead, rt, rx)), float(np.interp(ahead, rt, ry))

    def _flies_in(self, path) -> bool:
        """A transit's arrival: the dive that holds the line into the target's radius is flown as it is.

        Station keeping's aim point minimises the mean distance over a dive, not the time
        to come within the radius: in a tide it can miss the radius for a whole tidal
        cycle, so the arrival a plan predicts would hang on where in the cycle the glider
        comes in. The leg holding the line to the target enters it; station keeping starts
        with the next dive.
        """
        if self.mission.kind != "virtual_mooring" or self._arrived:
            return False
        tx, ty = self.targets_xy[self.index]
        d = np.hypot(path.x - tx, path.y - ty)
        if d[0] <= self.mission.radius_m or not (d <= self.mission.radius_m).any():
            return False
        self._arrived = True
        return True


def plan_astar(fix: tuple[float, float], fix_time_s: float, mission: Mission, target_index: int,
               glider: GliderModel, flow: FlowField, horizon_s: float = 24 * 3600,
               glider_current: tuple[float, float] | None = None, *, rules: SafetyRules = NO_RULES,
               settings: AstarSettings | None = None, dt_s: float = MAX_DT_S, predict: bool = True,
               previous_route=None) -> Plan:
    """A goto plan tracking an A* route from the fix to the active target, with the route and predicted arrival.

    `previous_route`: the last plan's route to the same target, (lat, lon, POSIX s) points: the
    heading optimisation starts from it too (`engine.gplan.astar.plan_route`'s `previous`).
    """
    settings = settings or mission.astar or AstarSettings()
    target = mission.targets[target_index]
    route = plan_route(fix, fix_time_s, target, mission.radius_m, glider, flow, settings, rules=rules,
                       glider_current=glider_current, previous=previous_route)
    warnings = ()
    if not route.feasible:
        warnings = (f"route planner: {route.reason}; tracking the target itself",)
    arrival = None
    other_speeds = set(route.leg_speeds_mps) - {glider.speed_mps}
    if route.feasible and other_speeds:
        predict = False
        speeds = ", ".join(f"{v:g}" for v in sorted(set(route.leg_speeds_mps)))
        warnings = (*warnings, f"the route flies {speeds} m/s legs, but a goto file cannot command a speed: the glider flies "
                               f"{glider.speed_mps:g} m/s, so the arrival and energy are the route's own, not "
                               "predicted by the glider model")
    if predict and route.feasible:
        arrival, _ = predict_arrival(fix, fix_time_s, mission, target_index, glider, flow, glider_current,
                                     rules=rules, route=route, dt_s=dt_s)
        route, arrival = _sooner_flown(route, arrival, fix, fix_time_s, mission, target_index, glider, flow,
                                       glider_current, rules, dt_s)
    planner = _RouteTracker(fix, fix_time_s, mission, target_index, glider, flow, horizon_s, glider_current,
                            rules, dt_s, "sweeps", route=route)
    plan = planner.run()
    if predict and route.feasible and route.per_dive and arrival is not None and not other_speeds:
        turned = turned_route(route, [math.radians(leg.heading_deg) for leg in plan.legs], fix, fix_time_s, mission,
                              target_index, glider, flow, glider_current, rules, dt_s)
        if turned is not None:
            flown, _ = predict_arrival(fix, fix_time_s, mission, target_index, glider, flow, glider_current,
                                       rules=rules, route=turned, dt_s=dt_s)
            if flown is not None and flown < arrival - TIE_S:     # the glider model flying it decides
                route, arrival = turned, flown
                plan = _RouteTracker(fix, fix_time_s, mission, target_index, glider, flow, horizon_s,
                                     glider_current, rules, dt_s, "sweeps", route=route).run()
    warnings = (*plan.warnings, *warnings)
    if predict and route.feasible:
        if arrival is None:
            warnings = (*warnings, "the glider model flying the route does not reach the target within "
                                   f"{ARRIVAL_CYCLES_MARGIN:g} x the route's time")
    return Plan(planner="astar", waypoints=plan.waypoints, num_legs_to_run=plan.num_legs_to_run,
                legs=plan.legs, predicted_surfacing=plan.predicted_surfacing, target_index=plan.target_index,
                warnings=tuple(dict.fromkeys(warnings)), route=route, arrival_s=arrival)


def _sooner_flown(route: Route, arrival, fix, fix_time_s, mission, target_index, glider, flow, glider_current, rules,
                  dt_s):
    """The grid route or its optimised headings (`Route.declined`), whichever the glider model flies sooner.

    The refinement keeps its headings only when they arrive before the grid route's own
    arrival, which spreads the glider's speed over the surfacing cycle and is often sooner
    than the glider flying the grid route: refused against it, headings the glider would fly
    sooner were thrown away (the strong jet flown in gsim: README, Path planning).
    """
    other = route.declined
    if other is None:
        return route, arrival
    route = dataclasses.replace(route, declined=None)
    flown, _ = predict_arrival(fix, fix_time_s, mission, target_index, glider, flow, glider_current,
                               rules=rules, route=other, dt_s=dt_s)
    if flown is None or (arrival is not None and not flown < arrival):
        return route, arrival

    def hours(t):
        return f"{(t - fix_time_s) / 3600:.2f} h"

    grid = "does not arrive" if arrival is None else f"in {hours(arrival)}"
    note = (f"headings optimised dive by dive on the glider's schedule ({hours(other.arrival_s)}, after the grid "
            f"route's own {hours(route.arrival_s)}, but the glider model flies them in {hours(flown)} and the grid "
            f"route {grid}; {other.refine_s:.1f} s)")
    reason = route.reason.replace(NOT_SOONER, note)
    return dataclasses.replace(other, reason=reason, compute_s=route.compute_s), flown


def predict_arrival(fix, fix_time_s, mission, target_index, glider, flow, glider_current, *, rules,
                    route: Route | None, dt_s: float = MAX_DT_S, max_hours: float | None = None,
                    planner: str | None = None):
    """When the glider model, replanned at every predicted surfacing, first comes within the radius of the target.

    `planner` "astar" tracks `route`; "track" (or `route` None) the target itself (the
    straight-line flow-cancelling tracker); "naive" is the pilot without flow
    information, heading through the water at the target at every dive
    (`engine.gplan.naive`), flown in the same flow. Returns (arrival POSIX s or None,
    [(lat, lon, time_s)] at every predicted dive and at the arrival). It flies at most
    `max_hours` (default: 1.5 x the route's time + 6 cycles).
    """
    from engine.gplan.naive import _NaivePlanner

    planner = planner or ("astar" if route is not None else "track")
    if planner not in PLANNERS:
        raise ValueError(f"planner must be one of {', '.join(PLANNERS)}, not {planner!r}")
    g = glider
    cycle = g.surfacing_interval_s + g.surface_time_s
    if max_hours is None:
        max_hours = (ARRIVAL_CYCLES_MARGIN * (route.arrival_s - fix_time_s) + 6 * cycle) / 3600.0
    end = fix_time_s + max_hours * 3600.0
    pos, t, estimate = (float(fix[0]), float(fix[1])), float(fix_time_s), glider_current
    points = [(pos[0], pos[1], t)]
    while t < end:
        if planner == "naive":
            p = _NaivePlanner(pos, t, mission, target_index, glider, flow, cycle, estimate, rules, dt_s, "sweeps")
        else:
            p = _RouteTracker(pos, t, mission, target_index, glider, flow, cycle, estimate, rules, dt_s, "sweeps",
                              route=route if planner == "astar" else None)
        p.run()
        d = p.dives[0]
        tx, ty = p.targets_xy[target_index]
        for path in (d.drift, d.path):
            inside = np.flatnonzero(np.hypot(path.x - tx, path.y - ty) <= mission.radius_m)
            if inside.size:
                k = int(inside[0])
                lat, lon = p.frame.to_latlon(path.x[k], path.y[k])
                points.append((float(lat), float(lon), float(path.t[k])))
                return float(path.t[k]), points
        lat, lon = p.frame.to_latlon(*d.path.end)
        pos, t = (float(lat), float(lon)), float(d.path.t[-1])
        estimate = measured_current(d.flight, d.path)
        points.append((pos[0], pos[1], t))
    return None, points


def energy_kj(glider: GliderModel, start_s: float, arrival_s: float | None) -> float | None:
    """The glider's energy flying at its one speed from start_s to arrival_s (kJ; engine.glider.energy)."""
    if arrival_s is None:
        return None
    return float(SLOCUM.mean_w(glider.speed_mps, glider)) * (arrival_s - start_s) / 1000.0


def route_json(plan: Plan, glider: GliderModel | None = None) -> dict:
    """The route, its verdict and the predicted arrival, as the journal, status and `genios route` show them."""
    r = plan.route
    if r is None:
        return {}
    from engine.utc import from_epoch_s
    from engine.utc import utc_iso

    start = r.start_time_s
    # the energy to the arrival: the glider model's at its one speed, else (several speeds) the route's own
    energy = r.energy_kj if glider is None or plan.arrival_s is None else energy_kj(glider, start, plan.arrival_s)
    return {
        "planner": "astar", "objective": r.objective,
        "feasible": r.feasible, "reason": r.reason,
        "energy_kJ": None if energy is None else round(energy, 1),
        "route_energy_kJ": None if r.energy_kj is None else round(r.energy_kj, 1),
        "speeds_mps": sorted(set(r.leg_speeds_mps)),
        "route_arrival_time_h": None if r.arrival_s is None else round((r.arrival_s - start) / 3600.0, 3),
        "arrival_time_h": None if plan.arrival_s is None else round((plan.arrival_s - start) / 3600.0, 3),
        "arrival": None if plan.arrival_s is None else utc_iso(from_epoch_s(plan.arrival_s)),
        "path": [{"lat": round(lat, 6), "lon": round(lon, 6), "time": utc_iso(from_epoch_s(t))}
                 for lat, lon, t in r.points],
        "compute_s": round(float(r.compute_s), 3), "headings": int(r.headings), "cells": [int(c) for c in r.cells],
        "cell_m": round(float(r.cell_m), 1), "max_flow_mps": round(float(r.max_flow_mps), 3),
        "blocked": dict(r.blocked), "expanded": int(r.expanded),
        "refine_s": round(float(r.refine_s), 3), "per_dive": bool(r.per_dive),
        "turn": None if r.turn is None else [[round(lat, 6), round(lon, 6)] for lat, lon in r.turn],
        **({"choice": plan.choice.as_json()} if plan.choice is not None else {}),
    }

