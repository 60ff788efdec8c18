"""The reference optimum the route planner is judged against: Pontryagin extremals, shot from the start.

For the glider's motion x' = s(t)·ĥ + f(x, t) (s(t) its through-water speed while it
dives, 0 while it drifts at the surface on its 4 h / 12 min schedule, the same
schedule the engine's glider model flies), a time-optimal path steers along the
costate p, which obeys p' = -(∂f/∂x)ᵀ p (Zermelo's navigation problem). Every
initial heading θ0 gives one extremal; each is a path the glider can really fly,
so the earliest of them to come within the radius of the target is an achievable
arrival, and since the optimum is an extremal, the earliest over a dense enough
fan of initial headings is the optimum. The fan is refined around its best ray a
few times (all rays leave together, so a fan stops when its first ray is in). Integration: classic RK4 with 240 s steps (the schedule's boundaries
fall on steps), flow gradients by central differences over 50 m; the time a ray
crosses the radius is interpolated within its step.

Independent of the A* code: it shares only the flow fields and the local frame.
"""
from __future__ import annotations

import math

import numpy as np

from engine.geo import LocalFrame
from engine.glider.flow_frame import FlowInFrame

GRAD_M = 50.0


def optimal_arrival_s(start, t0, target, radius_m, glider, flow, *, max_hours, dt_s=240.0, rays=360,
                      rounds=4, refine_rays=48, drift_first=True, true_east=False, one_heading=False):
    """(earliest arrival POSIX s, best initial heading rad) over a refined fan of extremals; (None, None) if none.

    `drift_first`: the schedule starts with the surface drift, as every plan made at a
    surfacing does (the engine's glider model); False dives at once. `true_east`: a metre
    east is a metre on the sphere, not the start parallel's (the frame's x is Δlon x
    cos(lat0), so an eastward u moves x at u cos(lat0) / cos(lat)): the world the engine's
    glider model flies in, each dive in a frame about its own fix. Without it the optimum
    is the start frame's (gsim's glider flies in one frame about its start), 0.2 % sooner
    on the eddy's route 40 km south of the start's parallel. `one_heading`: the costate is
    frozen, so each ray holds its first heading through the water all the way (a straight
    line through the water, no waiting): the best of them is the best such crossing, the
    baseline that shows what timing the tide is worth (config/bench-tidal-gate.yaml).
    """
    frame = LocalFrame(*start)
    field = FlowInFrame(flow, frame)
    tx, ty = (float(v) for v in frame.to_xy(*target))
    s, surface, cycle = glider.speed_mps, glider.surface_time_s, glider.surfacing_interval_s + glider.surface_time_s

    def flight(thetas):
        n = thetas.size
        x, y = np.zeros(n), np.zeros(n)
        px, py = np.sin(thetas), np.cos(thetas)
        arrival = np.full(n, np.inf)
        closest = np.hypot(tx, ty) * np.ones(n)
        steps = int(max_hours * 3600.0 / dt_s)

        lat0 = math.radians(frame.lat0)
        m_per_rad = frame.m_per_deg_lat * 180.0 / math.pi

        def east(y):
            return math.cos(lat0) / np.cos(lat0 + y / m_per_rad) if true_east else np.ones_like(y)

        def rhs(x, y, px, py, t, speed):
            xs = np.concatenate([x, x + GRAD_M, x - GRAD_M, x, x])
            ys = np.concatenate([y, y, y, y + GRAD_M, y - GRAD_M])
            u, v, _ = field.sample(xs, ys, np.full(xs.size, t))
            u, v = u.reshape(5, -1), v.reshape(5, -1)
            ux, vx = (u[1] - u[2]) / (2 * GRAD_M), (v[1] - v[2]) / (2 * GRAD_M)
            uy, vy = (u[3] - u[4]) / (2 * GRAD_M), (v[3] - v[4]) / (2 * GRAD_M)
            # x' = k (s hx + u), y' = s hy + v: the heading minimising p·(x', y') is along -(k px, py)
            k = east(y)
            dk = (east(y + GRAD_M) - east(y - GRAD_M)) / (2 * GRAD_M)
            norm = np.maximum(np.hypot(k * px, py), 1e-300)
            hx, hy = k * px / norm, py / norm
            if one_heading:
                return k * (speed * hx + u[0]), speed * hy + v[0], 0.0 * px, 0.0 * py
            return (k * (speed * hx + u[0]), speed * hy + v[0],
                    -(k * ux * px + vx * py), -(dk * (speed * hx + u[0]) * px + k * uy * px + vy * py))

        t = float(t0)
        going = np.ones(n, dtype=bool)
        for _ in range(steps):
            phase = (t - t0 + (0.0 if drift_first else surface)) % cycle
            speed = 0.0 if phase < surface - 1e-6 else s
            a = rhs(x, y, px, py, t, speed)
            b = rhs(x + 0.5 * dt_s * a[0], y + 0.5 * dt_s * a[1], px + 0.5 * dt_s * a[2], py + 0.5 * dt_s * a[3],
                    t + 0.5 * dt_s, speed)
            c = rhs(x + 0.5 * dt_s * b[0], y + 0.5 * dt_s * b[1], px + 0.5 * dt_s * b[2], py + 0.5 * dt_s * b[3],
                    t + 0.5 * dt_s, speed)
            d = rhs(x + dt_s * c[0], y + dt_s * c[1], px + dt_s * c[2], py + dt_s * c[3], t + dt_s, speed)
            nx = x + dt_s / 6 * (a[0] + 2 * b[0] + 2 * c[0] + d[0])
            ny = y + dt_s / 6 * (a[1] + 2 * b[1] + 2 * c[1] + d[1])
            npx = px + dt_s / 6 * (a[2] + 2 * b[2] + 2 * c[2] + d[2])
            npy = py + dt_s / 6 * (a[3] + 2 * b[3] + 2 * c[3] + d[3])
            d1 = np.hypot(nx - tx, ny - ty)
            # first entry into the circle: along the step's chord
            hit = going & (d1 <= radius_m)
            if hit.any():
                frac = _entry_fraction(x[hit], y[hit], nx[hit], ny[hit], tx, ty, radius_m)
                arrival[hit] = t + frac * dt_s
                going &= ~hit
            closest = np.minimum(closest, np.where(going, d1, closest))
            x, y, px, py, t = nx, ny, npx, npy, t + dt_s
            if not going.all():
                break   # every ray left at the same time: the first in is the fan's best
        return arrival, closest

    thetas = np.linspace(0.0, 2 * math.pi, rays, endpoint=False)
    spacing = 2 * math.pi / rays
    best_t, best_theta = math.inf, None
    for _ in range(rounds):
        arrival, closest = flight(thetas)
        if np.isfinite(arrival).any():
            k = int(np.argmin(arrival))
            if arrival[k] < best_t:
                best_t, best_theta = float(arrival[k]), float(thetas[k])
        else:
            k = int(np.argmin(closest))
        centre = float(thetas[k]) if best_theta is None else best_theta
        thetas = centre + np.linspace(-2 * spacing, 2 * spacing, refine_rays)
        spacing = 4 * spacing / (refine_rays - 1)
    return (best_t, best_theta) if math.isfinite(best_t) else (None, None)


def _entry_fraction(x0, y0, x1, y1, tx, ty, r):
    """Where along each step's chord (0..1) it first comes within r of the target (0 if it starts inside).

    Derived here from the target's projection on the chord, not the planner's quadratic, so that the two
    share no code: the foot of the perpendicular lies s metres along the chord at h from the target, and
    the chord meets the circle sqrt(r^2 - h^2) before the foot. Called for chords that end inside."""
    dx, dy = x1 - x0, y1 - y0
    length = np.hypot(dx, dy)
    with np.errstate(invalid="ignore", divide="ignore"):
        s = ((tx - x0) * dx + (ty - y0) * dy) / length
        h2 = (tx - x0) ** 2 + (ty - y0) ** 2 - s ** 2
        f = (s - np.sqrt(np.maximum(r * r - h2, 0.0))) / length
    inside = np.hypot(x0 - tx, y0 - ty) <= r
    return np.where(inside | (length == 0), 0.0, np.clip(np.nan_to_num(f), 0.0, 1.0))


def per_dive_optimum_s(start, t0, target, radius_m, glider, flow, *, max_hours, dt_s=240.0, grid=24,
                       starts=3, true_east=False, parts=1, max_iterations=2000, one_heading=None):
    """(earliest arrival POSIX s, headings rad) over one through-water heading per dive: what a goto file can
    command (a far waypoint along a heading, flown without current correction, is one heading), on the
    4 h dive / 12 min drift schedule starting with the drift; (None, None) if none arrives.

    The continuous-heading optimum (`optimal_arrival_s`) turns the glider within a dive; over
    dozens of dives the difference is nothing, over the three dives of a crossing that meets a
    tide turning it is not. Searched directly: every combination of `grid` headings a dive at
    once (as many dives as `max_hours` holds, at most 3 on the grid, the rest following the last),
    then Nelder-Mead from the `starts` best, on the arrival (or, for a track that misses, the
    horizon plus its closest approach at the glider's speed). Independent of the planner.

    `parts` > 1: each dive cut into that many equal parts, each on a heading of its own (what a goto
    file could command only through waypoints its dead reckoning achieves within the dive): Nelder-Mead
    from the one-heading optimum (`one_heading`: its (arrival, headings) if already found), each heading
    repeated, at most `max_iterations` steps (so an upper bound of that optimum); the headings returned
    are (dive, part) in order.
    """
    from scipy.optimize import minimize

    frame = LocalFrame(*start)
    field = FlowInFrame(flow, frame)
    tx, ty = (float(v) for v in frame.to_xy(*target))
    s, surface = glider.speed_mps, glider.surface_time_s
    cycle = glider.surfacing_interval_s + surface
    dives = max(1, math.ceil(max_hours * 3600.0 / cycle))
    steps = int(max_hours * 3600.0 / dt_s)
    lat0 = math.radians(frame.lat0)
    m_per_rad = frame.m_per_deg_lat * 180.0 / math.pi

    def east(y):
        return math.cos(lat0) / np.cos(lat0 + y / m_per_rad) if true_east else 1.0

    def fly(headings):
        """Arrival per row of headings (rows, dives): POSIX s, or inf and the closest approach."""
        n = headings.shape[0]
        x, y = np.zeros(n), np.zeros(n)
        arrival, closest = np.full(n, np.inf), np.full(n, math.hypot(tx, ty))
        going = np.ones(n, dtype=bool)
        t = float(t0)
        for _ in range(steps):
            phase = (t - t0) % cycle
            k = min(int((t - t0) // cycle), dives - 1) * parts
            if parts > 1 and phase >= surface:
                k += min(parts - 1, int((phase - surface) / (glider.surfacing_interval_s / parts)))
            speed = 0.0 if phase < surface - 1e-6 else s
            hx, hy = speed * np.sin(headings[:, k]), speed * np.cos(headings[:, k])

            def rhs(x, y, tt):
                u, v, _ = field.sample(x, y, np.full(n, tt))
                return east(y) * (hx + u), hy + v
            a = rhs(x, y, t)
            b = rhs(x + 0.5 * dt_s * a[0], y + 0.5 * dt_s * a[1], t + 0.5 * dt_s)
            c = rhs(x + 0.5 * dt_s * b[0], y + 0.5 * dt_s * b[1], t + 0.5 * dt_s)
            d = rhs(x + dt_s * c[0], y + dt_s * c[1], t + dt_s)
            nx = x + dt_s / 6 * (a[0] + 2 * b[0] + 2 * c[0] + d[0])
            ny = y + dt_s / 6 * (a[1] + 2 * b[1] + 2 * c[1] + d[1])
            d1 = np.hypot(nx - tx, ny - ty)
            hit = going & (d1 <= radius_m)
            if hit.any():
                arrival[hit] = t + _entry_fraction(x[hit], y[hit], nx[hit], ny[hit], tx, ty, radius_m) * dt_s
                going &= ~hit
            closest = np.minimum(closest, np.where(going, d1, closest))
            x, y, t = nx, ny, t + dt_s
            if not going.any():
                break
        return arrival, closest

    def cost(rows):
        arrival, closest = fly(rows)
        return np.where(np.isfinite(arrival), arrival, t0 + max_hours * 3600.0 + closest / s)

    if parts > 1:
        one, headings = one_heading or per_dive_optimum_s(start, t0, target, radius_m, glider, flow,
                                                          max_hours=max_hours, dt_s=dt_s, grid=grid, starts=starts,
                                                          true_east=true_east)
        if one is None:
            return None, None
        used = max(1, min(dives, math.ceil((one - t0) / cycle)))
        tail = dives * parts - used * parts

        def split(h):
            return np.concatenate([h, np.repeat(h[-1:], tail)])[None, :]

        result = minimize(lambda h: float(cost(split(h))[0]), np.repeat(headings[:used], parts), method="Nelder-Mead",
                          options={"xatol": 1e-4, "fatol": 1.0, "maxiter": max_iterations})
        best = split(result.x)
        arrival, _ = fly(best)
        return (float(arrival[0]), best[0]) if math.isfinite(arrival[0]) and arrival[0] <= one else (one, np.repeat(
            headings, parts))

    free = min(dives, 3)
    axes = np.meshgrid(*[np.linspace(0.0, 2 * math.pi, grid, endpoint=False)] * free, indexing="ij")
    rows = np.stack([a.ravel() for a in axes], axis=1)
    rows = np.concatenate([rows, np.repeat(rows[:, -1:], dives - free, axis=1)], axis=1)
    first = cost(rows)
    # only the dives begun before the grid's best arrival matter (the rest follow the last of them)
    used = max(1, min(dives, math.ceil((float(np.min(first)) - t0) / cycle)))

    def whole(h):
        return np.concatenate([h, np.repeat(h[-1:], dives - used)])[None, :]

    best_t, best_h = math.inf, None
    for i in np.argsort(first)[:starts]:
        result = minimize(lambda h: float(cost(whole(h))[0]), rows[i, :used], method="Nelder-Mead",
                          options={"xatol": 1e-4, "fatol": 1.0, "maxiter": 2000})
        if result.fun < best_t:
            best_t, best_h = float(result.fun), whole(result.x)[0]
    arrival, _ = fly(best_h[None, :])
    return (float(arrival[0]), best_h) if math.isfinite(arrival[0]) else (None, None)
