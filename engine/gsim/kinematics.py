"""How a simulated Slocum moves: saw-tooth yos in depth, RK4 in the horizontal.

Depth is analytic (a triangle wave at the vertical speed); it only sets how long
a dive lasts and how many inflections it counts. The horizontal motion is the
glider's through-water velocity along its heading plus the true flow at its
position and time, integrated with classic RK4 in a local east/north metre frame.

Simplifications, said plainly: the through-water speed is w / tan(pitch + angle
of attack) at every depth, including the moment of inflection and the climb to
the surface; no pitch or buoyancy dynamics, no stalls, no bottom.

The stepping code uses scalar float math on purpose: at one glider and a 60 s
step, numpy's per-call overhead on 1-element arrays would cost more than the
arithmetic itself.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from engine.flow.base import FlowField, FlowStatus
from engine.geo import M_PER_DEG_LAT as M_PER_DEG, wrap_lon_deg



@dataclass(frozen=True)
class DiveProfile:
    """The yo the glider flies: depths in metres, vertical speed in m/s, angles in degrees."""

    vertical_speed_mps: float
    pitch_deg: float
    angle_of_attack_deg: float
    min_depth_m: float
    max_depth_m: float

    @property
    def horizontal_speed_mps(self) -> float:
        """Through-water speed: the glide path is pitch + angle of attack below horizontal."""
        return self.vertical_speed_mps / math.tan(math.radians(self.pitch_deg + self.angle_of_attack_deg))

    @property
    def first_descent_s(self) -> float:
        return self.max_depth_m / self.vertical_speed_mps

    @property
    def yo_period_s(self) -> float:
        """One dive and one climb between min and max depth."""
        return 2.0 * (self.max_depth_m - self.min_depth_m) / self.vertical_speed_mps

    def depth_at(self, t_s: float, climb_from_s: float = math.inf) -> float:
        """Depth `t_s` seconds after leaving the surface; the final climb starts at `climb_from_s`."""
        if t_s <= 0.0:
            return 0.0
        if t_s > climb_from_s:
            return max(0.0, self.depth_at(climb_from_s) - self.vertical_speed_mps * (t_s - climb_from_s))
        w = self.vertical_speed_mps
        if t_s <= self.first_descent_s:
            return w * t_s
        span = self.max_depth_m - self.min_depth_m
        if span <= 0.0:
            return self.max_depth_m
        phase = (t_s - self.first_descent_s) % self.yo_period_s
        half = self.yo_period_s / 2.0
        # climbing from max to min, then diving back to max
        return self.max_depth_m - w * phase if phase <= half else self.min_depth_m + w * (phase - half)

    def underwater_s(self, climb_from_s: float) -> float:
        """Leaving the surface to reaching it again when the final climb starts at `climb_from_s`."""
        return climb_from_s + self.depth_at(climb_from_s) / self.vertical_speed_mps

    def climb_start_after_yos(self, yos: int) -> float:
        """The Nth bottom inflection: a yo here is one dive to max depth and one climb."""
        return self.first_descent_s + (yos - 1) * self.yo_period_s

    def inflections(self, t_s: float, climb_from_s: float = math.inf) -> int:
        """Turns in depth (bottom and top of each yo) up to `t_s` after leaving the surface."""
        t = min(t_s, climb_from_s)
        if t <= self.first_descent_s:
            count = 0
        else:
            count = 1 + int((t - self.first_descent_s) // (self.yo_period_s / 2.0))
        # a climb started while diving is one more turn
        if t_s > climb_from_s and self._diving_at(climb_from_s):
            count += 1
        return count

    def _diving_at(self, t_s: float) -> bool:
        if t_s < self.first_descent_s:
            return True
        phase = (t_s - self.first_descent_s) % self.yo_period_s
        return phase > self.yo_period_s / 2.0


class FlowInFrame:
    """The true flow as scalar (u, v) m/s at frame metres (x east, y north) and POSIX time.

    Points where the field has no value count as still water and are tallied in
    `not_ok` (the simulator reports them; a truth field with holes is a setup error).
    """

    def __init__(self, flow: FlowField, lat0: float, lon0: float):
        self.flow = flow
        self.lat0, self.lon0 = lat0, lon0
        self._m_per_deg_lon = M_PER_DEG * math.cos(math.radians(lat0))
        self.calls = 0
        self.not_ok = 0

    def to_latlon(self, x: float, y: float) -> tuple[float, float]:
        return self.lat0 + y / M_PER_DEG, self._lon(x)

    def to_xy(self, lat: float, lon: float) -> tuple[float, float]:
        # the short way round: across the antimeridian too
        return wrap_lon_deg(lon - self.lon0) * self._m_per_deg_lon, (lat - self.lat0) * M_PER_DEG

    def _lon(self, x):
        lon = self.lon0 + x / self._m_per_deg_lon
        return wrap_lon_deg(lon) if np.any(np.abs(lon) > 180.0) else lon

    def __call__(self, x: float, y: float, t: float) -> tuple[float, float]:
        self.calls += 1
        sample = self.flow.velocity(self.lat0 + y / M_PER_DEG, self._lon(x), t)
        if int(np.asarray(sample.status).reshape(-1)[0]) != FlowStatus.OK:
            self.not_ok += 1
            return 0.0, 0.0
        return float(np.asarray(sample.u).reshape(-1)[0]), float(np.asarray(sample.v).reshape(-1)[0])

    def sample(self, x, y, t) -> tuple[np.ndarray, np.ndarray]:
        """Vectorised: (u, v) arrays at arrays of frame metres and times."""
        self.calls += 1
        sample = self.flow.velocity(self.lat0 + np.asarray(y) / M_PER_DEG, self._lon(np.asarray(x)), t)
        ok = np.asarray(sample.status) == FlowStatus.OK
        if not ok.all():
            self.not_ok += int(np.size(ok) - np.count_nonzero(ok))
            return np.where(ok, sample.u, 0.0), np.where(ok, sample.v, 0.0)
        return np.asarray(sample.u, dtype=float), np.asarray(sample.v, dtype=float)


def rk4_step(flow, x: float, y: float, t: float, dt: float, vx_w: float, vy_w: float) -> tuple[float, float]:
    """One RK4 step of dx/dt = (vx_w, vy_w) + flow(x, t); the heading is held over the step."""
    h = dt / 2.0
    u1, v1 = flow(x, y, t)
    u2, v2 = flow(x + h * (vx_w + u1), y + h * (vy_w + v1), t + h)
    u3, v3 = flow(x + h * (vx_w + u2), y + h * (vy_w + v2), t + h)
    u4, v4 = flow(x + dt * (vx_w + u3), y + dt * (vy_w + v3), t + dt)
    return (
        x + dt * (vx_w + (u1 + 2.0 * u2 + 2.0 * u3 + u4) / 6.0),
        y + dt * (vy_w + (v1 + 2.0 * v2 + 2.0 * v3 + v4) / 6.0),
    )


def _stage_flows(flow, X, Y, T, dt, vx, vy, F):
    """Flow at the four RK4 stage points of every step, given a guess of the step flows F."""
    u1, v1, u2, v2, u3, v3, _, _ = F
    h = dt / 2.0
    xs = np.concatenate([X[:-1], X[:-1] + h * (vx + u1), X[:-1] + h * (vx + u2), X[:-1] + dt * (vx + u3)])
    ys = np.concatenate([Y[:-1], Y[:-1] + h * (vy + v1), Y[:-1] + h * (vy + v2), Y[:-1] + dt * (vy + v3)])
    ts = np.concatenate([T[:-1], T[:-1] + h, T[:-1] + h, T[1:]])
    u, v = flow.sample(xs, ys, ts)
    n = len(dt)
    return tuple(a[i * n:(i + 1) * n] for i in range(4) for a in (u, v))


def integrate_path(flow, x0: float, y0: float, times, vx_w, vy_w, *, tol_m: float = 1e-4,
                   max_sweeps: int = 12) -> tuple[np.ndarray, np.ndarray]:
    """Positions at `times` (n+1) flying through-water velocity (vx_w[i], vy_w[i]) over step i.

    The result is the classic sequential RK4 solution (see `rk4_step`), found by
    fixed-point sweeps over the whole path: guess the trajectory, evaluate the
    flow at every stage point in one vectorised call, rebuild the trajectory,
    repeat until it moves less than `tol_m`. The glider's headings do not depend
    on the true flow (it steers by dead reckoning), so the path is known but for
    the flow, and on ocean scales (|grad u| x dive time << 1) a handful of sweeps
    converges. If it does not, it falls back to stepping one RK4 step at a time.
    """
    T = np.asarray(times, dtype=float)
    vx = np.asarray(vx_w, dtype=float)
    vy = np.asarray(vy_w, dtype=float)
    n = len(T) - 1
    if n <= 0:
        return np.array([x0]), np.array([y0])
    dt = np.diff(T)
    # first guess: through-water motion plus the flow where the path starts
    u0, v0 = flow.sample(np.full(n, x0), np.full(n, y0), T[:-1])
    F = (u0, v0) * 4
    X = x0 + np.concatenate([[0.0], np.cumsum(dt * (vx + u0))])
    Y = y0 + np.concatenate([[0.0], np.cumsum(dt * (vy + v0))])
    for _ in range(max_sweeps):
        F = _stage_flows(flow, X, Y, T, dt, vx, vy, F)
        u1, v1, u2, v2, u3, v3, u4, v4 = F
        Xn = x0 + np.concatenate([[0.0], np.cumsum(dt * (vx + (u1 + 2.0 * u2 + 2.0 * u3 + u4) / 6.0))])
        Yn = y0 + np.concatenate([[0.0], np.cumsum(dt * (vy + (v1 + 2.0 * v2 + 2.0 * v3 + v4) / 6.0))])
        moved = float(max(np.max(np.abs(Xn - X)), np.max(np.abs(Yn - Y))))
        X, Y = Xn, Yn
        if moved < tol_m:
            return X, Y
    return integrate_path_stepwise(flow, x0, y0, T, vx, vy)


def integrate_path_stepwise(flow, x0: float, y0: float, times, vx_w, vy_w) -> tuple[np.ndarray, np.ndarray]:
    """The same path, one scalar RK4 step at a time (the reference `integrate_path` must match)."""
    xs, ys = [float(x0)], [float(y0)]
    x, y = float(x0), float(y0)
    for i in range(len(times) - 1):
        t = float(times[i])
        x, y = rk4_step(flow, x, y, t, float(times[i + 1]) - t, float(vx_w[i]), float(vy_w[i]))
        xs.append(x)
        ys.append(y)
    return np.array(xs), np.array(ys)


def step_times(t0: float, t1: float, must: list[float] | tuple = (), max_dt_s: float = 60.0) -> list[float]:
    """t0, t1 and every time in `must` between them, with no gap longer than `max_dt_s`."""
    marks = sorted({float(t0), float(t1), *(float(t) for t in must if t0 < t < t1)})
    out = [marks[0]]
    for a, b in zip(marks, marks[1:]):
        pieces = max(1, math.ceil((b - a) / max_dt_s - 1e-9))
        out.extend(a + (b - a) * k / pieces for k in range(1, pieces))
        out.append(b)
    return out
