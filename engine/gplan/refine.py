"""Refining a grid route: the glider's own headings, one per dive, optimised in continuous space.

Where the grid route loses time against the optimum (README, "Path planning"): its headings
are the grid's (32, or the straight shortcuts between grid points), and its edge costs spread the glider's speed evenly over the surfacing cycle
(s x dive / (dive + surface)) where the glider really dives at full speed for 4 h and then
drifts for 12 min; the tracker flying the route then inherits both. The refinement takes
the route as its first guess and optimises what the glider can really be told: one
through-water heading per dive (a far waypoint along a heading flown by dead reckoning
without current correction is a constant heading), on the glider's real schedule (drift
with the flow at the surface, dive at its speed), through the same time-varying flow.

The method (Pontryagin's minimum principle for a piecewise-constant control). Along a
track the costate of the arrival time obeys λ' = −(∂f/∂x)ᵀ λ backward from its direction at
the arrival, and the heading that minimises ∫ λ·ĥ over dive k (ĥ = −Λ_k / |Λ_k|, Λ_k = ∫ λ
over the dive) is each dive's best. The costate is linear in its terminal value, so the
terminal direction whose headings best fit the first guess is found from two backward
integrations; a fan of FAN_RAYS directions within 3° of it is then flown at once, each
direction's headings and track iterated together SWEEPS times (the costate depends on the
track only through the flow's gradients along it), and the fan is narrowed around its best
FAN_ROUNDS times (around the closest approach while none arrives); then again from a 1° fan
(FAN_WIDTHS_DEG: the narrowing is greedy, the two find different basins). Every candidate is flown in
full and judged by its arrival, the best is kept only if it arrives sooner than the first
guess, and a candidate that leaves the grid's usable cells or the areas (land, outside the
operating area or the forecast, an exclusion area) is refused.

The flight is integrated with the trapezoidal rule at steps of at most STEP_S, solved by
fixed-point (Picard) iteration over the whole track at once: one flow call per iteration for
every node of every candidate, instead of thousands of calls of one point (the flow's cost
is per call). It is checked against the engine's glider model (RK4 at 60 s) by the arrival
the glider model predicts flying the refined route (engine.gplan.route.predict_arrival).

What is flown is what the glider model will fly. The steering (`Steering`): with its current
correction off the glider points at each dive's far waypoint from its dead reckoning, which
carries its estimate of the flow met over the dive before, so its heading swings over the dive
(`engine.glider.many_dives`); the optimised heading is the waypoint's direction. The metric: the
route's frame about the start counts a metre east as the start parallel's, while the glider model
flies each dive in a frame about its own fix, so eastward motion is scaled by the frame's
`LocalFrame.east_scale`. Without either, the eddy's refined route promised a quarter of a
percent sooner than the glider model flying it; with both they agree (README, Path planning).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from engine.glider.many_dives import water_displacement
from engine.gplan.tracking import waypoint_reach

STEP_S = 600.0          # trapezoidal steps of at most this (the flow's scales: hours and kilometres)
PICARD_TOL_M = 0.2      # the fixed-point iteration stops when no node moves more than this
PICARD_MAX = 80
SWING_TOL_M = 2.0       # the glider's swinging headings are flown again while the track still moves this much
GRAD_M = 50.0           # flow gradients by central differences over this
FAN_WIDTHS_DEG = (3.0, 1.0)   # the terminal costate directions tried: within each of these of the first guess's ...
FAN_RAYS = 17           # ... this many at a time ...
FAN_ROUNDS = 5          # ... narrowed around the best this many times
SWEEPS = 4              # headings and track iterated together this many times per direction
CAP_FACTOR = 1.25       # the flight is integrated to this x the first guess's time (+ 2 cycles)


@dataclass
class Refined:
    """The refined headings' flight: dive-by-dive points (x, y, t), the arrival, the first guess's."""

    points: list                 # (x, y, t) at the start, every dive's start and end, and the arrival
    headings: np.ndarray         # through-water heading of each dive flown (rad clockwise from north)
    arrival_s: float
    first_guess_s: float
    rounds: int                  # fan rounds flown


@dataclass(frozen=True)
class Steering:
    """How the glider will really steer each dive, when that is not a constant heading.

    With its current correction off, route tracking gives each dive a far waypoint along the
    heading wanted (`engine.gplan.tracking.waypoint_reach`, FAR_SHARE of the way to the
    distance limit of the fix) and the glider points at it from its dead reckoning, which
    carries its current estimate (the flow it met over the dive before): its heading swings
    over the dive. The optimised heading is then the one it is commanded (the waypoint's
    direction), and the flight is the glider's (`engine.glider.many_dives`).
    """

    budget_m: float                          # waypoint 1 within this of the fix (RuleFit.budget_m(first=True))
    estimate: tuple[float, float] | None     # the glider's current estimate as it makes its first dive
    max_dt_s: float = 60.0                   # the glider model's steps (engine.glider.integrate.MAX_DT_S)


class Schedule:
    """The glider's time nodes: each cycle a drift of surface_time_s, then a dive of surfacing_interval_s."""

    def __init__(self, t0: float, until: float, surface_s: float, dive_s: float):
        cycle = surface_s + dive_s
        cycles = max(1, math.ceil((until - t0) / cycle))
        ns = max(1, math.ceil(surface_s / STEP_S)) if surface_s > 0 else 0
        nd = max(1, math.ceil(dive_s / STEP_S))
        per = np.concatenate([np.linspace(0.0, surface_s, ns + 1)[:-1] if ns else np.zeros(0),
                              surface_s + np.linspace(0.0, dive_s, nd + 1)[:-1]])
        self.t = np.append((t0 + cycle * np.arange(cycles)[:, None] + per[None, :]).ravel(), t0 + cycle * cycles)
        self.dt = np.diff(self.t)
        step_in_cycle = np.tile(np.arange(ns + nd), cycles)
        self.diving = step_in_cycle >= ns          # per step
        self.dive_of = np.repeat(np.arange(cycles), ns + nd)   # per step: its cycle
        self.cycles = cycles
        self.dive_start = ns + (ns + nd) * np.arange(cycles)   # node index where each dive starts
        self.dive_end = self.dive_start + nd


class Refiner:
    """The headings of one route, refined (see the module's docstring)."""

    def __init__(self, flow, usable_at, glider, t0: float, t_end: float, target_xy, radius_m: float,
                 steering: Steering | None = None):
        self.flow, self.usable_at, self.glider = flow, usable_at, glider
        # a constant heading per dive is exact with the glider's own current correction on (its dead
        # reckoning then moves straight along its line of sight): the swing is modelled only without it
        self.steering = None if glider.current_correction else steering
        self._flown = None
        self.t0, self.t_end = float(t0), float(t_end)
        self.tx, self.ty = (float(v) for v in target_xy)
        self.radius = float(radius_m)
        self.calls = 0

    def refine(self, route_xyt, widths=FAN_WIDTHS_DEG) -> Refined | None:
        """Refined headings from a route's (x, y, t) points (the first at the start, the last on the target).

        `widths`: the fans narrowed (FAN_WIDTHS_DEG; a route already refined from the fix before
        needs only the narrow one).
        """
        rx, ry, rt = (np.asarray(a, dtype=float) for a in route_xyt)
        g = self.glider
        cycle = g.surface_time_s + g.surfacing_interval_s
        until = min(self.t_end, self.t0 + CAP_FACTOR * (rt[-1] - self.t0) + 2 * cycle)
        self.sch = sch = Schedule(self.t0, until, g.surface_time_s, g.surfacing_interval_s)
        theta, x, y = self._first_guess(rx, ry, rt)
        arr, ks = self._arrival(x[None], y[None])
        first = float(arr[0])
        # its headings are the route's, then flown as the glider flies (its swing, the sphere's east metres):
        # after dozens of dives that can pass the target a little outside its circle (the eddy's does) and
        # come in only a day later, drifting about it; the extremals then start from where it passes the
        # target, as the fan's do
        self.pass_by = rt[-1] + cycle
        end = self._ends(arr, ks, x[None], y[None])[0]
        if end <= sch.dive_start[0] or not self._clear(x[None], y[None], np.array([end - 1]))[0]:
            return None      # arrives before the first dive (nothing to steer), or through unusable cells
        best = (first, theta, x, y, int(ks[0]))
        fitted = self._fitted_direction(theta, x, y, end)
        rounds = 0
        # narrowing is greedy (each round keeps the best ray's neighbourhood), and the best ray of a
        # wide fan need not lie in the best basin: on the eddy the narrow fan finds the sooner one, on
        # the strong jet the wide fan does
        for width in widths:
            centre, half = fitted, math.radians(width)
            for _ in range(FAN_ROUNDS):
                rounds += 1
                psi = centre + np.linspace(-half, half, FAN_RAYS)
                th, cx, cy, arr, ks, miss = self._extremals(psi, theta, x, y)
                arr = np.where(self._clear(cx, cy, ks), arr, np.inf)
                j = int(np.argmin(arr)) if np.isfinite(arr).any() else int(np.argmin(miss))
                if arr[j] < best[0]:
                    best = (float(arr[j]), th[j], cx[j], cy[j], int(ks[j]))
                centre = float(psi[j])
                half = 2.0 * half / (FAN_RAYS - 1)
        t_best, theta, x, y, k = best
        if not math.isfinite(t_best):
            return None      # neither the first guess nor any extremal arrives
        return Refined(self._points(x, y, t_best, k), theta, t_best, first, rounds)

    def _ends(self, arr, ks, x, y):
        """Where each track's (rows) costate starts: its arrival, or where it passes the target when it
        arrives later than `pass_by` or not at all."""
        return np.where((ks >= 0) & (arr <= self.pass_by), ks + 1, self._closest_pass(x, y)[0])

    def _closest_pass(self, x, y):
        """(node, distance) nearest the target of each track (rows) by `pass_by` (the route's arrival and a
        cycle): where a track that just misses the circle passes it, not where it drifts about it later."""
        d = np.where(self.sch.t <= self.pass_by, np.hypot(x - self.tx, y - self.ty), np.inf)
        k = np.argmin(d, axis=1)
        return k, d[np.arange(d.shape[0]), k]

    def _fitted_direction(self, theta, x, y, end) -> float:
        """The terminal costate direction whose minimum-principle headings best fit the first guess's.

        The costate is linear in its terminal value, so two backward integrations (east,
        north) along the first guess give every direction's headings at once.
        """
        two = np.array([math.pi / 2, 0.0])
        ends = np.array([end, end])
        big_x, big_y = self._costate_integrals(np.repeat(x[None], 2, axis=0), np.repeat(y[None], 2, axis=0), ends, two)
        psi = np.linspace(0.0, math.tau, 3600, endpoint=False)
        lx = np.sin(psi)[:, None] * big_x[0][None] + np.cos(psi)[:, None] * big_x[1][None]
        ly = np.sin(psi)[:, None] * big_y[0][None] + np.cos(psi)[:, None] * big_y[1][None]
        weight = np.hypot(big_x[0], big_y[0]) + np.hypot(big_x[1], big_y[1])
        fit = np.sum(weight[None] * (1.0 - np.cos(np.arctan2(-lx, -ly) - theta[None])), axis=1)
        return float(psi[int(np.argmin(fit))])

    def _extremals(self, psi, theta, x, y):
        """Headings satisfying the minimum principle for each terminal costate direction psi, and their flights.

        For each psi the headings and the track are iterated together (the costate
        depends on the track only through the flow's gradients along it), from the first
        guess: (headings, x, y, arrival, arrival step, closest approach) per psi.
        """
        c = psi.size
        th = np.repeat(theta[None], c, axis=0)
        cx, cy = np.repeat(x[None], c, axis=0), np.repeat(y[None], c, axis=0)
        for _ in range(SWEEPS):
            arr, ks = self._arrival(cx, cy)
            end = self._ends(arr, ks, cx, cy)
            th = self._minimum_principle(th, cx, cy, end, psi)
            cx, cy = self._fly(th, cx, cy)
        arr, ks = self._arrival(cx, cy)
        miss = self._closest_pass(cx, cy)[1]
        return th, cx, cy, arr, ks, miss

    # --- the flight ------------------------------------------------------------------------

    def _velocity(self, theta):
        """Through-water velocity per step of each candidate (rows): the dive's heading, zero while drifting."""
        s = self.glider.speed_mps * self.sch.diving
        h = theta[:, self.sch.dive_of]
        return s * np.sin(h), s * np.cos(h)

    def _water(self, theta, x, y, u, v):
        """Through-water velocity per step of each track (rows) flying its commanded headings `theta`.

        Without `steering`, the headings themselves. With it, each dive's far waypoint placed
        along its heading as route tracking places it, from where the track dives and its fix,
        and the glider's dead reckoning steering for it with the estimate the dive before
        gives it (the flow met over that dive: `u, v` at the track's nodes), averaged over each
        step of the schedule.
        """
        if self.steering is None:
            return self._velocity(theta)
        sch, g, st = self.sch, self.glider, self.steering
        tau, s = g.surfacing_interval_s, g.speed_mps
        idx = sch.dive_start[:, None] + np.arange(sch.dive_end[0] - sch.dive_start[0])[None, :]   # steps of each dive
        trap_u = 0.5 * (u[:, :-1] + u[:, 1:]) * sch.dt
        trap_v = 0.5 * (v[:, :-1] + v[:, 1:]) * sch.dt
        met_u, met_v = trap_u[:, idx].sum(axis=2) / tau, trap_v[:, idx].sum(axis=2) / tau   # (rows, dives)
        e0 = st.estimate if st.estimate is not None else (0.0, 0.0)
        cx = np.concatenate([np.full((x.shape[0], 1), float(e0[0])), met_u[:, :-1]], axis=1)
        cy = np.concatenate([np.full((x.shape[0], 1), float(e0[1])), met_v[:, :-1]], axis=1)
        hx, hy = np.sin(theta), np.cos(theta)
        vx, vy = s * hx + cx, s * hy + cy
        fix = sch.dive_start - sch.dive_start[0]           # each cycle's surfacing: the fix its plan is made at
        ax = 0.5 * vx * tau + x[:, sch.dive_start] - x[:, fix]
        ay = 0.5 * vy * tau + y[:, sch.dive_start] - y[:, fix]
        beyond, limit = waypoint_reach(ax, ay, hx, hy, np.hypot(vx, vy), tau, st.budget_m, True)
        beyond = np.where(limit < beyond, np.maximum(limit, 2 * g.waypoint_radius_m), beyond)   # pulled in
        wx, wy = 0.5 * vx * tau + beyond * hx, 0.5 * vy * tau + beyond * hy
        # the displacement at the schedule's nodes of a dive, and the mean velocity over each step
        off = sch.t[sch.dive_start[0]:sch.dive_end[0] + 1] - sch.t[sch.dive_start[0]]
        _, at_x, at_y = water_displacement(wx, wy, cx, cy, s, tau, max_dt_s=st.max_dt_s, at=off)
        out_x, out_y = np.zeros((x.shape[0], sch.dt.size)), np.zeros((x.shape[0], sch.dt.size))
        out_x[:, idx] = np.diff(at_x, axis=2) / np.diff(off)
        out_y[:, idx] = np.diff(at_y, axis=2) / np.diff(off)
        return out_x, out_y

    def _fly(self, theta, x, y):
        """Fixed-point iteration of the trapezoidal rule over whole tracks (rows), from guesses (x, y)."""
        theta = np.atleast_2d(theta)
        vx, vy = self._velocity(theta)
        dt = self.sch.dt
        t = np.broadcast_to(self.sch.t, x.shape)
        moved = math.inf
        for _ in range(PICARD_MAX):
            u, v, _ = self.flow.sample(x.ravel(), y.ravel(), t.ravel())
            self.calls += 1
            u, v = u.reshape(x.shape), v.reshape(x.shape)
            if self.steering is not None and moved > SWING_TOL_M:
                # the swing depends on the track through the estimates (the flow met): a metre of track
                # is 1e-4 m/s of estimate, nothing to the swing, so it is not flown again for less
                vx, vy = self._water(theta, x, y, u, v)
            east = self._east_scale(y)
            nx = np.concatenate([np.zeros((x.shape[0], 1)),
                                 np.cumsum(dt * east * (vx + 0.5 * (u[:, :-1] + u[:, 1:])), axis=1)], axis=1)
            ny = np.concatenate([np.zeros((x.shape[0], 1)), np.cumsum(dt * (vy + 0.5 * (v[:, :-1] + v[:, 1:])), axis=1)],
                                axis=1)
            moved = float(np.max(np.hypot(nx - x, ny - y)))
            x, y = nx, ny
            if moved < PICARD_TOL_M:
                break
        self._flown = (x, theta, vx, vy)     # the costate along this very track needs its velocities
        return x, y

    def _east_scale(self, y):
        """Per step of each track: the frame's east metres per true metre (`LocalFrame.east_scale`).

        The route lives in one frame about the start, while the glider model flies every
        dive in a frame about its own fix, true to the metre there: flown here, an eastward
        velocity moves the track this much further in the frame (0.3 % 30 km off the start's
        parallel, where the eddy's route goes; unscaled the optimised track ran 0.2 % ahead of
        the glider model flying it).
        """
        frame = getattr(self.flow, "frame", None)
        if frame is None:
            return np.ones((y.shape[0], y.shape[1] - 1))
        k = frame.east_scale(y)
        return 0.5 * (k[:, :-1] + k[:, 1:])

    def _arrival(self, x, y):
        """(arrival POSIX s, index of the step it arrives in) per track; inf where it never enters the circle."""
        d = np.hypot(x - self.tx, y - self.ty)
        inside = d <= self.radius
        hit = inside.any(axis=1)
        k = np.where(hit, np.argmax(inside, axis=1), 0)
        rows = np.arange(x.shape[0])
        k0 = np.maximum(k - 1, 0)
        frac = _entry_fraction(x[rows, k0], y[rows, k0], x[rows, k], y[rows, k], self.tx, self.ty, self.radius)
        t = self.sch.t
        arrival = np.where(hit, t[k0] + frac * (t[k] - t[k0]), np.inf)
        arrival = np.where(arrival <= self.t_end, arrival, np.inf)
        return arrival, np.where(hit, k0, -1)

    def _clear(self, x, y, ks):
        """Tracks whose nodes up to their arrival all lie in the grid's usable cells."""
        out = np.zeros(x.shape[0], dtype=bool)
        for r in range(x.shape[0]):
            if ks[r] >= 0:
                out[r] = bool(np.all(self.usable_at(x[r, :ks[r] + 1], y[r, :ks[r] + 1])))
        return out

    # --- the first guess and the costate ---------------------------------------------------

    def _first_guess(self, rx, ry, rt):
        """Each dive's heading from the route: toward the route one cycle ahead, by the flow met.

        Flown closed-loop, cycle after cycle (each cycle's drift and dive by fixed-point
        iteration from where the one before ended): each dive heads for the route's point
        one surfacing cycle ahead of its nearest point on the route (the route spreads the
        glider's speed over the cycle), and for the target once that is past the route's
        end, so that the guess follows the route whatever its timing and comes into the
        target's circle on its way, as the route does.
        """
        sch, g = self.sch, self.glider
        n = sch.cycles
        cycle = g.surface_time_s + g.surfacing_interval_s
        x = np.zeros(sch.t.size)
        y = np.zeros(sch.t.size)
        theta = np.zeros(n)
        start = 0
        for k in range(n):
            end = int(sch.dive_end[k])
            w = slice(start, end + 1)
            tw, dtw, dive = sch.t[w], sch.dt[start:end], sch.diving[start:end]
            tau = _progress(rx, ry, rt, x[start], y[start])
            ahead = tau + cycle
            ak = (float(np.interp(ahead, rt, rx)), float(np.interp(ahead, rt, ry))) if ahead < rt[-1] else \
                (self.tx, self.ty)
            shift = tau - tw[0]
            wx = x[start] + np.interp(tw + shift, rt, rx) - np.interp(tau, rt, rx)
            wy = y[start] + np.interp(tw + shift, rt, ry) - np.interp(tau, rt, ry)
            for _ in range(PICARD_MAX):
                u, v, _ = self.flow.sample(wx, wy, tw)
                self.calls += 1
                su, sv = 0.5 * (u[:-1] + u[1:]) * dtw, 0.5 * (v[:-1] + v[1:]) * dtw
                d = int(sch.dive_start[k]) - start
                # where the drift leaves it, and the water it must make good to be on the route at the dive's end
                sx, sy = x[start] + su[:d].sum(), y[start] + sv[:d].sum()
                theta[k] = math.atan2(ak[0] - sx - su[d:].sum(), ak[1] - sy - sv[d:].sum())
                vx, vy = g.speed_mps * np.sin(theta[k]) * dive, g.speed_mps * np.cos(theta[k]) * dive
                nx = x[start] + np.concatenate([[0.0], np.cumsum(vx * dtw + su)])
                ny = y[start] + np.concatenate([[0.0], np.cumsum(vy * dtw + sv)])
                moved = float(np.max(np.hypot(nx - wx, ny - wy)))
                wx, wy = nx, ny
                if moved < PICARD_TOL_M:
                    break
            x[w], y[w] = wx, wy
            start = end
        # the headings fixed, the track they fly
        fx, fy = self._fly(theta, x[None], y[None])
        return theta, fx[0], fy[0]

    def _minimum_principle(self, theta, x, y, end, psi):
        """Each dive's heading minimising ∫ λ·ĥ over it (per track, rows); dives after `end` keep theirs."""
        big_x, big_y = self._costate_integrals(x, y, end, psi, theta)
        wanted = np.arctan2(-big_x, -big_y)
        return np.where(np.hypot(big_x, big_y) == 0.0, theta, wanted)

    def _costate_integrals(self, x, y, end, psi, theta=None):
        """∫ λ dt over each dive (east, north; rows: tracks), λ' = −(∂f/∂x)ᵀ λ backward from (sin psi, cos psi)
        at node `end` of each track, zero after it.

        With `steering` and the commanded headings `theta`, the heading flown at each step is
        the command turned by the swing φ (and the speed made good ρ ≤ 1): λ·ρĥ(θ + φ) is
        linear in ĥ(θ) with λ turned by φ and scaled by ρ, so the integrals are of that.
        """
        sch = self.sch
        c = x.shape[0]
        top = int(np.max(end)) + 1
        xs, ys = x[:, :top], y[:, :top]
        px = np.concatenate([xs + GRAD_M, xs - GRAD_M, xs, xs], axis=0)
        py = np.concatenate([ys, ys, ys + GRAD_M, ys - GRAD_M], axis=0)
        u, v, _ = self.flow.sample(px.ravel(), py.ravel(), np.broadcast_to(sch.t[:top], px.shape).ravel())
        self.calls += 1
        u, v = u.reshape(4, c, top), v.reshape(4, c, top)
        # the step's A averaged over its ends, times its length
        dt = sch.dt[:top - 1]
        east = self._east_scale(ys)          # x' = east (w_x + u): its gradient and the heading's weight
        ux, vx = (u[0] - u[1]) / (2 * GRAD_M), (v[0] - v[1]) / (2 * GRAD_M)
        uy, vy = (u[2] - u[3]) / (2 * GRAD_M), (v[2] - v[3]) / (2 * GRAD_M)
        a11, a12 = 0.5 * (ux[:, 1:] + ux[:, :-1]) * dt * east, 0.5 * (uy[:, 1:] + uy[:, :-1]) * dt * east
        a21, a22 = 0.5 * (vx[:, 1:] + vx[:, :-1]) * dt, 0.5 * (vy[:, 1:] + vy[:, :-1]) * dt
        lam_x, lam_y = np.zeros((c, top)), np.zeros((c, top))
        l1, l2 = np.zeros(c), np.zeros(c)
        sp, cp = np.sin(psi), np.cos(psi)
        for i in range(top - 1, -1, -1):
            start = end == i
            if start.any():
                l1, l2 = np.where(start, sp, l1), np.where(start, cp, l2)
            lam_x[:, i], lam_y[:, i] = l1, l2
            if i:
                j = i - 1
                l1, l2 = l1 + a11[:, j] * l1 + a21[:, j] * l2, l2 + a12[:, j] * l1 + a22[:, j] * l2
        steps = top - 1
        if steps <= 0:
            return np.zeros((c, sch.cycles)), np.zeros((c, sch.cycles))
        w = sch.dt[:steps] * sch.diving[:steps] * (np.arange(steps)[None, :] < end[:, None])
        mx = 0.5 * (lam_x[:, :-1] + lam_x[:, 1:]) * w * east[:, :steps]
        my = 0.5 * (lam_y[:, :-1] + lam_y[:, 1:]) * w
        if theta is not None and self.steering is not None:
            # the flow at the nodes (the mean of the gradient's four samples), the rest of the track unneeded
            flown = self._flown
            if flown is not None and flown[0] is x and flown[1] is theta:
                wx, wy = flown[2], flown[3]
            else:
                full = sch.t.size
                pad = ((0, 0), (0, full - top))
                fu = np.pad(u.mean(axis=0), pad)
                fv = np.pad(v.mean(axis=0), pad)
                wx, wy = self._water(theta, np.pad(xs, pad, mode="edge"), np.pad(ys, pad, mode="edge"), fu, fv)
            h = theta[:, sch.dive_of[:steps]]
            sh, ch = np.sin(h), np.cos(h)
            spd = self.glider.speed_mps
            rc = (wx[:, :steps] * sh + wy[:, :steps] * ch) / spd      # ρ cos φ
            rs = (wx[:, :steps] * ch - wy[:, :steps] * sh) / spd      # ρ sin φ
            mx, my = mx * rc - my * rs, mx * rs + my * rc
        # per cycle (the steps are in cycle order)
        starts = np.flatnonzero(np.r_[True, np.diff(sch.dive_of[:steps]) != 0])
        big_x, big_y = np.zeros((c, sch.cycles)), np.zeros((c, sch.cycles))
        cyc = sch.dive_of[starts]
        big_x[:, cyc] = np.add.reduceat(mx, starts, axis=1)
        big_y[:, cyc] = np.add.reduceat(my, starts, axis=1)
        return big_x, big_y

    def _end_state(self, x, y, arrival, k):
        sch = self.sch
        frac = (arrival - sch.t[k]) / (sch.t[k + 1] - sch.t[k])
        return x[k] + frac * (x[k + 1] - x[k]), y[k] + frac * (y[k + 1] - y[k])

    def _points(self, x, y, arrival, k):
        sch = self.sch
        idx = sorted({0, *[int(i) for i in sch.dive_start if i <= k], *[int(i) for i in sch.dive_end if i <= k]})
        pts = [(float(x[i]), float(y[i]), float(sch.t[i])) for i in idx]
        ex, ey = self._end_state(x, y, arrival, k)
        pts.append((float(ex), float(ey), float(arrival)))
        return pts


def _progress(rx, ry, rt, x, y) -> float:
    """The route's time at its nearest point to (x, y)."""
    ax, ay, ex, ey = rx[:-1], ry[:-1], np.diff(rx), np.diff(ry)
    u = np.clip(((x - ax) * ex + (y - ay) * ey) / np.maximum(ex * ex + ey * ey, 1e-12), 0.0, 1.0)
    k = int(np.argmin(np.hypot(ax + u * ex - x, ay + u * ey - y)))
    return float(rt[k] + u[k] * (rt[k + 1] - rt[k]))


def usable_in(search):
    """Points inside the operating area and outside every exclusion area (the polygons themselves), on a usable
    node of the search's grid (a forecast value there: not land, not off the mesh)."""
    from engine.gplan.astar import _poly_xy
    from engine.gplan.rules import _inside

    rules = search.rules
    area = None if rules.operating_area is None else _poly_xy(search.frame, rules.operating_area)
    zones = [_poly_xy(search.frame, zone) for zone in rules.exclusion_areas]

    def check(x, y):
        x, y = np.asarray(x, float), np.asarray(y, float)
        cell = search._cell_of(x, y)
        ok = cell >= 0
        ok[ok] = search.usable[cell[ok]]
        if area is not None:
            ok &= _inside(x, y, area)
        for zone in zones:
            ok &= ~_inside(x, y, zone)
        return ok
    return check


def _entry_fraction(x0, y0, x1, y1, tx, ty, r):
    """Where along each chord (0..1) it first comes within r of the target (0 if it starts inside)."""
    ax, ay = x0 - tx, y0 - ty
    dx, dy = x1 - x0, y1 - y0
    a = dx * dx + dy * dy
    b = 2 * (ax * dx + ay * dy)
    c = ax * ax + ay * ay - r * r
    disc = np.maximum(b * b - 4 * a * c, 0.0)
    f = (-b - np.sqrt(disc)) / np.maximum(2 * a, 1e-12)
    return np.clip(np.where(c <= 0, 0.0, f), 0.0, 1.0)

