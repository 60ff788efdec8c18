"""The GENIoS tracking planner: flow-cancelling waypoints for the next day, within the safety rules.

`plan_genios` gives each leg one waypoint that makes the glider fly the flow-
cancelling heading toward the active target (docs/navigation.md section 2), the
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

Line control holds the line between the targets: each leg aims at the point of the
line one dive's run ahead of the glider (`_aim`), so a glider set off the line comes
back onto it rather than closing on the target from wherever it is. Once a leg would
reach the active target, the target itself becomes that leg's waypoint (or an offset
from it, when turning at the target by the glider's dead reckoning is predicted to pass
wide of it: `_turn_point`), followed by a heading waypoint toward the next target, so
the glider turns at the end of the line mid-dive instead of flying on past it.

Every waypoint is fitted to the configured safety rules (`engine.gplan.rules`):
pulled in to the distance limits along its line, pulled back or turned away from the
areas, and the glider's predicted track kept clear of exclusion areas; when nothing
fits the list stops there, with a warning. The schedule and what both planners share
are `engine.gplan.planner`'s.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from engine.flow.base import FlowField
from engine.geo import distance_to_polyline
from engine.glider.dive import dead_reckoned, measured_current
from engine.glider.goto_list import GotoList
from engine.glider.integrate import MAX_DT_S, Path
from engine.gplan.heading import flow_cancelling_heading
from engine.gplan.model import GliderModel, Mission, Plan
from engine.gplan.planner import LOOP, NO_RULES, TRAVERSE_ONCE, PlannedDive, Planner
from engine.checks.safety import SafetyRules

WAYPOINT_FACTOR = 1.5
WAYPOINT_MARGIN_M = 1000.0
# A glider steering for a waypoint by dead reckoning that includes its current estimate swings its heading
# as its DR drifts (kilometres in a dive, against a waypoint a few km away): a planner that wants one
# heading per dive held (route tracking with headings optimised dive by dive) puts the waypoint this
# share of the way to the distance limit instead (the swing costs speed: README, "Path planning").
FAR_SHARE = 0.9
HEADING_TOL_M = 10.0      # stop iterating once the heading moves the leg's end by less than this
MAX_HEADING_ITERATIONS = 6
# Station-keeping aim points tried for the next dive: the target, and rings of offsets around it.
STATION_RINGS_M = (300.0, 700.0, 1500.0, 3000.0)
RING_DIRECTIONS = 8
# Station keeping that starts outside the target's radius: the aim points predicted to come within it
# this close to the soonest count as arriving together, and of them the one nearest on average is kept.
ARRIVAL_TIE_S = 900.0
# Line control's turn points tried beside the target when turning at the target itself is predicted
# to pass more than half the target's radius from it.
TURN_RINGS_M = (250.0, 500.0)
TURN_ITERATIONS = 4       # moving the turn point to where the glider's belief is converges in two or three
TURN_TOL_M = 25.0


@dataclass(frozen=True)
class _Turn:
    """One turn point tried: its onward waypoint and heading's verdict, the dive flown, how it did."""

    turn: tuple[float, float]
    onward: tuple[float, float]
    feasible: bool
    law_note: str
    flight: object
    path: Path
    turned: float | None      # when the glider achieves the turn point (None: not this dive)
    closest: float            # closest approach to the target, metres
    off_line_m: float         # RMS distance from the line over the dive


def ring_points(x: float, y: float, radii_m) -> list[tuple[float, float]]:
    """Offsets tried around a point (frame metres): RING_DIRECTIONS on each ring, nearest ring first."""
    angles = np.arange(RING_DIRECTIONS) * (math.tau / RING_DIRECTIONS)
    return [(x + r * math.sin(a), y + r * math.cos(a)) for r in radii_m for a in angles]


def plan_genios(fix: tuple[float, float], fix_time_s: float, mission: Mission, target_index: int,
                glider: GliderModel, flow: FlowField, horizon_s: float = 24 * 3600,
                glider_current: tuple[float, float] | None = None, *, rules: SafetyRules = NO_RULES,
                dt_s: float = MAX_DT_S, integrator: str = "sweeps", getting_there: bool = False) -> Plan:
    """Flow-cancelling waypoints for the next `horizon_s` from a fix, within `rules`, and the predicted surfacing.

    `glider_current` is the glider's own depth-averaged current estimate (m_water_vx/vy),
    used only to model how it aims off when `glider.current_correction` is on.
    `integrator` "stepwise" runs the plain one-step-at-a-time RK4 (same answer, slower).
    `getting_there`: a mooring not yet kept (the engine knows from its journal): station keeping
    that starts outside the radius aims for the soonest arrival before the mean distance.
    """
    planner = _GeniosPlanner(fix, fix_time_s, mission, target_index, glider, flow, horizon_s,
                             glider_current, rules, dt_s, integrator)
    planner.getting_there = getting_there
    return planner.run()


def waypoint_reach(ax, ay, dx, dy, dr_speed, tau, budget_m, far: bool):
    """How far beyond the dive's dead-reckoned midpoint, along unit (dx, dy), a heading waypoint goes (arrays too).

    `ax, ay`: that midpoint from the previous waypoint (the fix, for waypoint 1); `dr_speed`:
    the dead-reckoned speed over the dive of `tau` s. Returns (beyond, limit): WAYPOINT_FACTOR
    x the dive's dead-reckoned run + WAYPOINT_MARGIN_M from where it dives, or with `far` (a
    route whose headings were optimised dive by dive) FAR_SHARE of the way to the limit;
    limit is how far the budget allows (-inf: nowhere). beyond > limit: the caller pulls it in.
    The route optimiser (`engine.gplan.refine`) places its waypoints with this too.
    """
    beyond = (WAYPOINT_FACTOR - 0.5) * dr_speed * tau + WAYPOINT_MARGIN_M
    # the farthest point mid + b·d within the budget of the previous waypoint: |a + b·d| = budget
    ad = ax * dx + ay * dy
    disc = ad * ad - (ax * ax + ay * ay) + budget_m ** 2
    limit = np.where(disc >= 0, -ad + np.sqrt(np.maximum(disc, 0.0)), -np.inf)
    if far:
        beyond = np.where(beyond < limit, np.maximum(beyond, FAR_SHARE * limit), beyond)
    return beyond, limit


def _angle_diff(a: float, b: float) -> float:
    return (a - b + math.pi) % math.tau - math.pi


class _GeniosPlanner(Planner):
    planner = "track"
    far_waypoints = False     # see FAR_SHARE
    getting_there = False     # see plan_genios

    # --- design, then the prediction of the finished list ----------------------------------

    def design(self):
        g = self.glider
        x, y, t = 0.0, 0.0, self.fix_time_s
        planned: list[tuple[float, float]] = []    # the list, as designed so far
        dives: list[PlannedDive] = []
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
                if d is not None and self._arrives(d.path) and not self._flies_in(d.path):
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
            self.estimate = measured_current(d.flight, d.path)  # what the glider will measure over this dive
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
            # up to the first dive the finished list changes, the horizon is the one designed: its paths are reused
            drift = self.predict.drift(x, y, t, g.surface_time_s, known=d.drift)
            x, y = drift.end
            t += g.surface_time_s
            known = (d.flight, d.path) if d.flight is not None and d.path is not None else None
            if d.kind == "station":
                flight, path = self._dive(x, y, t, [d.waypoint], LOOP, known=known)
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
                flight, path = self._dive(x, y, t, points, legs, index, known=known)
                carried = flight.goto
            out.append(PlannedDive(kind=d.kind, points=d.points, waypoint=d.waypoint, target_index=d.target_index,
                             feasible=d.feasible, note=d.note, law_note=d.law_note, drift=drift, x=x, y=y, t=t,
                             flight=flight, path=path, first=d.first))
            x, y = path.end
            t += path.duration_s
            self.estimate = measured_current(flight, path)
        problem = self.fit.track_problem(out[0].path.x, out[0].path.y)
        if problem:
            self.warnings.append(f"leg 1, flying the whole list: {problem}")
        return out

    def _aim(self, x: float, y: float, t: float) -> tuple[float, float]:
        """The point this leg holds the line to (a route tracker aims along its route instead).

        Virtual mooring: the target. Line control: a point on the line from the previous
        target to the active one, one dive's run through the water ahead of the glider's
        place along it (line-of-sight guidance), and the target itself once that point
        would pass it. Aiming at the target alone, a glider set off the line by a wrong first
        dive closes on it only as the target comes near; aimed along the line it is back within
        a dive or two (README, "What flow-cancelling tracking buys").
        """
        target = self.targets_xy[self.index]
        if self.mission.kind != "line_control":
            return target
        ax, ay = self.targets_xy[(self.index - 1) % len(self.targets_xy)]
        ex, ey = target[0] - ax, target[1] - ay
        length = math.hypot(ex, ey)
        if length <= self.mission.radius_m:
            return target
        along = ((x - ax) * ex + (y - ay) * ey) / length
        ahead = max(along, 0.0) + self.glider.speed_mps * self.glider.surfacing_interval_s
        if ahead >= length:
            return target
        return ax + ex * ahead / length, ay + ey * ahead / length

    def _wanted_heading(self, pos, aim, path) -> tuple[float, bool, str]:
        """The heading the flow met along `path` calls for: the one holding the line to `aim` (a route tracker's
        may differ), whether the line can be held, and why not."""
        return flow_cancelling_heading(pos, aim, path.mean_flow(), self.glider.speed_mps)

    def _genios_leg(self, k, x, y, t, planned):
        g = self.glider
        place = len(planned)  # its waypoint's place in the list, for the notes (a turn leg before it adds two)
        target = self._aim(x, y, t)
        first = not planned
        previous = planned[-1] if planned else (0.0, 0.0)   # the fix is the frame's origin
        # first guess of the leg's mean flow: the flow here over the leg's hours
        times = t + np.linspace(0.0, g.surfacing_interval_s, 9)
        u, v, _ = self.predict.flow.sample(np.full(9, x), np.full(9, y), times)
        command = flow_cancelling_heading((x, y), target, (float(np.mean(u)), float(np.mean(v))), g.speed_mps)[0]
        for _ in range(MAX_HEADING_ITERATIONS):
            waypoint, note, pulled = self._heading_waypoint(place, x, y, command, previous, first)
            if waypoint is None:
                return None
            flight, path = self._dive(x, y, t, [waypoint], TRAVERSE_ONCE)
            # the heading the flow met along this very path calls for, against what was flown
            wanted, feasible, law_note = self._wanted_heading((x, y), target, path)
            error = _angle_diff(wanted, math.atan2(path.water_x, path.water_y))
            if abs(error) * g.speed_mps * g.surfacing_interval_s < HEADING_TOL_M:
                break
            command += error
        if pulled:
            if flight.achieved:
                pulled += f": the glider achieves it mid-dive and heads on for waypoint {place + 2}"
            if first:
                self.warnings.append(pulled)
        notes = [n for n in (law_note, note, pulled) if n]
        problem = self.fit.problem(previous, waypoint, first=first) or self.fit.track_problem(path.x, path.y)
        if problem:
            fitted = self._fitted(place, x, y, t, waypoint, previous, first, problem, (x, y))
            if fitted is None:
                return None
            waypoint, flight, path, fit_note = fitted
            notes.append(fit_note)
            _, feasible, law_note = flow_cancelling_heading((x, y), target, path.mean_flow(), g.speed_mps)
        tx, ty = self.targets_xy[self.index]
        if math.hypot(tx - x, ty - y) <= self.mission.radius_m:
            notes.insert(0, f"within {self.mission.radius_m:g} m of the target: station keeping")
        return PlannedDive("heading", (waypoint,), waypoint, self.index, feasible, "; ".join(notes), law_note,
                     flight=flight, path=path)

    def _fitted(self, place, x, y, t, wanted, previous, first, problem, anchor, *, then=()):
        """The first rule-fitting candidate for `wanted` whose predicted track is clear, flown; None if none."""
        def problem_of(w):
            return self.fit.problem(previous, w, first=first)

        for candidate, how in self.fit.candidates(anchor, wanted, problem_of, first=first and not then):
            flight, path = self._dive(x, y, t, [*then, candidate], TRAVERSE_ONCE)
            if self.fit.track_problem(path.x, path.y) is None:
                what = f"waypoint {place + 1}" if not then else "the onward waypoint"
                return candidate, flight, path, f"{what} {how or 'moved'} ({problem})"
        self._stop_reason = f"no waypoint {place + 1} fits the safety rules ({problem})"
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
        return PlannedDive("heading", (waypoint,), waypoint, self.index, True, self._stop_reason, flight=flight, path=path)

    def _heading_waypoint(self, place, x, y, psi, previous, first):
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
        line = self._dead_reckoned_line(hx, hy)
        if line is not None:
            dx, dy = line
        else:
            # its estimate beats it head-on: its correction flies psi only saturated, toward a
            # waypoint square to psi (the side nearer the target)
            tx, ty = self.targets_xy[self.index]
            side = 1.0 if hy * (tx - x) - hx * (ty - y) >= 0 else -1.0
            dx, dy = side * hy, -side * hx
        if g.current_correction and self.estimate is not None:
            flown = flow_cancelling_heading((0.0, 0.0), (dx, dy), self.estimate, g.speed_mps)[0]
            if abs(_angle_diff(flown, psi)) > math.radians(1.0):
                notes.append(f"the glider's own current correction will not fly {math.degrees(psi):.0f} deg "
                             f"(it will fly {math.degrees(flown):.0f})")
        mid_x, mid_y = x + 0.5 * vx * tau, y + 0.5 * vy * tau
        beyond_m, limit_m = waypoint_reach(mid_x - previous[0], mid_y - previous[1], dx, dy, dr_speed, tau,
                                           self.fit.budget_m(first), self.far_waypoints)
        beyond_m, limit_m = float(beyond_m), float(limit_m)
        if limit_m < beyond_m:
            beyond_m = limit_m
            point = (mid_x + beyond_m * dx, mid_y + beyond_m * dy)
            if not math.isfinite(beyond_m) or math.hypot(point[0] - x, point[1] - y) < 2 * g.waypoint_radius_m:
                name = self.fit.limit_name(first)
                self._stop_reason = (f"no waypoint {place + 1} within {name} {self.fit.limit_m(first) / 1000:g} of "
                                     f"{'the fix' if first else f'waypoint {place}'} is more than "
                                     f"{2 * g.waypoint_radius_m:g} m ahead of the glider as it dives")
                return None, "", None
            pulled = (f"waypoint {place + 1} is pulled in to {self.fit.distance_m(previous, point) / 1000:.1f} km "
                      f"from {'the fix' if first else f'waypoint {place}'} ({self.fit.limit_name(first)} "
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

    def _flies_in(self, path: Path) -> bool:
        """Keep this arriving leg as it is (it flies into the target's radius) rather than start station keeping?

        Path tracking never does: it keeps station from the leg that reaches the target.
        """
        return False

    def _turn_leg(self, k, x, y, t, planned):
        """Line control: a leg that reaches the active target goes through it and on toward the next.

        Flying a far heading waypoint would carry the glider hours past the end of the
        line; instead a turn point is the waypoint (`_turn_point`: where the glider's dead
        reckoning will be when it truly is at the target), followed by a heading waypoint
        toward the next target (`_onward`), so the goto_list turns at the target mid-dive.
        None when the target itself is not a waypoint the rules allow here.
        """
        tx, ty = self.targets_xy[self.index]
        previous = planned[-1] if planned else (0.0, 0.0)
        if self.fit.problem(previous, (tx, ty), first=not planned) is not None:
            return None
        nxt = self.mission.next_index(self.index)
        notes = [f"through target {self.index + 1} and on toward target {nxt + 1}"]
        best, aim_note = self._turn_point(x, y, t, previous, nxt, first=not planned)
        turn, onward, flight, path = best.turn, best.onward, best.flight, best.path
        feasible, law_note = best.feasible, best.law_note
        if aim_note:
            notes.append(aim_note)
        problem = self.fit.problem(turn, onward, first=False) or self.fit.track_problem(path.x, path.y)
        points = (turn, onward)
        if problem:
            fitted = self._fitted(len(planned), x, y, t, onward, turn, False, problem, turn, then=(turn,))
            if fitted is None:
                points = (turn,)
                flight, path = self._dive(x, y, t, points, TRAVERSE_ONCE)
                notes.append(f"no onward waypoint fits the safety rules ({problem}): the glider surfaces at the target")
            else:
                points = (turn, fitted[0])
                flight, path = fitted[1], fitted[2]
                notes.append(fitted[3])
        return PlannedDive("turn", points, turn, self.index, feasible, "; ".join(filter(None, (*notes, law_note))),
                     law_note, flight=flight, path=path)

    def _dead_reckoned_line(self, hx, hy):
        """The direction a waypoint goes for the glider to fly unit heading (hx, hy): with its current
        correction on and an estimate, the line its dead reckoning runs along, s·h + the estimate (the
        direction it makes good to the waypoint); the heading itself without. None when its estimate
        beats it head-on (no waypoint makes its correction fly that heading)."""
        g = self.glider
        if not (g.current_correction and self.estimate is not None):
            return hx, hy
        cx, cy = self.estimate
        if g.speed_mps + cx * hx + cy * hy <= 1e-3:
            return None
        vx, vy = g.speed_mps * hx + cx, g.speed_mps * hy + cy
        return vx / math.hypot(vx, vy), vy / math.hypot(vx, vy)

    def _onward(self, turn, nxt, t_turn, t_end):
        """The heading waypoint after the turn point `turn`, reached at `t_turn`: (waypoint, feasible, law note).

        The heading is the flow-cancelling one from the target along the line to the next
        target, in the flow there from the turn to the end of the dive (at least an hour);
        the waypoint goes where the glider's own current correction flies that heading from
        the turn point, as `_heading_waypoint` places a leg's: along its dead-reckoned
        velocity, or along the heading without correction. Placed along the heading alone,
        a glider correcting for the tide of the dive before flew off the line after turning.
        """
        g, tau = self.glider, self.glider.surfacing_interval_s
        tx, ty = self.targets_xy[self.index]
        times = t_turn + np.linspace(0.0, max(t_end - t_turn, 3600.0), 9)
        u, v, _ = self.predict.flow.sample(np.full(9, tx), np.full(9, ty), times)
        psi, feasible, law_note = flow_cancelling_heading(
            (tx, ty), self.targets_xy[nxt], (float(np.mean(u)), float(np.mean(v))), g.speed_mps)
        hx, hy = math.sin(psi), math.cos(psi)
        dx, dy = self._dead_reckoned_line(hx, hy) or (hx, hy)     # saturated: along the heading
        reach = min(WAYPOINT_FACTOR * g.speed_mps * tau + WAYPOINT_MARGIN_M, self.fit.budget_m(False))
        return (turn[0] + reach * dx, turn[1] + reach * dy), feasible, law_note

    def _turn_point(self, x, y, t, previous, nxt, *, first):
        """Where the glider turns: the target, or the point its dead reckoning will be at when it is there.

        The glider achieves a waypoint by its own dead reckoning, which its lagging current
        estimate (the dive before's mean, in a tide that has since turned) sets off by up to
        kilometres over a dive, so turning at the target itself it passed the target and
        flew on past the end of the line for an hour or more, even on a perfect forecast,
        before its belief got there. The turn point is moved to
        where the predicted dead reckoning is when the predicted track passes the target,
        flying on the same heading (then moved along that line for how early or late it is
        achieved). Of that point and the target, and rings of offsets about it when none
        turns passing within half the radius, the one kept is `_best_turn`'s (the target
        itself unless that is more than TURN_TOL_M better).
        """
        tx, ty = self.targets_xy[self.index]
        t_end = t + self.glider.surfacing_interval_s
        half = 0.5 * self.mission.radius_m

        def flown(turns):
            ons = [self._onward(c, nxt, t, t_end) for c in turns]
            flights = self._dives(x, y, t, [[c, on[0]] for c, on in zip(turns, ons)], TRAVERSE_ONCE)
            turned = [flight.achieved[0][0] if flight.achieved else None for flight, _ in flights]
            # where the glider achieves its turn point, the onward heading again in the flow from the turn on
            again = [i for i, when in enumerate(turned) if when is not None]
            for i in again:
                ons[i] = self._onward(turns[i], nxt, turned[i], t_end)
            for i, dive in zip(again, self._dives(x, y, t, [[turns[i], ons[i][0]] for i in again], TRAVERSE_ONCE)
                               if again else ()):
                flights[i] = dive
            return [_Turn(c, on[0], on[1], on[2], flight, path, when,
                          float(np.min(np.hypot(path.x - tx, path.y - ty))), self._off_line_rms(path))
                    for c, on, (flight, path), when in zip(turns, ons, flights, turned)]

        [plain] = flown([(tx, ty)])
        tried = [plain]
        # Flying on past the target on the same heading (a waypoint beyond it, on the line its belief runs
        # along), where is its belief as it passes the target? A turn point there is on that same line, so
        # the glider steers the same heading until it achieves it.
        ux, uy = tx - x, ty - y
        norm = math.hypot(ux, uy)
        if norm > self.glider.waypoint_radius_m:
            ux, uy = ux / norm, uy / norm
            reach = WAYPOINT_FACTOR * self.glider.speed_mps * self.glider.surfacing_interval_s + WAYPOINT_MARGIN_M
            flight, path = self._dive(x, y, t, [(tx + reach * ux, ty + reach * uy)], TRAVERSE_ONCE)
            i = int(np.argmin(np.hypot(path.x - tx, path.y - ty)))
            bx, by = dead_reckoned(flight, (x, y, t), self.estimate)
            point = (float(bx[i]), float(by[i]))
            for _ in range(TURN_ITERATIONS):
                if self.fit.problem(previous, point, first=first) is not None:
                    break
                [turn] = flown([point])
                tried.append(turn)
                if turn.turned is None:
                    break
                # achieved a little early or late (its radius, the heading's swing): move it along its line
                # by the belief's distance for the position's miss there
                j = int(np.searchsorted(turn.flight.times, turn.turned))
                miss = (tx - turn.path.x[j]) * ux + (ty - turn.path.y[j]) * uy
                if abs(miss) < TURN_TOL_M:
                    break
                bx, by = dead_reckoned(turn.flight, (x, y, t), self.estimate)
                believed = (bx[j] - bx[0]) * ux + (by[j] - by[0]) * uy
                moved = (turn.path.x[j] - turn.path.x[0]) * ux + (turn.path.y[j] - turn.path.y[0]) * uy
                ratio = float(np.clip(believed / moved, 0.1, 10.0)) if moved > 1.0 else 1.0
                point = (point[0] + miss * ratio * ux, point[1] + miss * ratio * uy)
        if plain.turned is not None:   # and the target moved by how far from it the glider turns there
            j = int(np.searchsorted(plain.flight.times, plain.turned))
            point = (2 * tx - plain.path.x[j], 2 * ty - plain.path.y[j])
            if self.fit.problem(previous, point, first=first) is None:
                tried += flown([point])
        if not any(c.turned is not None and c.closest <= half for c in tried):
            # about the closest turn point the glider achieves: rings about one it never achieves find the
            # same (`amp0.25x-wrongres`' line, 46 h: about the target itself, none of 16 turned)
            centre = min([c for c in tried if c.turned is not None] or tried, key=lambda c: c.closest).turn
            tried += flown([c for c in ring_points(*centre, TURN_RINGS_M)
                            if self.fit.problem(previous, c, first=first) is None])
        best = _best_turn(tried, half, self.mission.radius_m)
        if best.turned is not None and best.closest > half:
            # none turns passing within half the radius: move the best turn point by the whole miss, from where
            # the glider truly is when it turns to the target (its belief lags across the line as well as along)
            turn = best
            for _ in range(TURN_ITERATIONS):
                j = int(np.searchsorted(turn.flight.times, turn.turned))
                point = (turn.turn[0] + tx - turn.path.x[j], turn.turn[1] + ty - turn.path.y[j])
                if self.fit.problem(previous, point, first=first) is not None:
                    break
                [turn] = flown([point])
                tried.append(turn)
                if turn.turned is None or turn.closest <= half:
                    break
            best = _best_turn(tried, half, self.mission.radius_m)
        if plain.turned is not None and plain.closest <= half and plain.off_line_m <= best.off_line_m + TURN_TOL_M:
            best = plain    # the target itself unless a turn point is clearly better
        if best is plain:
            return plain, None
        offset = math.hypot(best.turn[0] - tx, best.turn[1] - ty)
        return best, (f"turning {offset:.0f} m off the target, where the glider's dead reckoning will be when it is "
                      f"there (predicted closest approach {best.closest:.0f} m, {best.off_line_m:.0f} m RMS off the "
                      f"line; at the target {plain.closest:.0f} m and {plain.off_line_m:.0f} m)")

    def _off_line_rms(self, path: Path) -> float:
        """RMS distance of a predicted path from the mission's line (every leg of it, looped)."""
        d = distance_to_polyline(path.x, path.y, self.targets_xy, closed=True)
        return float(np.sqrt(np.mean(d * d)))

    def _station_leg(self, k, x, y, t, planned, *, choose_offset: bool, in_file: bool):
        """Station keeping: circle the best aim point; None if no candidate point fits the rules (in the file).

        The best is the one whose predicted dive stays nearest the target on average, except
        that a glider getting there (`getting_there`: not yet on station) that dives outside the
        target's radius wants the time to it first: the aim points predicted to come within it
        soonest (within ARRIVAL_TIE_S; one that does not, at the dive's end plus the distance
        left at its speed) go first. Aiming up-tide of the target for the lowest mean distance,
        a glider a few kilometres out passes it just outside the radius and comes in a dive
        later than naive, which heads at it. On station the glider's excursions out of the radius are the tide's,
        and the mean distance is what counts.
        """
        tx, ty = self.targets_xy[self.index]
        candidates = [(tx, ty)]
        if choose_offset:
            candidates += ring_points(tx, ty, STATION_RINGS_M)
        previous = planned[-1] if planned else (0.0, 0.0)
        if in_file:
            candidates = [c for c in candidates if self.fit.problem(previous, c, first=not planned) is None]
        scored = []
        for (wx, wy), (flight, path) in zip(candidates, self._dives(x, y, t, [[c] for c in candidates], LOOP)):
            if in_file and self.fit.track_problem(path.x, path.y) is not None:
                continue
            d = np.hypot(path.x - tx, path.y - ty)
            inside = np.flatnonzero(d <= self.mission.radius_m)
            # when it gets there: within the radius, else the dive's end and the distance left at its speed
            entry = (float(path.t[inside[0]]) if inside.size else
                     float(path.t[-1]) + max(float(d[-1]) - self.mission.radius_m, 0.0) / self.glider.speed_mps)
            scored.append((entry, float(np.mean(d)), (wx, wy), flight, path))   # mean: time-averaged distance
        if not scored:
            return None
        arriving = self.getting_there and math.hypot(x - tx, y - ty) > self.mission.radius_m
        if arriving:
            soonest = min(s[0] for s in scored)
            scored = [s for s in scored if s[0] <= soonest + ARRIVAL_TIE_S]
        entry, cost, waypoint, flight, path = min(scored, key=lambda s: s[1])
        offset = math.hypot(waypoint[0] - tx, waypoint[1] - ty)
        soon = f"getting there: at the target in about {(entry - t) / 3600.0:.1f} h, " if arriving else ""
        note = (f"station keeping: aiming {offset:.0f} m off the target against the predicted flow "
                f"({soon}predicted mean distance {cost:.0f} m)" if offset > 0 else
                f"station keeping at the target ({soon}predicted mean distance {cost:.0f} m)")
        return PlannedDive("station", (waypoint,), waypoint, self.index, True, note, flight=flight, path=path)


def _best_turn(tried: list[_Turn], half_m: float, radius_m: float) -> _Turn:
    """The turn point kept: of those the glider is predicted to achieve this dive, the one staying closest to the
    line (RMS) among those passing within half the radius of the target, else within the radius, else the one
    passing closest (of any tried when none is achieved).

    A turn point never achieved flies the glider on past the end of the line for the rest of the dive, however
    close it passes the target: kept for its closest pass over one the glider turns at, it flew the glider
    kilometres past the end (README, "Never worse than naive?": `residual-0.10-E`'s line).
    """
    turning = [c for c in tried if c.turned is not None]
    for within in (half_m, radius_m):
        passing = [c for c in turning if c.closest <= within]
        if passing:
            return min(passing, key=lambda c: c.off_line_m)
    return min(turning or tried, key=lambda c: c.closest)
