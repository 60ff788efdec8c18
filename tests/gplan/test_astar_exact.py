"""The steady-flow search is exact for its grid: the arrival a plain one-node-at-a-time Dijkstra finds.

The search expands whole passes of keys at once with a heuristic (`_Search._bands_whole`), so its
claim to the grid's optimum rests on the heuristic being consistent and a pass expanding again what
it improves. The reference here knows neither: it prices every lattice edge once with the search's
own integrator (`_Search.cross`, so both search the same graph) and runs heapq's Dijkstra with no
heuristic. Any steady flow: jets of any strength and direction, eddies either way round.
"""
from __future__ import annotations

import heapq
import sys
from pathlib import Path

import numpy as np
from hypothesis import given, settings as hsettings, strategies as st

from engine.flow.spec import flow_from_spec
from engine.glider.energy import SLOCUM
from engine.gplan.astar import AstarSettings, _Search

sys.path.insert(0, str(Path(__file__).resolve().parent))
from jet_sea import CENTRE, GLIDER, at  # noqa: E402

SETTINGS = AstarSettings(cells=24, margin_km=15, horizon_days=20, refine=1, optimise_headings=False)


def dijkstra_arrival_s(search: _Search) -> float:
    """The grid's earliest arrival on the target's circle, one node at a time from the start, no heuristic."""
    n, nx, ny = search.n, search.nx, search.ny
    lengths, ux, uy = search._lattice_edges()
    speed = float(search.sv[0])
    nodes = np.flatnonzero(search.usable)
    src, dst, heading = [], [], []
    for k, (di, dj) in enumerate(search.dirs):
        i, j = nodes % nx + di, nodes // nx + dj
        inside = (i >= 0) & (i < nx) & (j >= 0) & (j < ny)
        v = j * nx + i
        ok = inside & search.usable[np.where(inside, v, 0)]
        src.append(nodes[ok])
        dst.append(v[ok])
        heading.append(np.full(int(ok.sum()), k))
    src, dst, heading = np.concatenate(src), np.concatenate(dst), np.concatenate(heading)
    t0 = np.full(src.size, search.t0)
    arrival, _ = search.cross(search.node_x[src], search.node_y[src], t0, ux[heading], uy[heading],
                              lengths[heading], speed)
    near = np.flatnonzero(search._near_goal() & search.usable)
    ex, ey, span = search._goal_edges(near)
    goal_arrival, _ = search.cross(search.node_x[near], search.node_y[near], np.full(near.size, search.t0),
                                   ex, ey, span, speed)
    edges = [[] for _ in range(n + 1)]
    for a, b, t in zip(src, dst, arrival - search.t0):
        if np.isfinite(t):
            edges[a].append((b, t))
    for a, t in zip(near, goal_arrival - search.t0):
        if np.isfinite(t):
            edges[a].append((n, t))
    best = {search.start_node: 0.0}
    queue = [(0.0, search.start_node)]
    while queue:
        cost, u = heapq.heappop(queue)
        if u == n:
            return search.t0 + cost
        if cost > best.get(u, np.inf):
            continue
        for v, t in edges[u]:
            if cost + t < best.get(v, np.inf):
                best[v] = cost + t
                heapq.heappush(queue, (cost + t, v))
    return np.inf


steady_flows = st.one_of(
    st.builds(lambda peak, width, toward, off: {"type": "jet", "center": list(at(90, off)), "toward_deg": toward,
                                                "peak_mps": peak, "width_m": width, "profile": "gaussian"},
              st.floats(0.05, 0.8), st.floats(3_000, 20_000), st.floats(0, 360), st.floats(-15, 15)),
    st.builds(lambda speed, core, off, clockwise: {"type": "rankine_vortex", "center": list(at(0, off)),
                                                   "core_radius_m": core, "max_speed_mps": speed,
                                                   "rotation": "clockwise" if clockwise else "counterclockwise"},
              st.floats(0.05, 0.6), st.floats(3_000, 15_000), st.floats(-10, 10), st.booleans()),
)


@hsettings(max_examples=12, deadline=None)
@given(spec=steady_flows, bearing=st.floats(0, 360))
def test_the_steady_search_arrives_when_dijkstra_says(spec, bearing):
    start, target = at(bearing, 25), at(bearing + 180, 25)
    search = _Search(start, 0.0, target, 500.0, GLIDER, flow_from_spec(spec), SETTINGS, None, SLOCUM)
    assert search.steady
    route = search.run()
    reference = dijkstra_arrival_s(search)
    if not np.isfinite(reference):
        assert not route.feasible
        return
    assert route.feasible, route.reason
    grid_arrival = route.grid_points[-1][2]
    assert abs(grid_arrival - reference) <= 1e-6 * (reference - search.t0), (grid_arrival, reference)


def test_the_reference_tells_a_search_that_stops_early():
    """The comparison can fail: the same grid searched with a heuristic that overestimates is later."""
    spec = {"type": "rankine_vortex", "center": list(CENTRE), "core_radius_m": 8_000, "max_speed_mps": 0.4}
    start, target = at(270, 25), at(90, 25)
    search = _Search(start, 0.0, target, 500.0, GLIDER, flow_from_spec(spec), SETTINGS, None, SLOCUM)
    reference = dijkstra_arrival_s(search)
    inflated = _Search(start, 0.0, target, 500.0, GLIDER, flow_from_spec(spec), SETTINGS, None, SLOCUM)
    inflated.max_flow = -0.2        # V = s - 0.2 m/s: h several times the true cost to go, not admissible
    route = inflated.run()
    assert route.feasible
    assert route.grid_points[-1][2] > reference * (1 + 1e-6)
