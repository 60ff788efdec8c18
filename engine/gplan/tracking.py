"""Path tracking planners: the waypoints for the next day, and where the glider will surface.

Both planners predict the same schedule from a fix: the glider drifts at the
surface for `surface_time_s`, dives for `surfacing_interval_s`, surfaces and
drifts again, and so on while the next dive would start inside the horizon
(24 h / 4 h 12 min gives 6 legs; never more than 8, the goto file's limit).
Every leg is predicted as the glider will fly it (see `engine.gplan.predict`):
for the next dive with the current estimate it reported (`glider_current`, or
none), for later dives with what it will have measured, the flow averaged along
the predicted dive before.

`plan_genios` gives each leg one waypoint that makes the glider fly the flow-
cancelling heading toward the active target (NAVIGATION.md section 2), the
heading found with the flow averaged along the leg's own predicted path
(iterated until the heading the glider is predicted to fly is the one the flow
it meets calls for: in uniform flow that is Zermelo's heading, in a tide the
heading that ends the leg on the line to the target). The waypoint lies along that heading beyond the predicted dive's
DR midpoint (with current correction on: on the line the glider will make good
by its own estimate), 1.5 x the dive's dead-reckoned distance + 1 km from the
dive position, so the glider never achieves it before surfacing; it is cut when
needed so that consecutive waypoints, and the first from the fix, stay within
29.5 km (the 30 km leg limit less a margin). If a current carries the glider so
far (over 2 m/s or so) that such a waypoint would be achieved mid-dive, the list
stops there with a warning: a shorter file within the limit beats a longer one
the safety check refuses, and the engine re-plans at the next surfacing.

Legs after the first assume GENIoS uploads the next plan at each surfacing (it
does). A glider that gets no new file keeps steering for waypoint 1 until it
achieves it, then for waypoint 2, and so on: roughly the plan, lagging.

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

`plan_naive` is the pilot without flow information: the targets themselves as
waypoints (active target first), as the goto_list will fly them.

Line control, once a leg would reach the active target: the target itself becomes
that leg's waypoint, followed by a heading waypoint toward the next target, so
the glider turns at the end of the line mid-dive instead of flying on past it.

Line control switches to the next target when the predicted track comes within
`Mission.radius_m` of the active one; `Plan.target_index` is the target active
at the predicted next surfacing (the engine passes it back with the next fix).
"""
from __future__ import annotations

import math

import numpy as np

from engine.flow.base import FlowField, FlowStatus
from engine.geo import LocalFrame, distance_m
from engine.gplan.heading import flow_cancelling_heading
from engine.gplan.model import GliderModel, Leg, Mission, Plan
from engine.gplan.predict import (
    FlowProbe, Path, mean_heading_deg, rk4_path, rk4_path_stepwise, steer, step_count,
)

MAX_WAYPOINTS = 8
MAX_LEG_M = 30_000.0
LEG_BUDGET_M = MAX_LEG_M - 500.0
WAYPOINT_FACTOR = 1.5
WAYPOINT_MARGIN_M = 1000.0
HEADING_TOL_M = 10.0      # stop iterating once the heading moves the leg's end by less than this
MAX_HEADING_ITERATIONS = 6
MAX_DT_S = 60.0
INTEGRATORS = {"sweeps": rk4_path, "stepwise": rk4_path_stepwise}
# Station-keeping aim points tried for the next dive: the target, and rings of offsets around it.
STATION_RINGS_M = (300.0, 700.0, 1500.0, 3000.0)
STATION_DIRECTIONS = 8
# num_legs_to_run for the goto file. A list of far heading waypoints is flown once: a glider
# that hears nothing new for a whole horizon then surfaces and calls, instead of flying back
# to a day-old first waypoint. A station point (or the naive targets) is looped, so the
# goto_list keeps circling it (or shuttling between the targets).
TRAVERSE_ONCE, LOOP = -2, -1


def plan_genios(fix: tuple[float, float], fix_time_s: float, mission: Mission, target_index: int,
                glider: GliderModel, flow: FlowField, horizon_s: float = 24 * 3600,
                glider_current: tuple[float, float] | None = None, *, dt_s: float = MAX_DT_S,
                integrator: str = "sweeps") -> Plan:
    """Flow-cancelling waypoints for the next `horizon_s` from a fix, and the predicted surfacing.

    `glider_current` is the glider's own depth-averaged current estimate (m_water_vx/vy),
    used only to model how it aims off when `glider.current_correction` is on.
    `integrator` "stepwise" runs the plain one-step-at-a-time RK4 (same answer, slower).
    """
    return _Planner("genios", fix, fix_time_s, mission, target_index, glider, flow, horizon_s,
                    glider_current, dt_s, integrator).run()


def plan_naive(fix: tuple[float, float], fix_time_s: float, mission: Mission, target_index: int,
               glider: GliderModel, horizon_s: float = 24 * 3600, *, flow: FlowField | None = None,
               glider_current: tuple[float, float] | None = None, dt_s: float = MAX_DT_S,
               integrator: str = "sweeps") -> Plan:
    """Aim straight at the target, no flow knowledge: the baseline.

    The waypoints never depend on the flow. The prediction uses still water
    (what that pilot expects) unless `flow` is given, e.g. to see what the naive
    waypoints would really do.
    """
    return _Planner("naive", fix, fix_time_s, mission, target_index, glider, flow, horizon_s,
                    glider_current, dt_s, integrator).run()


def _angle_diff(a: float, b: float) -> float:
    return (a - b + math.pi) % math.tau - math.pi


class _Planner:
    """One planning call's working state (the public functions are pure; this never outlives them)."""

    def __init__(self, controller, fix, fix_time_s, mission, target_index, glider, flow, horizon_s,
                 glider_current, dt_s, integrator):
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
        self.index = target_index
        self.frame = LocalFrame(*self.fix)
        self.probe = FlowProbe(flow, self.frame)
        self.integrate = INTEGRATORS[integrator]
        self.targets_xy = [tuple(map(float, self.frame.to_xy(lat, lon))) for lat, lon in mission.targets]
        self.warnings: list[str] = []
        self.estimate = self._first_estimate(glider_current)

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
        g = self.glider
        cycle = g.surfacing_interval_s + g.surface_time_s
        wanted = max(1, math.ceil((self.horizon_s - g.surface_time_s) / cycle))
        if wanted > MAX_WAYPOINTS:
            self.warnings.append(f"the horizon needs {wanted} legs; planned the first {MAX_WAYPOINTS} "
                                 f"(the goto file holds at most {MAX_WAYPOINTS} waypoints)")
        return min(wanted, MAX_WAYPOINTS)

    def run(self) -> Plan:
        g = self.glider
        x, y, t = 0.0, 0.0, self.fix_time_s
        legs: list[Leg] = []
        waypoints_xy: list[tuple[float, float]] = []
        naive_index = 0
        self.index = self._advance_targets(np.zeros(1), np.zeros(1))  # already there at the fix?
        surfacing, index_at_surfacing = None, self.index
        naive_list = self._naive_waypoints() if self.controller == "naive" else None
        count = self.leg_count()
        station_from = None  # index of the first station-keeping leg, if any
        station_file_len = 0
        for k in range(count):
            drift = self._fly(x, y, t, g.surface_time_s, None)
            x, y = drift.end
            self.index = self._advance_targets(drift.x[1:], drift.y[1:])
            t += g.surface_time_s
            target_index = self.index
            if naive_list is None and station_from is not None:
                leg = self._station_leg(k, x, y, t, choose_offset=False)
            elif naive_list is None:
                leg = self._genios_leg(k, x, y, t, waypoints_xy[-1] if waypoints_xy else (0.0, 0.0))
                if leg is not None and self._arrives(leg["path"]):
                    if self.mission.kind == "virtual_mooring":
                        leg = self._station_leg(k, x, y, t, choose_offset=(k == 0))
                        station_from = k
                    else:
                        leg = self._turn_leg(x, y, t)
                if leg is None:
                    self.warnings.append(
                        f"planned {k} of {count} legs: the current carries the glider so far that a waypoint "
                        f"{k + 1} within {MAX_LEG_M / 1000:g} km of waypoint {k} would be reached mid-dive")
                    break
            else:
                leg = self._naive_leg(x, y, t, naive_list, naive_index)
                naive_index = leg["steering"].final_index
            path = leg["path"]
            self._flow_warnings(k, drift, path)
            self.index = self._advance_targets(path.x[1:], path.y[1:])
            waypoints_xy.append(leg["waypoint"])
            waypoints_xy.extend(leg.get("then", ()))
            if station_from == k:
                station_file_len = len(waypoints_xy)
            end = path.end
            legs.append(Leg(
                start_time_s=t, end_time_s=t + path.duration_s,
                start=self._latlon(x, y), end=self._latlon(*end),
                heading_deg=mean_heading_deg(leg["steering"].headings_rad),
                waypoint=self._latlon(*leg["waypoint"]), target_index=target_index,
                feasible=leg["feasible"], note=leg["note"],
            ))
            if not leg["feasible"]:
                self.warnings.append(f"leg {k + 1}: {leg['law_note']}")
            x, y = end
            t += path.duration_s
            self.estimate = path.mean_flow()  # what the glider will measure over this dive
            if k == 0:
                surfacing, index_at_surfacing = (*self._latlon(x, y), t), self.index
        if naive_list:
            file_waypoints = tuple(self._latlon(*w) for w in naive_list)
            legs_to_run = LOOP
        elif station_from == 0:
            file_waypoints, legs_to_run = (legs[0].waypoint,), LOOP
        else:
            last = len(waypoints_xy) if station_from is None else station_file_len
            # A turn adds a waypoint; what falls beyond the file's 8 is the far end of the forecast.
            file_waypoints = tuple(self._latlon(*w) for w in waypoints_xy[:min(last, MAX_WAYPOINTS)])
            legs_to_run = TRAVERSE_ONCE
        self._distance_warnings(file_waypoints)
        return Plan(controller=self.controller, waypoints=file_waypoints, num_legs_to_run=legs_to_run,
                    legs=tuple(legs),
                    predicted_surfacing=surfacing, target_index=index_at_surfacing,
                    warnings=tuple(dict.fromkeys(self.warnings)))

    # --- flying ------------------------------------------------------------------------------

    def _fly(self, x, y, t, duration_s, headings) -> Path:
        if duration_s <= 0:
            return Path(np.array([x]), np.array([y]), np.array([t]), 0.0, 0.0, 0, 0.0)
        n = step_count(duration_s, self.dt_s)
        h = duration_s / n
        if headings is None:
            wx = wy = np.zeros(n)
        else:
            wx = self.glider.speed_mps * np.sin(headings)
            wy = self.glider.speed_mps * np.cos(headings)
        return self.integrate(self.probe, x, y, t, h, wx, wy)

    def _dive(self, x, y, t, waypoints_xy, index):
        g = self.glider
        n = step_count(g.surfacing_interval_s, self.dt_s)
        steering = steer((x, y), waypoints_xy, index, n, g.surfacing_interval_s / n, g.speed_mps,
                         g.waypoint_radius_m, self.estimate, g.current_correction)
        return steering, self._fly(x, y, t, g.surfacing_interval_s, steering.headings_rad)

    # --- the GENIoS leg ----------------------------------------------------------------------

    def _genios_leg(self, k, x, y, t, previous_waypoint):
        g = self.glider
        target = self.targets_xy[self.index]
        # first guess of the leg's mean flow: the flow here over the leg's hours
        times = t + np.linspace(0.0, g.surfacing_interval_s, 9)
        u, v, _ = self.probe.sample(np.full(9, x), np.full(9, y), times)
        command = flow_cancelling_heading((x, y), target, (float(np.mean(u)), float(np.mean(v))), g.speed_mps)[0]
        for _ in range(MAX_HEADING_ITERATIONS):
            waypoint, note = self._heading_waypoint(k, x, y, command, previous_waypoint)
            if waypoint is None:
                return None
            steering, path = self._dive(x, y, t, [waypoint], 0)
            # the heading the flow met along this very path calls for, against what was flown
            wanted, feasible, law_note = flow_cancelling_heading((x, y), target, path.mean_flow(), g.speed_mps)
            error = _angle_diff(wanted, math.atan2(path.water_x, path.water_y))
            if abs(error) * g.speed_mps * g.surfacing_interval_s < HEADING_TOL_M:
                break
            command += error
        if note:
            self.warnings.append(f"leg {k + 1}: {note}")
        notes = [n for n in (law_note, note) if n]
        if math.hypot(target[0] - x, target[1] - y) <= self.mission.radius_m:
            notes.insert(0, f"within {self.mission.radius_m:g} m of the target: station keeping")
        return dict(waypoint=waypoint, steering=steering, path=path, feasible=feasible, law_note=law_note,
                    note="; ".join(notes))

    def _heading_waypoint(self, k, x, y, psi, previous_waypoint):
        """The waypoint that makes the glider fly heading `psi` from (x, y), and a note if constrained.

        Its dead reckoning moves at v = s·(sin psi, cos psi) + its estimate. With current
        correction it makes good the direction to the waypoint, so the waypoint goes on
        that line; without, it points at the waypoint from its DR position, so the
        waypoint goes along psi beyond the dive's DR midpoint (the heading then swings
        symmetrically about psi, and the iteration in `_genios_leg` absorbs the rest).
        None when no waypoint can be within the leg limit of the previous one.
        """
        g, tau = self.glider, self.glider.surfacing_interval_s
        hx, hy = math.sin(psi), math.cos(psi)
        cx, cy = self.estimate if self.estimate is not None else (0.0, 0.0)
        vx, vy = g.speed_mps * hx + cx, g.speed_mps * hy + cy
        dr_speed = math.hypot(vx, vy)
        note = ""
        dx, dy = hx, hy
        if g.current_correction and self.estimate is not None:
            if dr_speed > 1e-3:
                dx, dy = vx / dr_speed, vy / dr_speed
            flown = flow_cancelling_heading((0.0, 0.0), (dx, dy), self.estimate, g.speed_mps)[0]
            if abs(_angle_diff(flown, psi)) > math.radians(1.0):
                note = (f"the glider's own current correction will not fly {math.degrees(psi):.0f} deg "
                        f"(it will fly {math.degrees(flown):.0f})")
        mid_x, mid_y = x + 0.5 * vx * tau, y + 0.5 * vy * tau
        beyond_m = (WAYPOINT_FACTOR - 0.5) * dr_speed * tau + WAYPOINT_MARGIN_M
        # the farthest point mid + b·d within the budget of the previous waypoint: |a + b·d| = budget
        ax, ay = mid_x - previous_waypoint[0], mid_y - previous_waypoint[1]
        ad = ax * dx + ay * dy
        disc = ad * ad - (ax * ax + ay * ay) + LEG_BUDGET_M ** 2
        limit_m = -ad + math.sqrt(disc) if disc >= 0 else -math.inf
        if limit_m < beyond_m:
            reached = limit_m < 0.5 * dr_speed * tau + g.waypoint_radius_m + 100.0
            if reached and k > 0:
                return None, ""   # a waypoint the glider achieves mid-dive sets no heading
            beyond_m = max(limit_m, 1.0 - 0.5 * dr_speed * tau)
            if reached:
                note = "; ".join(filter(None, (note, (
                    f"waypoint 1 had to come in to stay within {MAX_LEG_M / 1000:g} km of the fix: "
                    f"the glider may achieve it before surfacing"))))
        return (mid_x + beyond_m * dx, mid_y + beyond_m * dy), note

    # --- arriving: station keeping (virtual mooring), turning (line control) ----------------------

    def _arrives(self, path: Path) -> bool:
        """Would this leg reach the target, or fly through and past it?"""
        tx, ty = self.targets_xy[self.index]
        d = np.hypot(path.x - tx, path.y - ty)
        closest, r = int(np.argmin(d)), self.mission.radius_m
        passes_by = 0 < closest < len(d) - 1 and d[closest] < min(d[0], d[-1]) - r
        return bool(d[closest] <= r or passes_by)

    def _turn_leg(self, x, y, t):
        """Line control: a leg that reaches the active target goes through it and on toward the next.

        Flying a far heading waypoint would carry the glider hours past the end of the
        line; instead the target itself is the waypoint, followed by a heading waypoint
        toward the next target, so the goto_list turns at the target mid-dive.
        """
        g = self.glider
        tx, ty = self.targets_xy[self.index]
        nxt = self.mission.next_index(self.index)
        times = t + np.linspace(0.0, g.surfacing_interval_s, 9)
        u, v, _ = self.probe.sample(np.full(9, tx), np.full(9, ty), times)
        psi, feasible, law_note = flow_cancelling_heading(
            (tx, ty), self.targets_xy[nxt], (float(np.mean(u)), float(np.mean(v))), g.speed_mps)
        reach = WAYPOINT_FACTOR * g.speed_mps * g.surfacing_interval_s + WAYPOINT_MARGIN_M
        onward = (tx + reach * math.sin(psi), ty + reach * math.cos(psi))
        steering, path = self._dive(x, y, t, [(tx, ty), onward], 0)
        note = f"through target {self.index + 1} and on toward target {nxt + 1}"
        return dict(waypoint=(tx, ty), then=(onward,), steering=steering, path=path, feasible=feasible,
                    law_note=law_note, note="; ".join(filter(None, (note, law_note))))

    def _station_leg(self, k, x, y, t, *, choose_offset: bool):
        tx, ty = self.targets_xy[self.index]
        candidates = [(tx, ty)]
        if choose_offset:
            angles = np.arange(STATION_DIRECTIONS) * (math.tau / STATION_DIRECTIONS)
            candidates += [(tx + r * math.sin(a), ty + r * math.cos(a)) for r in STATION_RINGS_M for a in angles]
        best = None
        for wx, wy in candidates:
            steering, path = self._dive(x, y, t, [(wx, wy)], 0)
            cost = float(np.mean(np.hypot(path.x - tx, path.y - ty)))  # time-averaged distance
            if best is None or cost < best[0]:
                best = (cost, (wx, wy), steering, path)
        cost, waypoint, steering, path = best
        offset = math.hypot(waypoint[0] - tx, waypoint[1] - ty)
        note = (f"station keeping: aiming {offset:.0f} m off the target against the predicted flow "
                f"(predicted mean distance {cost:.0f} m)" if offset > 0 else
                f"station keeping at the target (predicted mean distance {cost:.0f} m)")
        return dict(waypoint=waypoint, steering=steering, path=path, feasible=True, law_note="", note=note)

    # --- the naive leg -----------------------------------------------------------------------

    def _naive_waypoints(self):
        n = len(self.targets_xy)
        return [self.targets_xy[(self.index + i) % n] for i in range(n)] if self.mission.kind == "line_control" \
            else [self.targets_xy[self.index]]

    def _naive_leg(self, x, y, t, waypoints_xy, index):
        steering, path = self._dive(x, y, t, waypoints_xy, index)
        feasible, note = True, ""
        if self.probe.flow is not None:  # only to tell the pilot what the flow did to the naive glider
            target = self.targets_xy[self.index]
            if math.hypot(target[0] - x, target[1] - y) > 1.0:
                _, feasible, note = flow_cancelling_heading((x, y), target, path.mean_flow(), self.glider.speed_mps)
        return dict(waypoint=waypoints_xy[index], steering=steering, path=path, feasible=feasible, law_note=note,
                    note=note)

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
        steps = len(drift.t) - 1 + len(dive.t) - 1
        fraction = (drift.not_ok_fraction * (len(drift.t) - 1) + dive.not_ok_fraction * (len(dive.t) - 1)) / steps
        what = "outside the flow field" if worst == FlowStatus.OUTSIDE else "without flow data"
        self.warnings.append(f"leg {k + 1}: {fraction:.0%} of the predicted track is {what}; "
                             "the flow there was taken as zero")

    def _distance_warnings(self, waypoints) -> None:
        points = [self.fix, *waypoints]
        for i, (a, b) in enumerate(zip(points, points[1:])):
            d = float(distance_m(a[0], a[1], b[0], b[1]))
            if d >= MAX_LEG_M:
                what = "the fix to waypoint 1" if i == 0 else f"waypoint {i} to waypoint {i + 1}"
                self.warnings.append(f"{what} is {d / 1000:.1f} km: more than the {MAX_LEG_M / 1000:g} km leg limit")

    def _latlon(self, x, y) -> tuple[float, float]:
        lat, lon = self.frame.to_latlon(x, y)
        return float(lat), float(lon)
