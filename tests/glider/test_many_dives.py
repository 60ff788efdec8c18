"""Many dives at once (the route optimiser's glider) fly exactly what `fly_dive` flies, one dive at a time."""
from __future__ import annotations

import numpy as np

from engine.geo import LocalFrame
from engine.glider.dive import fly_dive
from engine.glider.goto_list import GotoList, WaypointList
from engine.glider.many_dives import water_displacement

FRAME = LocalFrame(32.0, -65.0)
T0 = 1717200000.0


def one_dive(wx, wy, estimate, correction, duration_s=14400.0):
    lat, lon = FRAME.to_latlon(wx, wy)
    goto = GotoList(WaypointList(((float(lat), float(lon)),), num_legs_to_run=-2, source="test"), FRAME, 0.0, 0.0, T0)
    f = fly_dive(goto, (0.0, 0.0, T0), estimate, correction=correction, speed_mps=0.3, t0=T0, duration_s=duration_s)
    steps = np.diff(f.times)
    return np.concatenate([[0.0], np.cumsum(f.water_u * steps)]), np.concatenate([[0.0], np.cumsum(f.water_v * steps)])


def test_a_swinging_heading_toward_a_far_waypoint_is_the_glider_models_to_the_centimetre():
    # a 0.3-0.45 m/s estimate across the line to a waypoint 27 km off: the heading swings by degrees
    waypoints = [(26500.0, 3200.0), (-12000.0, 24000.0), (5000.0, -26000.0)]
    estimates = [(0.14, -0.2), (0.3, 0.1), (-0.25, -0.35)]
    wx = np.array([[w[0] for w in waypoints]] * len(estimates))
    wy = np.array([[w[1] for w in waypoints]] * len(estimates))
    cx = np.array([[e[0]] * len(waypoints) for e in estimates])
    cy = np.array([[e[1]] * len(waypoints) for e in estimates])
    times, dx, dy = water_displacement(wx, wy, cx, cy, 0.3, 14400.0)
    assert times.size == 241 and dx.shape == (3, 3, 241)
    at = np.array([0.0, 590.0, 600.0, 7230.0, 14400.0])
    _, ax, ay = water_displacement(wx, wy, cx, cy, 0.3, 14400.0, at=at)
    swings = []
    for i, e in enumerate(estimates):
        for j, w in enumerate(waypoints):
            ex, ey = one_dive(*w, e, correction=False)
            assert np.max(np.hypot(dx[i, j] - ex, dy[i, j] - ey)) < 0.01
            assert np.hypot(ax[i, j] - np.interp(at, times, ex), ay[i, j] - np.interp(at, times, ey)).max() < 0.01
            heading = np.degrees(np.arctan2(np.diff(ex), np.diff(ey)))
            swings.append(np.ptp(heading))
    assert max(swings) > 4.0     # it does swing: a constant heading would be kilometres off these
