"""The search is exact for its grid: the arrival a plain one-node-at-a-time Dijkstra finds.

The search expands whole passes of keys at once with a heuristic (`_Search._bands_whole` in a steady
flow, `_bands_lazy` with its edges integrated only as far as each pass needs in one that changes), so
its claim to the grid's optimum rests on the heuristic being consistent and a pass expanding again what
it improves. The references here know neither and run heapq's Dijkstra with no heuristic. In a steady
flow every lattice edge is priced once with the search's own integrator (`_Search.cross`, so both
search the same graph): any jet, eddies either way round. In a flow that changes, the edges out of a
node are integrated whole when it is taken off the heap, at the time it is reached, sub-step by
sub-step with the search's `_substep`: tides of any size, turning and phase, and tidal streams.
"""
from __future__ import annotations

import dataclasses
import heapq
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import example, given, settings as hsettings, strategies as st

from engine.flow.spec import flow_from_spec
from engine.glider.energy import SLOCUM
from engine.gplan.astar import LATE_SLACK, SLOW_EDGE_FACTOR, UNFLOWN, AstarSettings, _Search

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
    arrives_as(search.run(), dijkstra_arrival_s(search), search.t0)


def arrives_as(route, reference: float, t0: float):
    """The search's grid route reaches the target's circle when the reference says, or neither does."""
    if not np.isfinite(reference):
        assert not route.feasible
        return
    assert route.feasible, route.reason
    grid_arrival = route.grid_points[-1][2]
    assert abs(grid_arrival - reference) <= 1e-6 * (reference - t0), (grid_arrival, reference)


def test_an_eddy_no_wider_than_a_cell_is_searched_exactly():
    """A 3 km eddy on 3 km cells peaks between the nodes its current is bounded from: without a margin for that
    (`astar.SPREAD_MARGIN`) the search's bound along a heading is too small and its route 0.1 % late."""
    spec = {"type": "rankine_vortex", "center": list(CENTRE), "core_radius_m": 3_000, "max_speed_mps": 0.1875}
    start, target = at(0, 25), at(180, 25)
    search = _Search(start, 0.0, target, 500.0, GLIDER, flow_from_spec(spec), SETTINGS, None, SLOCUM)
    reference = dijkstra_arrival_s(search)
    assert np.isfinite(reference)
    arrives_as(search.run(), reference, search.t0)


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


def edge_arrivals(search: _Search, node: int, t: float, ex, ey, length) -> np.ndarray:
    """Arrival times of edges leaving `node` at time t along units (ex, ey) for `length` m (inf: blocked), each
    integrated whole, as the search's pool integrates an edge: its first ground speed from the flow at the node,
    then the search's sub-steps a call at a time, dropped when too slow or after the horizon."""
    s = float(search.sv[0])
    m = ex.size
    x0, y0 = np.full(m, search.node_x[node]), np.full(m, search.node_y[node])
    fu, fv, _ = search.flow.sample(x0, y0, np.full(m, t))
    w = search._speed_guess(ex, ey, fu, fv, s)
    limit = t + SLOW_EDGE_FACTOR * length / s
    arrival, d, now = np.full(m, np.inf), np.zeros(m), np.full(m, t)
    going = np.arange(m)
    while going.size:
        made, tn, wn, fin, cause = search._substep(x0[going] + ex[going] * d[going], y0[going] + ey[going] * d[going],
                                                   ex[going], ey[going], length[going] - d[going], now[going],
                                                   w[going], np.full(going.size, s))
        ok = (cause == 0) & (tn <= limit[going]) & (tn <= search.t_end)
        arrival[going[ok & fin]] = tn[ok & fin]
        on = ok & ~fin
        d[going[on]] += made[on]
        now[going[on]], w[going[on]] = tn[on], wn[on]
        going = going[on]
    return arrival


def time_dependent_dijkstra_arrival_s(search: _Search) -> float:
    """The grid's earliest arrival on the target's circle, each node's edges flown from when it is reached."""
    n, nx, ny = search.n, search.nx, search.ny
    lengths, ux, uy = search._lattice_edges()
    near = search._near_goal()
    best = {search.start_node: search.t0}
    queue = [(search.t0, search.start_node)]
    done = set()
    while queue:
        t, u = heapq.heappop(queue)
        if u == n:
            return t
        if u in done:
            continue
        done.add(u)
        i, j = u % nx + search.dirs[:, 0], u // nx + search.dirs[:, 1]
        inside = (i >= 0) & (i < nx) & (j >= 0) & (j < ny)
        k = np.flatnonzero(inside)
        dst = list(j[k] * nx + i[k])
        arrive = list(edge_arrivals(search, u, t, ux[k], uy[k], lengths[k]))
        if near[u]:
            ex, ey, span = search._goal_edges(np.array([u]))
            dst.append(n)
            arrive.append(edge_arrivals(search, u, t, ex, ey, span)[0])
        for v, a in zip(dst, arrive):
            # an edge that crosses an unusable node is blocked by the integrator itself (its sub-steps' cells)
            if v < n and not search.usable[v]:
                continue
            if a < best.get(v, np.inf):
                best[v] = a
                heapq.heappush(queue, (a, v))
    return np.inf


changing_flows = st.one_of(
    st.builds(lambda major, ratio, axis, phase, grad, lag: {
        "type": "tide", "major_mps": major, "minor_mps": major * ratio, "major_axis_deg": axis, "phase_deg": phase,
        "reference": list(CENTRE), "amplitude_gradient_per_km": [grad, -grad / 2],
        "phase_gradient_deg_per_km": [lag, 0.0]},
        st.floats(0.05, 0.45), st.floats(-1, 1), st.floats(0, 360), st.floats(0, 360), st.floats(-0.02, 0.02),
        st.floats(-3, 3)),
    st.builds(lambda peak, width, toward, off, phase: {
        "type": "tidal_stream", "period_s": 44712, "phase_deg": phase,
        "field": {"type": "jet", "center": list(at(90, off)), "toward_deg": toward, "peak_mps": peak,
                  "width_m": width, "profile": "gaussian"}},
        st.floats(0.1, 0.8), st.floats(3_000, 20_000), st.floats(0, 360), st.floats(-15, 15), st.floats(0, 360)),
    st.builds(lambda peak, toward, major: {"type": "sum", "fields": [
        {"type": "tide", "major_mps": major, "minor_mps": 0.7 * major, "major_axis_deg": 30},
        {"type": "jet", "center": list(CENTRE), "toward_deg": toward, "peak_mps": peak, "width_m": 8_000,
         "profile": "gaussian"}]},
        st.floats(0.1, 0.6), st.floats(0, 360), st.floats(0.05, 0.3)),
)


def _stream(phase_deg, width_m, toward_deg=0.0, at_km=None, peak_mps=0.5):
    return {"type": "tidal_stream", "period_s": 44712, "phase_deg": phase_deg,
            "field": {"type": "jet", "center": list(CENTRE if at_km is None else at(90, at_km)),
                      "toward_deg": toward_deg, "peak_mps": peak_mps,
                      "width_m": width_m, "profile": "gaussian"}}


# streams stronger than the glider where a leg could not be flown from when the glider got there: the route flown
# more finely than the search's edges, and its shortcuts kept whatever came after them; then a label kept through
# a node reached sooner since, from where the edge into it was blocked (also sooner than Dijkstra)
_UNFLYABLE = [(_stream(299.0, 6300.0, toward_deg=226.0, at_km=-10.0, peak_mps=0.66), 88.0, 6.1),
              (_stream(180.8, 3639.0, toward_deg=36.9, at_km=0.7, peak_mps=0.51), 308.2, 5.37)]
# ... where a shortcut that arrives sooner leaves the glider where the next leg cannot be flown then, or where the
# route flown in order from it arrives later than the grid's own
_SHORTCUT_SPOILS = [(_stream(158.6, 7988.0, toward_deg=151.7, at_km=8.1, peak_mps=0.59), 27.3, 3.44),
                    (_stream(160.3, 5999.0, toward_deg=178.6, at_km=-8.1, peak_mps=0.57), 58.3, 4.73)]
# ... and where a grid leg cannot be flown even from the grid's own time (the route says how many: UNFLOWN)
_UNFLOWN_LEG = (_stream(336.0, 4459.0, toward_deg=304.2, at_km=-4.0, peak_mps=0.78), 143.8, 11.63)


@hsettings(max_examples=10, deadline=None)
@given(spec=changing_flows, bearing=st.floats(0, 360), start_h=st.floats(0, 12.42))
# streams stronger than the glider, where an edge that left a label since improved (a later start, arriving
# sooner) gave a route where Dijkstra has none, none where it has one, or one sooner than its
@example(spec=_stream(13.0, 13168.0), bearing=30.0, start_h=3.0)
@example(spec=_stream(0.0, 14761.0), bearing=0.0, start_h=3.0)
@example(spec=_stream(15.0, 12534.0, toward_deg=1.0), bearing=12.0, start_h=0.0)
# ... and a label kept through a node reached sooner since, from where the edge into it was blocked
@example(*_UNFLYABLE[1])
def test_the_search_through_a_changing_flow_arrives_when_dijkstra_says(spec, bearing, start_h):
    start, target = at(bearing, 20), at(bearing + 180, 20)
    search = _Search(start, start_h * 3600.0, target, 500.0, GLIDER, flow_from_spec(spec),
                     AstarSettings(cells=16, margin_km=10, horizon_days=3, refine=1, optimise_headings=False),
                     None, SLOCUM)
    assert not search.steady
    arrives_as(search.run(), time_dependent_dijkstra_arrival_s(search), search.t0)


def edges_never_sooner_than_bounded(search: _Search, nodes, after_s) -> int:
    """Every lattice edge from `nodes`, leaving at t0 + each of `after_s`, flown sub-step by sub-step: at no step of
    the way does it arrive before the search's bound (`_Search._reach`) says it can. The checks made."""
    reach = search._reach()
    lengths, ux, uy = search._lattice_edges()
    s = float(search.sv[0])
    checked = 0
    for node in nodes:
        rows = reach.rows(np.full(len(search.dirs), node), np.arange(len(search.dirs)), 0)
        for t in search.t0 + np.asarray(after_s):
            arrival = edge_arrivals(search, node, t, ux, uy, lengths)
            m = ux.size
            x0, y0 = np.full(m, search.node_x[node]), np.full(m, search.node_y[node])
            fu, fv, _ = search.flow.sample(x0, y0, np.full(m, t))
            w = search._speed_guess(ux, uy, fu, fv, s)
            d, now, going = np.zeros(m), np.full(m, t), np.flatnonzero(np.isfinite(arrival))
            while going.size:
                soonest = reach.soonest(rows[going], now[going], lengths[going] - d[going])
                assert np.all(soonest <= arrival[going] + 1e-6), (node, t, np.max(soonest - arrival[going]))
                checked += going.size
                made, tn, wn, fin, _ = search._substep(x0[going] + ux[going] * d[going],
                                                       y0[going] + uy[going] * d[going], ux[going], uy[going],
                                                       lengths[going] - d[going], now[going], w[going],
                                                       np.full(going.size, s))
                on = ~fin
                d[going[on]] += made[on]
                now[going[on]], w[going[on]] = tn[on], wn[on]
                going = going[on]
    return checked


@hsettings(max_examples=4, deadline=None)
@given(spec=changing_flows, bearing=st.floats(0, 360), start_h=st.floats(0, 12.42))
# a stream 3 km wide between nodes 7.5 km apart: the scan looked for currents at the nodes alone
@example(spec=_stream(0.0, 3000.0, at_km=3.0), bearing=0.0, start_h=0.0)
def test_no_edge_under_way_arrives_sooner_than_the_search_bounds_it(spec, bearing, start_h):
    """The lazy search drops an edge, or leaves it, on the soonest it can arrive (`_Search._reach`): flown sub-step
    by sub-step from every node at several times, no edge arrives before that bound at any step of the way."""
    start, target = at(bearing, 20), at(bearing + 180, 20)
    search = _Search(start, start_h * 3600.0, target, 500.0, GLIDER, flow_from_spec(spec),
                     AstarSettings(cells=8, margin_km=10, horizon_days=1, refine=1, optimise_headings=False),
                     None, SLOCUM)
    assert edges_never_sooner_than_bounded(search, np.flatnonzero(search.usable), np.arange(0.0, 12 * 3600.0,
                                                                                            4 * 3600.0)) > 0


# a tide the same everywhere plus a current the same at all times: the bound tile by tile (`_Search._split_reach`)
split_flows = st.builds(lambda major, ratio, axis, phase, peak, width, toward, off: {"type": "sum", "fields": [
    {"type": "tide", "major_mps": major, "minor_mps": major * ratio, "major_axis_deg": axis, "phase_deg": phase},
    {"type": "jet", "center": list(at(90, off)), "toward_deg": toward, "peak_mps": peak, "width_m": width,
     "profile": "gaussian"}]},
    st.floats(0.05, 0.45), st.floats(-1, 1), st.floats(0, 360), st.floats(0, 360), st.floats(0.05, 0.8),
    st.floats(1_500, 20_000), st.floats(0, 360), st.floats(-15, 15))


def bounded_tile_by_tile(spec, bearing, start_h, seed):
    """On a grid of 60 cells (twelve tiles a side), no edge from any of 40 nodes arrives before the bound at any
    step of the way: the search's reach."""
    start, target = at(bearing, 20), at(bearing + 180, 20)
    search = _Search(start, start_h * 3600.0, target, 500.0, GLIDER, flow_from_spec(spec),
                     AstarSettings(cells=60, margin_km=10, horizon_days=1, refine=1, optimise_headings=False),
                     None, SLOCUM)
    nodes = np.random.default_rng(seed).choice(np.flatnonzero(search.usable), 40, replace=False)
    assert edges_never_sooner_than_bounded(search, nodes, [0.0, 5 * 3600.0]) > 0
    return search._reach()


_CROSS_TIDE_BESIDE_A_NARROW_JET = {"type": "sum", "fields": [
    {"type": "tide", "major_mps": 0.28, "minor_mps": 0.05, "major_axis_deg": 0.0, "phase_deg": 90.0},
    {"type": "jet", "center": list(at(90, 3.0)), "toward_deg": 0.0, "peak_mps": 0.6, "width_m": 1_500,
     "profile": "gaussian"}]}


@hsettings(max_examples=5, deadline=None)
@given(spec=split_flows, bearing=st.floats(0, 360), start_h=st.floats(0, 12.42), seed=st.integers(0, 2**31))
def test_a_tide_and_a_steady_current_are_bounded_tile_by_tile(spec, bearing, start_h, seed):
    """Where the forecast is a tide the same everywhere plus a current the same at all times, an edge is bounded by
    the tide then and the current near it, after the cross-current it must cancel (`_Search._tiled_reach`; where
    the tiles differ too much, by the largest currents anywhere)."""
    bounded_tile_by_tile(spec, bearing, start_h, seed)


def test_a_cross_tide_beside_a_narrow_jet_is_bounded_tile_by_tile():
    """A cross-tide near the glider's speed beside a jet narrower than two cells, across the route: the bound is
    the tiles' (more bound classes than headings), and no edge beats it."""
    reach = bounded_tile_by_tile(_CROSS_TIDE_BESIDE_A_NARROW_JET, 90.0, 2.0, 1)
    assert reach.count > len(reach.classes[0]) and len(np.unique(reach.tile)) >= 50


def fly_leg(search: _Search, a, b, t: float, last: bool) -> float:
    """The arrival flying from route point a (lat, lon, ...) at time t to point b (`last`: to the target's circle
    about it); inf where it cannot be flown then."""
    x, y = search.frame.to_xy(np.array([a[0], b[0]]), np.array([a[1], b[1]]))
    x, y = np.atleast_1d(x).astype(float), np.atleast_1d(y).astype(float)
    dx, dy = x[1] - x[0], y[1] - y[0]
    length = float(np.hypot(dx, dy))
    span = length - search.radius if last else length
    arrival, _ = search.cross(x[:1], y[:1], np.array([t]), np.array([dx / length]), np.array([dy / length]),
                              np.array([max(span, 1e-6)]), search.sv[0])
    return float(arrival[0])


def flown_in_order(search: _Search, route) -> list:
    """Each leg of the route flown from when the glider gets to its start, the legs before it flown first: the
    arrival (inf where it cannot be flown then; after it, the route's own time is taken to go on)."""
    points = route.points
    t, arrivals = points[0][2], []
    for a in range(len(points) - 1):
        arrivals.append(fly_leg(search, points[a], points[a + 1], t, a == len(points) - 2))
        t = arrivals[-1] if np.isfinite(arrivals[-1]) else points[a + 1][2]
    return arrivals


@hsettings(max_examples=10, deadline=None)
@given(spec=changing_flows, bearing=st.floats(0, 360), start_h=st.floats(0, 12.42))
@example(*_UNFLYABLE[0])
@example(*_UNFLYABLE[1])
@example(*_SHORTCUT_SPOILS[0])
@example(*_SHORTCUT_SPOILS[1])
@example(*_UNFLOWN_LEG)
def test_a_route_flown_in_order_arrives_when_it_says_and_no_later_than_its_grid_route(spec, bearing, start_h):
    """One label a node is not the whole truth where a later start arrives sooner: a shortcut that arrives sooner
    can leave the glider where the next leg cannot be flown then, or later at the end. Flown leg after leg from
    the start, every leg arrives when the route says, or the route says how many do not (the route is flown more
    finely than the search's edges: legs of the grid's own, which no shortcut given up would fly); and the route
    arrives no later than the grid's own legs flown so, or than the grid's labels by more than the two
    integrations' difference (`astar.LATE_SLACK`), unless it has fewer legs it cannot fly than they have."""
    start, target = at(bearing, 20), at(bearing + 180, 20)
    search = _Search(start, start_h * 3600.0, target, 500.0, GLIDER, flow_from_spec(spec),
                     AstarSettings(cells=16, margin_km=10, horizon_days=3, refine=1, optimise_headings=False),
                     None, SLOCUM)
    route = search.run()
    if not route.feasible:
        return
    arrivals = flown_in_order(search, route)
    blocked = sum(1 for a in arrivals if not np.isfinite(a))
    said = UNFLOWN.format(blocked)
    assert (said in route.reason) if blocked else ("cannot be flown" not in route.reason), route.reason
    grid = route.grid_points
    own = flown_in_order(search, dataclasses.replace(route, points=grid))   # the grid's own legs flown in order
    reached = [grid[0][2]] + [a if np.isfinite(a) else p[2] for a, p in zip(own, grid[1:])]
    for a, point, before in zip(arrivals, route.points[1:], route.points):
        if np.isfinite(a):    # (to a millisecond: the points in lat/lon and back move the track by nanometres,
            # which near the edge of what the glider can cross moves the time by microseconds)
            assert a == pytest.approx(point[2], abs=1e-3)
        else:    # a leg that cannot be flown is the grid's own, which cannot be flown from the grid's label's time,
            # or from when its own legs flown in order get there: no shortcut given up would have flown it
            g = [k for k, p in enumerate(grid) if p[:2] == before[:2]]
            assert g and grid[g[0] + 1][:2] == point[:2], (before, point)
            k = g[0]
            tries = [fly_leg(search, grid[k], grid[k + 1], t, k == len(grid) - 2) for t in (grid[k][2], reached[k])]
            assert not all(np.isfinite(tries)), (before, point, tries)
    if blocked < sum(1 for a in own if not np.isfinite(a)):
        return    # the grid's own legs cannot all be flown and the route's can: its time is the only one to go by
    own_arrival = own[-1] if np.isfinite(own[-1]) else grid[-1][2]
    labels = grid[-1][2] + LATE_SLACK * (grid[-1][2] - grid[0][2])
    assert route.arrival_s <= max(own_arrival, labels) + 1e-6, (route.arrival_s, own_arrival, labels)


class _EveryShortcutFlownFinely(_Search):
    """The search with no screening: every shortcut the route's way, none first the search's way."""

    def cross(self, *args, coarse=False, **kwargs):
        return super().cross(*args, **kwargs)


@hsettings(max_examples=8, deadline=None)
@given(spec=changing_flows, bearing=st.floats(0, 360), start_h=st.floats(0, 12.42))
@example(spec={"type": "sum", "fields": [  # a shortcut the search's integration finds blocked and the route's flies
    {"type": "tide", "major_mps": 0.1543, "minor_mps": 0.7 * 0.1543, "major_axis_deg": 30},
    {"type": "jet", "center": list(CENTRE), "toward_deg": 297.5, "peak_mps": 0.372, "width_m": 8_000,
     "profile": "gaussian"}]}, bearing=205.0, start_h=8.4)
def test_screening_the_shortcuts_the_searchs_way_gives_the_route_flying_each_finely_gives(spec, bearing, start_h):
    """Smoothing a route through a flow that changes, every shortcut is first flown the search's cheaper way and
    only those it finds no more than `astar.SCREEN_SLACK` dearer than the route, or blocked, are flown finely: the
    route is the one flying every shortcut finely gives, to the bit."""
    start, target = at(bearing, 20), at(bearing + 180, 20)
    routes = [kind(start, start_h * 3600.0, target, 500.0, GLIDER, flow_from_spec(spec),
                   AstarSettings(cells=16, margin_km=10, horizon_days=3, refine=1, optimise_headings=False),
                   None, SLOCUM).run() for kind in (_Search, _EveryShortcutFlownFinely)]
    assert routes[0].points == routes[1].points
    assert routes[0].reason == routes[1].reason
