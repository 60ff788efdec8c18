"""Flying one dive by dead reckoning, as the glider's goto_list does it.

Underwater the glider does not know where it is. It believes it is at

    DR(t) = its dive-start fix + its own through-water motion + c · (t − fix time)

with c its last depth-averaged current estimate (m_water_vx/vy; none before its
first dive). Every step it checks its goto_list against DR (achieving at most the
current waypoint), then steers for the current one (`engine.glider.steering`:
allowing for c when its current correction is on) and holds that heading over the
step. When the list completes it stops steering, keeps its last heading and
climbs: the dive ends `end_after_completion(elapsed)` after it began (gsim: the
climb from its depth; the planner, which knows no depths: at once).

The result is the through-water velocity per step; the true path follows from
integrating it through the flow (`engine.glider.integrate`). The headings never
depend on the true flow, which is why a whole dive can be flown before its path
is integrated.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from engine.glider.goto_list import Achieved, GotoList
from engine.glider.integrate import MAX_DT_S
from engine.glider.steering import heading_rad


@dataclass(frozen=True)
class DiveFlight:
    """What the glider did over one dive, before the flow moved it."""

    times: np.ndarray            # n+1 step times: the dive start to its end
    water_u: np.ndarray          # through-water velocity per step, m/s east
    water_v: np.ndarray          # ... and north
    headings_rad: np.ndarray     # per step, clockwise from north in [0, 2π)
    indices: np.ndarray          # the waypoint index steered for, per step
    achieved: tuple[tuple[float, Achieved], ...]   # (time, what), in order
    states: tuple[GotoList, ...]  # the goto_list just after each achievement (if asked for)
    completed_s: float | None    # seconds into the dive when the list completed
    goto: GotoList               # the goto_list at the end of the dive (the caller's own copy)
    water_dx: float              # through-water displacement over the dive as dead reckoning believes it, metres
    water_dy: float              # (the real one, with a heading bias, is the sum of water_u/v over the steps)

    @property
    def duration_s(self) -> float:
        return float(self.times[-1] - self.times[0])


def fly_dive(goto: GotoList, dr_fix: tuple[float, float, float], estimate: tuple[float, float] | None, *,
             correction: bool, speed_mps: float, t0: float, duration_s: float,
             end_after_completion: Callable[[float], float] | None = None, max_dt_s: float = MAX_DT_S,
             keep_states: bool = False, heading_bias_rad: float = 0.0,
             overrun: tuple[float, float] | None = None) -> DiveFlight:
    """Fly `goto` (not changed: the flight works on a copy) from `t0` for `duration_s` seconds.

    `dr_fix` is (x, y, time) of the fix dead reckoning starts from, in the frame of
    `goto`'s waypoints; `estimate` the glider's current estimate (None: none).
    Steps are `max_dt_s` long, the last one shorter. `heading_bias_rad`: the glider really
    flies this far clockwise of the heading it steers (a compass error); its dead reckoning
    believes the heading steered, and the flight's velocities are the real ones. `overrun`:
    (seconds into the dive, fraction): from then on it flies at that fraction of its speed (a
    dive that runs past its expected time: more yos at the same speed, or the same yos sunk
    more slowly; its dead reckoning measures the speed it flies).
    """
    if not speed_mps > 0:
        raise ValueError(f"glider speed must be positive, got {speed_mps!r}")
    goto = goto.copy()
    x0, y0, t_fix = (float(v) for v in dr_fix)
    cx, cy = (float(estimate[0]), float(estimate[1])) if estimate is not None else (0.0, 0.0)
    aim = (cx, cy) if correction and estimate is not None else None
    end_after = end_after_completion or (lambda elapsed: elapsed)
    radius = goto.radius_m
    t, t_end = float(t0), float(t0) + float(duration_s)
    times, us, vs, headings, indices = [t], [], [], [], []
    achieved, states = [], []
    completed_s = 0.0 if goto.completed else None
    if goto.completed:
        t_end = t + float(end_after(0.0))
    twx = twy = 0.0
    heading = 0.0
    wx, wy = goto.current_xy
    slow_at, slow_speed = (float(t0) + float(overrun[0]), speed_mps * float(overrun[1])) if overrun else (None, 0.0)
    speed = speed_mps
    # the step loop runs a quarter of a million times a simulated day: names bound locally
    hypot, sin, cos, steer = math.hypot, math.sin, math.cos, heading_rad
    add_time, add_u, add_v, add_heading, add_index = times.append, us.append, vs.append, headings.append, indices.append
    while t < t_end:
        if completed_s is None:
            bx = x0 + twx + cx * (t - t_fix)
            by = y0 + twy + cy * (t - t_fix)
            if hypot(wx - bx, wy - by) <= radius:
                a = goto.achieve(t)
                achieved.append((t, a))
                if keep_states:
                    states.append(goto.copy())
                if a.completed:
                    completed_s = t - t0
                    t_end = min(t_end, t0 + float(end_after(completed_s)))
                else:
                    wx, wy = goto.current_xy
            if completed_s is None:
                heading = steer(wx - bx, wy - by, speed_mps, aim)
        left = t_end - t
        dt = left if left < max_dt_s else max_dt_s     # min(max_dt_s, left)
        if slow_at is not None:
            if t < slow_at < t + dt:
                dt = slow_at - t                       # a step ends where the speed changes
            elif t >= slow_at:
                speed = slow_speed
        if dt <= 1e-9:
            break
        u, v = speed * sin(heading), speed * cos(heading)
        if heading_bias_rad:
            flown = heading + heading_bias_rad
            add_u(speed * sin(flown))
            add_v(speed * cos(flown))
        else:
            add_u(u)
            add_v(v)
        add_heading(heading)
        add_index(goto.index)
        twx += u * dt      # what dead reckoning believes
        twy += v * dt
        t = t + dt if t + dt < t_end else t_end
        add_time(t)
    return DiveFlight(
        times=np.array(times), water_u=np.array(us), water_v=np.array(vs), headings_rad=np.array(headings),
        indices=np.array(indices, dtype=int), achieved=tuple(achieved), states=tuple(states),
        completed_s=completed_s, goto=goto, water_dx=twx, water_dy=twy,
    )


def dead_reckoned(flight: DiveFlight, dr_fix: tuple[float, float, float],
                  estimate: tuple[float, float] | None) -> tuple[np.ndarray, np.ndarray]:
    """Where the glider believes it is at each of `flight.times` (x, y arrays), as `fly_dive` reckoned it.

    Its dead reckoning runs on the heading it steered (not the one a compass error really
    flies), at the speed it flew, plus its current estimate since the fix: the planner asks
    where that belief will be when the glider truly is somewhere (a turn point is achieved
    by belief, not by position).
    """
    x0, y0, t_fix = (float(v) for v in dr_fix)
    cx, cy = (float(estimate[0]), float(estimate[1])) if estimate is not None else (0.0, 0.0)
    dt = np.diff(flight.times)
    speed = np.hypot(flight.water_u, flight.water_v)
    wx = np.concatenate(([0.0], np.cumsum(speed * np.sin(flight.headings_rad) * dt)))
    wy = np.concatenate(([0.0], np.cumsum(speed * np.cos(flight.headings_rad) * dt)))
    return x0 + wx + cx * (flight.times - t_fix), y0 + wy + cy * (flight.times - t_fix)


def measured_current(flight: DiveFlight, path) -> tuple[float, float]:
    """The current the glider will report for a dive flown as `flight` along `path` (engine.glider.integrate.Path).

    Its estimate is whatever its dead reckoning cannot explain: where it got to less where it believes it flew
    through the water, over the dive's time. That is the flow along the path, plus the part of its own motion
    a compass error hides from it (none without one).
    """
    d = path.duration_s
    if d <= 0:
        return 0.0, 0.0
    return (float(path.x[-1] - path.x[0] - flight.water_dx) / d, float(path.y[-1] - path.y[0] - flight.water_dy) / d)
