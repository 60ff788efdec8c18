"""Many dives at once, each steering for one far waypoint by dead reckoning (the law of `engine.glider.dive`).

`fly_dive` flies one dive step by step, with everything the goto_list does. The route
optimiser (`engine.gplan.refine`) needs the through-water motion of every dive of a dozen
candidate routes at every iteration, where the only thing that matters is the heading the
glider holds: with its current correction off it points from its dead-reckoned position
at the waypoint, and that position moves with its own estimate c, so the heading swings
over the dive (4-8 degrees in a 0.3 m/s cross-current toward a waypoint 27 km off), which
bends the track and costs speed. This is the same law, vectorised over the dives: the
same steps of `max_dt_s` (the last shorter), each held from its start, the heading
`engine.glider.steering` gives with nothing allowed for (pointing at the waypoint).

Not modelled: the current correction on (the optimiser flies its dives with it off, so that
law stays in `steering.heading_rad` alone), and, because the far waypoints it is for are never
reached in one dive, the waypoint achieved (the list completing, the glider climbing) and the
on-waypoint rule.
"""
from __future__ import annotations

import math

import numpy as np

from engine.glider.integrate import MAX_DT_S


def step_offsets(duration_s: float, max_dt_s: float = MAX_DT_S) -> np.ndarray:
    """The dive's step times from its start, as `fly_dive` takes them (every step max_dt_s, the last shorter)."""
    n = max(1, math.ceil(duration_s / max_dt_s - 1e-9))
    return np.minimum(np.arange(n + 1) * max_dt_s, duration_s)


def water_displacement(wx, wy, cx, cy, speed_mps: float, duration_s: float, *,
                       max_dt_s: float = MAX_DT_S, at=None):
    """Through-water displacement so far (east, north metres) at each step time, for dives of any array shape.

    `wx, wy`: each dive's waypoint relative to where it dives (where dead reckoning starts);
    `cx, cy`: the current estimate the glider has on that dive (zero: none). Returns
    (times from the dive's start (n+1,), dx (shape + (n+1,)), dy (same)); with `at` (times
    from the dive's start, ascending) the displacement only at those times, linear within a step.
    """
    wx, wy, cx, cy = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (wx, wy, cx, cy)))
    shape = wx.shape
    wx, wy, cx, cy = (a.ravel() for a in (wx, wy, cx, cy))
    times = step_offsets(duration_s, max_dt_s)
    out_t = times if at is None else np.asarray(at, dtype=float)
    dx = np.zeros((out_t.size, wx.size))      # time-major: each record is one contiguous row
    dy = np.zeros_like(dx)
    k = 0
    while k < out_t.size and out_t[k] <= times[0]:
        k += 1
    _pointing(wx, wy, cx, cy, float(speed_mps), times, out_t, k, dx, dy)
    return out_t, np.moveaxis(dx, 0, -1).reshape(shape + (out_t.size,)), \
        np.moveaxis(dy, 0, -1).reshape(shape + (out_t.size,))


def _pointing(wx, wy, cx, cy, s, times, out_t, k, dx, dy):
    """`water_displacement`'s steps, into dx, dy from record k on.

    The glider points at the waypoint from where dead reckoning believes it is, so the
    line of sight l = w - (its displacement) - c t is all it needs: each step
    l -= s dt l/|l| + c dt, a few operations in place per step (the route optimiser flies
    hundreds of dives 240 steps each, at every iteration).
    """
    lx, ly = wx.copy(), wy.copy()          # at t = 0 the line of sight is the waypoint itself
    r, f = np.empty_like(lx), np.empty_like(lx)
    drift = {}                             # c dt, per step length (all max_dt_s but the last)
    for i in range(times.size - 1):
        t, dt = times[i], times[i + 1] - times[i]
        np.multiply(lx, lx, out=r)
        np.multiply(ly, ly, out=f)
        r += f
        np.sqrt(r, out=r)
        np.maximum(r, 1e-12, out=r)
        while k < out_t.size and out_t[k] <= times[i + 1]:
            g = s * (out_t[k] - t) / r      # the displacement so far plus this step's share of it
            dx[k] = wx - lx - cx * t + g * lx
            dy[k] = wy - ly - cy * t + g * ly
            k += 1
        if dt not in drift:
            drift[dt] = (cx * dt, cy * dt)
        ddx, ddy = drift[dt]
        np.divide(-s * dt, r, out=f)
        f += 1.0                            # l (1 - s dt / |l|) - c dt
        lx *= f
        lx -= ddx
        ly *= f
        ly -= ddy
