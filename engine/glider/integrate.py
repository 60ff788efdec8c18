"""The glider's true motion: through-water velocity plus the flow, integrated with classic RK4.

Ground velocity = (wx[i], wy[i]) + f(x, t) over step i, from times[i] to times[i+1]
(steps of any length; `step_times` makes them at most 60 s with chosen times as
step ends). The through-water velocity is held over each step: the glider's
headings come from its own dead reckoning (`engine.glider.dive`), never from the
true flow, so a whole dive's velocities are known before its path is.

`rk4_path` finds the RK4 recurrence's solution by sweeps over the whole path:
evaluate the flow at every stage point of every step in one vectorised call,
rebuild the path, repeat until it stops moving. The answer is the one stepping
one RK4 step at a time gives (`rk4_path_stepwise`, kept as the reference), tens of
times faster. On ocean scales (flow gradient x dive time small) a few sweeps
converge; where they do not, it falls back to stepping.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from engine.flow.base import FlowStatus
from engine.glider.flow_frame import FlowInFrame

MAX_DT_S = 60.0
SWEEP_TOL_M = 1e-3       # metres the path may still move when the sweeps stop
MAX_SWEEPS = 40


@dataclass(frozen=True)
class Path:
    """Positions (x, y) metres at times t (n+1 points); flow statuses over the n steps."""

    x: np.ndarray
    y: np.ndarray
    t: np.ndarray
    water_x: float        # through-water displacement over the path, metres
    water_y: float
    worst_status: int     # worst FlowStatus met at any RK4 stage
    not_ok_steps: int     # steps with a stage where the flow had no value (taken as zero)

    @property
    def steps(self) -> int:
        return len(self.t) - 1

    @property
    def not_ok_fraction(self) -> float:
        return self.not_ok_steps / self.steps if self.steps else 0.0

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


def step_times(t0: float, t1: float, must=(), max_dt_s: float = MAX_DT_S) -> np.ndarray:
    """t0, t1 and every time in `must` between them, with no step longer than `max_dt_s` (equal pieces)."""
    marks = sorted({float(t0), float(t1), *(float(t) for t in must if t0 < t < t1)})
    out = [marks[0]]
    for a, b in zip(marks, marks[1:]):
        pieces = max(1, math.ceil((b - a) / max_dt_s - 1e-9))
        out.extend(a + (b - a) * k / pieces for k in range(1, pieces))
        out.append(b)
    return np.array(out)


def still_path(x: float, y: float, t: float) -> Path:
    """No time passes: a path of one point."""
    return Path(np.array([float(x)]), np.array([float(y)]), np.array([float(t)]), 0.0, 0.0, 0, 0)


def _finish(x, y, t, h, wx, wy, statuses) -> Path:
    worst = max((int(s.max()) for s in statuses if s.size), default=0)
    bad = np.zeros(len(h), dtype=bool)
    for s in statuses:
        bad |= np.broadcast_to(s != FlowStatus.OK, bad.shape)
    return Path(x=x, y=y, t=t, water_x=float(np.dot(h, wx)), water_y=float(np.dot(h, wy)),
                worst_status=worst, not_ok_steps=int(bad.sum()))


def rk4_path(flow: FlowInFrame, x0: float, y0: float, times, wx, wy, *,
             tol_m: float = SWEEP_TOL_M, max_sweeps: int = MAX_SWEEPS, sphere: bool = False) -> Path:
    """RK4 of ground velocity (wx[i], wy[i]) + flow over the steps between `times`, by sweeps.

    Each sweep places every stage point of every step from the last sweep's path and
    stage flows and samples them all in one flow call (per-call overhead, not the
    points, is what a sweep costs), until the path moves less than `tol_m`.
    `sphere`: the motion east is in the sphere's metres (`LocalFrame.east_scale` at each
    stage point), so the frame is exact however far north or south the path goes (gsim's
    true ocean); without it the frame's metre east is its origin parallel's everywhere.
    """
    return rk4_paths(flow, [(x0, y0, times, wx, wy)], tol_m=tol_m, max_sweeps=max_sweeps, sphere=sphere)[0]


class _Sweeping:
    """One path's state between sweeps of `rk4_paths`."""

    def __init__(self, x0, y0, times, wx, wy):
        self.x0, self.y0 = float(x0), float(y0)
        self.t = np.asarray(times, dtype=float)
        self.wx, self.wy = np.asarray(wx, dtype=float), np.asarray(wy, dtype=float)
        self.h = np.diff(self.t)
        self.n, self.half = len(self.h), 0.5 * np.diff(self.t)
        self.stage_t = np.concatenate([self.t[:-1], self.t[:-1] + self.half, self.t[:-1] + self.half, self.t[1:]])
        self.stage_wx = np.tile(self.wx, 4)

    def first_guess(self, u0: float, v0: float) -> None:
        """Through-water motion plus the flow where the path starts, at every stage."""
        h, n = self.h, self.n
        self.u = [np.full(n, u0)] * 4
        self.v = [np.full(n, v0)] * 4
        self.x = self.x0 + np.concatenate(([0.0], np.cumsum(h * (self.wx + u0))))
        self.y = self.y0 + np.concatenate(([0.0], np.cumsum(h * (self.wy + v0))))

    def stages(self):
        """Every stage point of every step, placed from the last sweep's path and stage flows."""
        h, half, wx, wy, u, v = self.h, self.half, self.wx, self.wy, self.u, self.v
        xi, yi = self.x[:-1], self.y[:-1]
        return (np.concatenate([xi, xi + half * (wx + u[0]), xi + half * (wx + u[1]), xi + h * (wx + u[2])]),
                np.concatenate([yi, yi + half * (wy + v[0]), yi + half * (wy + v[1]), yi + h * (wy + v[2])]))

    def sweep(self, su, sv, status, tol_m: float) -> Path | None:
        """The path rebuilt from its stage flows; the finished Path once it moved less than `tol_m`."""
        n, h = self.n, self.h
        u = self.u = [su[k * n:(k + 1) * n] for k in range(4)]
        v = self.v = [sv[k * n:(k + 1) * n] for k in range(4)]
        xn = self.x0 + np.concatenate(([0.0], np.cumsum(h * (self.wx + (u[0] + 2 * u[1] + 2 * u[2] + u[3]) / 6.0))))
        yn = self.y0 + np.concatenate(([0.0], np.cumsum(h * (self.wy + (v[0] + 2 * v[1] + 2 * v[2] + v[3]) / 6.0))))
        moved = max(float(np.max(np.abs(xn - self.x))), float(np.max(np.abs(yn - self.y))))
        self.x, self.y = xn, yn
        if moved < tol_m:
            return _finish(xn, yn, self.t, h, self.wx, self.wy, tuple(status[k * n:(k + 1) * n] for k in range(4)))
        return None


def rk4_paths(flow: FlowInFrame, paths, *, tol_m: float = SWEEP_TOL_M, max_sweeps: int = MAX_SWEEPS,
              sphere: bool = False) -> list[Path]:
    """`rk4_path` for many paths at once, each (x0, y0, times, wx, wy): one flow call per sweep for all of them.

    The planner weighs dozens of candidate dives from one place (station keeping's aim
    points): a flow call costs mostly its overhead, so they share each sweep's call. Each
    path is swept until it alone has converged, with the arithmetic `rk4_path` does for
    it alone: the flow is sampled point by point, so each Path is the one it would get.
    """
    out: list[Path | None] = [None] * len(paths)
    todo = {}
    for i, (x0, y0, times, wx, wy) in enumerate(paths):
        if len(times) < 2:
            out[i] = still_path(x0, y0, np.asarray(times, dtype=float)[0])
        else:
            todo[i] = _Sweeping(x0, y0, times, wx, wy)
    if todo:
        states = list(todo.values())
        u0, v0, _ = flow.sample(np.array([s.x0 for s in states]), np.array([s.y0 for s in states]),
                                np.array([s.t[0] for s in states]))
        for s, a, b in zip(states, u0, v0):
            s.first_guess(float(a), float(b))
    for _ in range(max_sweeps):
        if not todo:
            break
        placed = [s.stages() for s in todo.values()]
        sy = np.concatenate([p[1] for p in placed])
        su, sv, status = flow.sample(np.concatenate([p[0] for p in placed]), sy,
                                     np.concatenate([s.stage_t for s in todo.values()]))
        if sphere:   # the ground velocity east, water and flow alike, in frame metres: (w + u) x scale - w
            stage_wx = np.concatenate([s.stage_wx for s in todo.values()])
            su = (stage_wx + su) * flow.frame.east_scale(sy) - stage_wx
        start = 0
        for i, s in list(todo.items()):
            end = start + 4 * s.n
            done = s.sweep(su[start:end], sv[start:end], status[start:end], tol_m)
            start = end
            if done is not None:
                out[i] = done
                del todo[i]
    for i, s in todo.items():    # not converged: step it
        out[i] = rk4_path_stepwise(flow, s.x0, s.y0, s.t, s.wx, s.wy, sphere=sphere)
    return out


def rk4_path_stepwise(flow: FlowInFrame, x0: float, y0: float, times, wx, wy, *, sphere: bool = False) -> Path:
    """The same RK4, one step and one flow call per stage at a time: the plain reference."""
    t = np.asarray(times, dtype=float)
    n = len(t) - 1
    xs, ys = [float(x0)], [float(y0)]
    statuses = np.zeros(max(n, 0), dtype=np.int8)
    x, y = float(x0), float(y0)

    def sample(px, py, pt, a):
        u, v, status = flow.sample(px, py, pt)
        if sphere:
            u = (a + u) * flow.frame.east_scale(py) - a
        return u, v, status

    for i in range(n):
        ti, h = float(t[i]), float(t[i + 1] - t[i])
        a, b = float(wx[i]), float(wy[i])
        u1, v1, s1 = sample(x, y, ti, a)
        u2, v2, s2 = sample(x + 0.5 * h * (a + u1), y + 0.5 * h * (b + v1), ti + 0.5 * h, a)
        u3, v3, s3 = sample(x + 0.5 * h * (a + u2), y + 0.5 * h * (b + v2), ti + 0.5 * h, a)
        u4, v4, s4 = sample(x + h * (a + u3), y + h * (b + v3), ti + h, a)
        x += h * (a + float(u1 + 2 * u2 + 2 * u3 + u4) / 6.0)
        y += h * (b + float(v1 + 2 * v2 + 2 * v3 + v4) / 6.0)
        xs.append(x)
        ys.append(y)
        statuses[i] = max(int(s1), int(s2), int(s3), int(s4))
    if n <= 0:
        return still_path(x0, y0, t[0])
    return _finish(np.array(xs), np.array(ys), t, np.diff(t), np.asarray(wx, dtype=float)[:n],
                   np.asarray(wy, dtype=float)[:n], (statuses,))
