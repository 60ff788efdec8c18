"""A turn within the first dive: a near waypoint the glider's dead reckoning achieves mid-dive, then a far one.

Route tracking commands one heading a dive (a far waypoint along it). Where the route arrives
within a few dives and the optimum turns within one (the tidal gate: edge up-stream in the
slack water, then cross as the flood eases), one heading a dive is most of the gap to the
continuous optimum (README, "Waiting for the tide"). A goto file can say more: a waypoint the
glider achieves half way through the dive, then the far one. With its current correction off
the glider points at each waypoint from its dead reckoning, which carries its current
estimate, so the first part is no straight heading (it swings toward the turn point); what it
really does is the glider model's business (`engine.gplan.predict`), so the turn is searched
on the glider model's own arrival: the first dive's turn (the first heading, how far along it
the turn point lies, the heading after it) and one heading for each later dive, by
Nelder-Mead from the headings route tracking flies, every candidate flown by the glider model
with its waypoints placed as route tracking places them (`tracking.waypoint_reach`), and
refused where a safety rule would refuse a waypoint or the track.

The result is a per-dive route (its points where the flight dives and surfaces) that carries
the turn for the dive from its own fix (`Route.turn`), which route tracking flies
(`engine.gplan.route`); `plan_astar` keeps it only if the glider model flying that plan,
replanned at every predicted surfacing, arrives sooner.
"""
from __future__ import annotations

import dataclasses
import math
import time

import numpy as np
from scipy.optimize import minimize

from engine.geo import LocalFrame
from engine.glider.dive import measured_current
from engine.glider.energy import SLOCUM
from engine.gplan.planner import TRAVERSE_ONCE
from engine.gplan.predict import Predictor
from engine.gplan.refine import _entry_fraction
from engine.gplan.rules import RuleFit
from engine.gplan.tracking import waypoint_reach

TURN_MAX_DIVES = 4        # searched only where the route arrives within this many dives: over more, one dive's
                          # turning is a small share of the whole (README, Path planning)
TURN_SHARE = 0.5          # the first guess's turn point: this share of a dive's run through the water out
TURN_TOL_S = 10.0         # Nelder-Mead stops when its arrivals agree to this ...
TURN_TOL = 0.01           # ... and its headings (rad) and turn distance (km) to this (0.6 deg, 10 m)
REFUSED_S = 1e7           # a candidate a rule refuses, or that never arrives: this + its closest approach (m)


def turned_route(route, headings_rad, fix, fix_time_s, mission, target_index, glider, flow, glider_current,
                 rules, dt_s):
    """The route with a turn within its first dive, searched on the glider model (see the module); None when the
    route arrives in more than TURN_MAX_DIVES dives or no candidate arrives.

    `headings_rad`: the through-water heading route tracking flies on each dive of the route (the first guess).
    """
    clock = time.perf_counter()
    g = glider
    cycle = g.surfacing_interval_s + g.surface_time_s
    dives = math.ceil((route.arrival_s - fix_time_s) / cycle)
    if not 1 <= dives <= TURN_MAX_DIVES or len(headings_rad) < dives:
        return None
    frame = LocalFrame(float(fix[0]), float(fix[1]))
    flight = _Flight(Predictor(g, flow, frame, dt_s=dt_s), RuleFit(rules, frame, clearance_m=g.track_uncertainty_m),
                     frame.to_xy(*mission.targets[target_index]), mission.radius_m, fix_time_s, glider_current,
                     dives + 1)    # a dive more than the route takes: a candidate a little late still counts
    h = [float(v) for v in headings_rad[:dives]]
    first = np.array([h[0], TURN_SHARE * g.speed_mps * g.surfacing_interval_s / 1000.0, h[0], *h[1:]])
    found = minimize(flight.arrival_s, first, method="Nelder-Mead",
                     options={"fatol": TURN_TOL_S, "xatol": TURN_TOL, "maxiter": 400 * first.size, "adaptive": True})
    points, turn, arrival, _ = flight.fly(found.x)      # its best vertex: never later than the first guess
    if arrival is None or turn is None:      # none arrives, or it arrives before it dives: nothing to turn
        return None
    spent = time.perf_counter() - clock
    latlon = [(*(float(c) for c in frame.to_latlon(x, y)), float(t)) for x, y, t in points]
    hours = (arrival - fix_time_s) / 3600.0
    return dataclasses.replace(
        route, points=tuple(latlon), arrival_s=arrival, per_dive=True, declined=None,
        turn=tuple(tuple(float(c) for c in frame.to_latlon(*w)) for w in turn),
        leg_speeds_mps=(float(g.speed_mps),) * (len(latlon) - 1),
        energy_j=float(SLOCUM.mean_w(g.speed_mps, g)) * (arrival - fix_time_s),
        compute_s=route.compute_s + spent, refine_s=route.refine_s + spent,
        reason=f"{route.reason}; a turn within the first dive searched on the glider model ({hours:.2f} h, "
               f"{spent:.1f} s)")


class _Flight:
    """A candidate flown by the glider model from the fix: [first heading, turn distance (km), heading after it,
    each later dive's heading] (radians clockwise from north)."""

    def __init__(self, predict, fit, target_xy, radius_m, t0, estimate, dives):
        self.predict, self.fit, self.t0, self.estimate, self.dives = predict, fit, float(t0), estimate, dives
        self.tx, self.ty = (float(v) for v in target_xy)
        self.radius = float(radius_m)

    def arrival_s(self, p) -> float:
        """Seconds from the fix until the candidate comes within the radius (interpolated between steps), or
        REFUSED_S + its closest approach (m) where a rule refuses it or it never arrives."""
        _, _, arrival, miss = self.fly(p)
        return REFUSED_S + miss if arrival is None else arrival - self.t0

    def fly(self, p):
        """(points (x, y, t) where it dives and surfaces, then the arrival; the turn (w1, w2); the arrival POSIX s
        or None; the closest approach, m)."""
        g, predict, fit = self.predict.glider, self.predict, self.fit
        x, y, t, estimate = 0.0, 0.0, self.t0, self.estimate
        previous = (0.0, 0.0)       # the fix, for waypoint 1
        points, turn, miss = [(x, y, t)], None, math.inf
        for k in range(self.dives):
            drift = predict.drift(x, y, t, g.surface_time_s)
            when, gap = self._entry(drift)
            if when is not None:
                return points + [(*self._at(drift, when), when)], turn, when, 0.0
            miss = min(miss, gap)
            x, y = (float(v) for v in drift.end)
            t = float(drift.t[-1])
            if k == 0:
                h1, out, h2 = float(p[0]), 1000.0 * abs(float(p[1])), float(p[2])
                w1 = (x + out * math.sin(h1), y + out * math.cos(h1))
                w2 = self._far(w1, w1, 0.0, h2, estimate)
                waypoints = [w1, w2]
                refused = w2 is None or fit.problem(previous, w1, first=True)
                turn = (w1, w2)
            else:
                w = self._far((x, y), previous, 0.5, float(p[min(k + 2, len(p) - 1)]), estimate)
                waypoints = [w]
                refused = w is None
            if refused or math.hypot(waypoints[0][0] - x, waypoints[0][1] - y) < 2 * g.waypoint_radius_m:
                return points, turn, None, miss
            flight, path = predict.dive(x, y, t, predict.goto(waypoints, TRAVERSE_ONCE, x, y, t), estimate)
            if fit.track_problem(path.x, path.y):
                return points, turn, None, miss
            points.append((x, y, t))
            when, gap = self._entry(path)
            if when is not None:
                return points + [(*self._at(path, when), when)], turn, when, 0.0
            miss = min(miss, gap)
            estimate = measured_current(flight, path)
            previous = waypoints[-1]
            x, y = (float(v) for v in path.end)
            t = float(path.t[-1])
            points.append((x, y, t))
        return points, turn, None, miss

    def _far(self, at, previous, dive_share, heading, estimate):
        """A heading waypoint along `heading`, as route tracking places one (`tracking.waypoint_reach`, far): from
        `at` plus `dive_share` of the dive's dead-reckoned run (its midpoint for a dive's own heading, none after a
        turn point), out along the heading within the distance limit of `previous`, and pulled back along its line
        from `at` where a rule refuses it (`RuleFit.candidates`, as route tracking fits it); None where nothing
        fits on that line."""
        g = self.predict.glider
        tau = g.surfacing_interval_s
        hx, hy = math.sin(heading), math.cos(heading)
        cx, cy = estimate if estimate is not None else (0.0, 0.0)
        vx, vy = g.speed_mps * hx + cx, g.speed_mps * hy + cy
        mx, my = at[0] + dive_share * vx * tau, at[1] + dive_share * vy * tau
        beyond, limit = waypoint_reach(mx - previous[0], my - previous[1], hx, hy, math.hypot(vx, vy), tau,
                                       self.fit.budget_m(False), True)
        beyond, limit = float(beyond), float(limit)
        if not math.isfinite(limit):
            return None
        wanted = (mx + min(beyond, limit) * hx, my + min(beyond, limit) * hy)
        ex, ey = wanted[0] - at[0], wanted[1] - at[1]
        for point, _ in self.fit.candidates(at, wanted, lambda w: self.fit.problem(previous, w, first=False)):
            px, py = point[0] - at[0], point[1] - at[1]
            # the first fit on the heading's own line (pulled back along it), not one turned off it
            return point if abs(ex * py - ey * px) <= 1e-9 * (ex * ex + ey * ey) and ex * px + ey * py > 0 else None
        return None

    def _entry(self, path):
        """(when the path first comes within the radius, interpolated; None) and its closest approach (m)."""
        d = np.hypot(path.x - self.tx, path.y - self.ty)
        inside = np.flatnonzero(d <= self.radius)
        if not inside.size:
            return None, float(np.min(d))
        k = int(inside[0])
        if k == 0:
            return float(path.t[0]), 0.0
        f = float(_entry_fraction(path.x[k - 1], path.y[k - 1], path.x[k], path.y[k], self.tx, self.ty,
                                  self.radius))
        return float(path.t[k - 1] + f * (path.t[k] - path.t[k - 1])), 0.0

    @staticmethod
    def _at(path, when):
        return float(np.interp(when, path.t, path.x)), float(np.interp(when, path.t, path.y))
