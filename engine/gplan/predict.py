"""Where the glider will go: its own steering, then RK4 through the forecast flow.

The model, in a LocalFrame about the fix (x east, y north, metres):

- Underwater the glider does not know where it is; it steers its goto_list by
  dead reckoning (DR), as the firmware (and gsim) do: its DR position starts at
  the dive position and moves with its through-water velocity s·(sin ψ, cos ψ)
  plus its last depth-averaged current estimate (m_water_vx/vy). Each step it
  points at the active waypoint from its DR position (with current correction
  on, aiming off by that estimate as in `flow_cancelling_heading`), and achieves
  the waypoint when its DR position comes within `waypoint_radius_m`, then
  steers for the next. So the headings it flies depend on its waypoints and its
  estimate, never on the true flow.
- Its true position then moves with ground velocity s·(sin ψ, cos ψ) + f(x, t),
  ψ held over each step, integrated with classic RK4 (step <= 60 s). At the
  surface ψ plays no part: it drifts with f.
- Where the flow field has no value the flow counts as zero, and the result says
  how much of the path that was.

`rk4_path` solves the RK4 recurrence by sweeps over the whole path (evaluate
the flow at every stage point of every step in four vectorised calls, rebuild
the path, repeat until it stops moving): the same answer as stepping one RK4
step at a time (`rk4_path_stepwise`, kept as the reference), tens of times
faster for one glider. On ocean scales (flow gradient × dive time small) it
converges in a few sweeps; where it does not, it falls back to stepping.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from engine.flow.base import FlowField, FlowStatus
from engine.geo import LocalFrame, wrap_lon_deg
from engine.gplan.heading import flow_cancelling_heading, wrap_heading


class FlowProbe:
    """A flow field seen in frame metres: (u, v) with zeros where not OK, plus the statuses."""

    def __init__(self, flow: FlowField | None, frame: LocalFrame):
        self.flow = flow
        self.lat0, self.lon0 = frame.lat0, frame.lon0
        # the frame is linear in x and y: read its scale once
        self.deg_per_m_lat = 1.0 / frame.m_per_deg_lat
        self.deg_per_m_lon = 1.0 / frame.m_per_deg_lon

    def sample(self, x, y, t):
        """(u, v, status) arrays at frame metres and POSIX times; u = v = 0 where status is not OK."""
        if self.flow is None:
            shape = np.broadcast(np.asarray(x), np.asarray(y), np.asarray(t)).shape
            zero = np.zeros(shape)
            return zero, zero, np.zeros(shape, dtype=np.int8)
        s = self.flow.velocity(self.lat0 + np.asarray(y) * self.deg_per_m_lat,
                               wrap_lon_deg(self.lon0 + np.asarray(x) * self.deg_per_m_lon), t)
        u, v, status = np.asarray(s.u, dtype=float), np.asarray(s.v, dtype=float), np.asarray(s.status)
        # a value the source calls OK but is not a number would turn the whole plan into NaN: no data
        unusable = ~(np.isfinite(u) & np.isfinite(v)) & (status == FlowStatus.OK)
        if unusable.any():
            status = np.where(unusable, FlowStatus.NO_DATA, status).astype(np.int8)
        if status.any():
            bad = status != FlowStatus.OK
            return np.where(bad, 0.0, u), np.where(bad, 0.0, v), status
        return u, v, status


@dataclass(frozen=True)
class Path:
    """Positions (x, y) metres at times t (n+1 points); flow statuses over the n steps."""

    x: np.ndarray
    y: np.ndarray
    t: np.ndarray
    water_x: float        # through-water displacement over the path, metres
    water_y: float
    worst_status: int     # worst FlowStatus met at any RK4 stage
    not_ok_fraction: float

    @property
    def end(self) -> tuple[float, float]:
        return float(self.x[-1]), float(self.y[-1])

    @property
    def duration_s(self) -> float:
        return float(self.t[-1] - self.t[0])

    def mean_flow(self) -> tuple[float, float]:
        """The flow averaged along the path: ground minus through-water displacement, per second."""
        d = self.duration_s
        if d <= 0:
            return 0.0, 0.0
        return ((self.x[-1] - self.x[0] - self.water_x) / d, (self.y[-1] - self.y[0] - self.water_y) / d)


def step_count(duration_s: float, dt_s: float) -> int:
    return max(1, math.ceil(duration_s / dt_s - 1e-9))


def _finish(x, y, t, wx, wy, h, statuses) -> Path:
    worst = max((int(s.max()) for s in statuses if s.size), default=0)
    bad = np.zeros(len(wx), dtype=bool)
    for s in statuses:
        bad |= np.broadcast_to(s != FlowStatus.OK, bad.shape)
    return Path(x=x, y=y, t=t, water_x=float(h * np.sum(wx)), water_y=float(h * np.sum(wy)),
                worst_status=worst, not_ok_fraction=float(bad.mean()) if bad.size else 0.0)


def rk4_path(probe: FlowProbe, x0: float, y0: float, t0: float, h: float, wx, wy,
             *, tol_m: float = 1e-3, max_sweeps: int = 40) -> Path:
    """RK4 of ground velocity (wx[i], wy[i]) + flow over len(wx) steps of h seconds, by sweeps."""
    wx, wy = np.asarray(wx, dtype=float), np.asarray(wy, dtype=float)
    n = len(wx)
    t = t0 + h * np.arange(n + 1)
    ti, tm, te = t[:-1], t[:-1] + 0.5 * h, t[1:]
    u0, v0, _ = probe.sample(x0, y0, t0)
    x = x0 + np.concatenate(([0.0], np.cumsum(h * (wx + float(u0)))))
    y = y0 + np.concatenate(([0.0], np.cumsum(h * (wy + float(v0)))))
    for _ in range(max_sweeps):
        xi, yi = x[:-1], y[:-1]
        u1, v1, s1 = probe.sample(xi, yi, ti)
        u2, v2, s2 = probe.sample(xi + 0.5 * h * (wx + u1), yi + 0.5 * h * (wy + v1), tm)
        u3, v3, s3 = probe.sample(xi + 0.5 * h * (wx + u2), yi + 0.5 * h * (wy + v2), tm)
        u4, v4, s4 = probe.sample(xi + h * (wx + u3), yi + h * (wy + v3), te)
        xn = x0 + np.concatenate(([0.0], np.cumsum(h * (wx + (u1 + 2 * u2 + 2 * u3 + u4) / 6.0))))
        yn = y0 + np.concatenate(([0.0], np.cumsum(h * (wy + (v1 + 2 * v2 + 2 * v3 + v4) / 6.0))))
        moved = max(float(np.max(np.abs(xn - x))), float(np.max(np.abs(yn - y))))
        x, y = xn, yn
        if moved < tol_m:
            return _finish(x, y, t, wx, wy, h, (s1, s2, s3, s4))
    return rk4_path_stepwise(probe, x0, y0, t0, h, wx, wy)


def rk4_path_stepwise(probe: FlowProbe, x0: float, y0: float, t0: float, h: float, wx, wy) -> Path:
    """The same RK4, one step and one flow call per stage at a time: the plain reference."""
    n = len(wx)
    xs, ys = [float(x0)], [float(y0)]
    statuses = []
    x, y = float(x0), float(y0)
    for i in range(n):
        t = t0 + i * h
        a, b = float(wx[i]), float(wy[i])
        u1, v1, s1 = probe.sample(x, y, t)
        u2, v2, s2 = probe.sample(x + 0.5 * h * (a + u1), y + 0.5 * h * (b + v1), t + 0.5 * h)
        u3, v3, s3 = probe.sample(x + 0.5 * h * (a + u2), y + 0.5 * h * (b + v2), t + 0.5 * h)
        u4, v4, s4 = probe.sample(x + h * (a + u3), y + h * (b + v3), t + h)
        x += h * (a + float(u1 + 2 * u2 + 2 * u3 + u4) / 6.0)
        y += h * (b + float(v1 + 2 * v2 + 2 * v3 + v4) / 6.0)
        xs.append(x)
        ys.append(y)
        statuses.append(max(int(s1), int(s2), int(s3), int(s4)))
    st = np.array(statuses, dtype=np.int8)
    return _finish(np.array(xs), np.array(ys), t0 + h * np.arange(n + 1), np.asarray(wx), np.asarray(wy), h, (st,))


@dataclass(frozen=True)
class Steering:
    """What the glider's goto_list does over one dive: a heading per step and the waypoint index."""

    headings_rad: np.ndarray       # per step, clockwise from north in [0, 2π)
    indices: np.ndarray            # active waypoint index per step
    final_index: int
    achieved: tuple[int, ...]      # waypoint indices achieved (DR within the radius), in order


def steer(start_xy, waypoints_xy, index: int, n: int, h: float, speed_mps: float, radius_m: float,
          estimate: tuple[float, float] | None, correction: bool = False) -> Steering:
    """The glider's own steering by dead reckoning from `start_xy` (see the module docstring).

    `estimate` is its depth-averaged current estimate (None: none yet), part of its
    dead reckoning, and what it aims off by when `correction` is on. Waypoints are
    achieved in the order of the list and wrap around (num_legs_to_run -1).
    """
    x, y = float(start_xy[0]), float(start_xy[1])
    cx, cy = estimate if estimate is not None else (0.0, 0.0)
    aim = correction and estimate is not None
    headings = np.empty(n)
    indices = np.empty(n, dtype=int)
    achieved = []
    count = len(waypoints_xy)
    for i in range(n):
        wx, wy = waypoints_xy[index]
        if math.hypot(wx - x, wy - y) <= radius_m:
            achieved.append(index)
            index = (index + 1) % count
            wx, wy = waypoints_xy[index]
        if not aim:
            psi = wrap_heading(math.atan2(wx - x, wy - y))
        else:
            psi = flow_cancelling_heading((x, y), (wx, wy), (cx, cy), speed_mps)[0]
        headings[i] = psi
        indices[i] = index
        x += h * (speed_mps * math.sin(psi) + cx)
        y += h * (speed_mps * math.cos(psi) + cy)
    return Steering(headings, indices, index, tuple(achieved))


def mean_heading_deg(headings_rad) -> float:
    """Circular mean of compass headings, degrees in [0, 360)."""
    return math.degrees(math.atan2(float(np.mean(np.sin(headings_rad))), float(np.mean(np.cos(headings_rad))))) % 360.0
