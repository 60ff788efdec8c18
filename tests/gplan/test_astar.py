"""The route planner (planner: astar): arrival times a pilot can trust, and a verdict when there is no route.

Reduced problems (tens of km, 40-80 cell grids) so the whole file runs in seconds;
the full-size figures are bench_astar.py's. The reference optimum is `optimum.py`'s
fan of Pontryagin extremals, which shares no code with the planner.
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

from engine.flow.analytic import Uniform
from engine.flow.spec import flow_from_spec
from engine.geo import LocalFrame
from engine.gplan.astar import AstarSettings, duty_speed, plan_route
from engine.gplan.model import Mission
from engine.gplan.route import plan_astar, predict_arrival
from engine.checks.safety import SafetyRules, point_in_polygon, segment_crosses_polygon

sys.path.insert(0, str(Path(__file__).resolve().parent))
from optimum import optimal_arrival_s  # noqa: E402
from jet_sea import CENTRE, GLIDER, at, jet_flow  # noqa: E402

FAST_REFERENCE = dict(dt_s=360.0, rays=120, rounds=3, refine_rays=24)


def zermelo_h(start, target, radius_m, flow_uv, speed):
    """Earliest arrival on the target's circle in a uniform steady current (Zermelo: a straight line).

    Everything reachable after t is a disc of radius s·t about the start carried by f·t:
    it first touches the circle of radius r about T when |T − f t| = s t + r. Into the
    circle's centre, along the line, this is docs/navigation.md's (|T| − r) / (sqrt(s² − f⊥²) + f∥)
    when r = 0; with r > 0 in a cross-current the first touch is a little off that line.
    """
    x, y = LocalFrame(*start).to_xy(*target)
    fu, fv = flow_uv
    a = fu * fu + fv * fv - speed * speed
    b = -2.0 * (x * fu + y * fv + speed * radius_m)
    c = x * x + y * y - radius_m * radius_m
    roots = sorted(r for r in np.roots([a, b, c]).real if r > 0)
    return roots[0] / 3600.0


@pytest.mark.parametrize("bearing, flow_uv", [(0, (0.1, 0.05)), (77, (0.1, 0.05)), (200, (-0.15, 0.0)),
                                              (135, (0.0, 0.2))])
def test_uniform_flow_arrives_when_zermelo_says(bearing, flow_uv):
    start, target = at(270, 30), at(bearing, 30, at(270, 30))
    route = plan_route(start, 0.0, target, 500.0, GLIDER, Uniform(*flow_uv), AstarSettings(cells=50, margin_km=15, refine=1))
    exact = zermelo_h(start, target, 500.0, flow_uv, duty_speed(GLIDER))
    assert route.feasible, route.reason
    assert route.duration_h == pytest.approx(exact, rel=0.015)
    assert route.duration_h >= exact * 0.999            # never faster than physics
    plan = plan_astar(start, 0.0, Mission("virtual_mooring", (target,), 500.0, planner="astar"), 0, GLIDER,
                      Uniform(*flow_uv), settings=AstarSettings(cells=50, margin_km=15, refine=1))
    # the glider model flying it, surfacings and all
    assert (plan.arrival_s / 3600.0) == pytest.approx(exact, rel=0.015)


def test_a_tide_is_never_surfed_faster_than_physics_allows():
    """Flow frozen at each edge's departure let plans ride a tide they would not meet (3-11 % too fast)."""
    start, target = at(270, 25), at(90, 25)
    tide = flow_from_spec({"type": "tide", "major_mps": 0.25, "minor_mps": 0.0, "major_axis_deg": 90, "epoch": 0})
    route = plan_route(start, 0.0, target, 500.0, GLIDER, tide, AstarSettings(cells=50, margin_km=10, refine=1))
    best, _ = optimal_arrival_s(start, 0.0, target, 500.0, GLIDER, tide, max_hours=80, **FAST_REFERENCE)
    assert route.feasible
    assert 0.995 * best / 3600.0 <= route.duration_h <= 1.035 * best / 3600.0   # the start is t = 0


def test_jet_crossing_within_3_5_percent_of_the_optimum_and_well_ahead_of_flow_cancelling():
    start, target = at(270, 40), at(90, 40)
    flow = jet_flow(0.2, 10_000)
    mission = Mission("virtual_mooring", (target,), 500.0, planner="astar")
    settings = AstarSettings(cells=60, margin_km=20, horizon_days=5)   # refined 3x, as configured
    plan = plan_astar(start, 0.0, mission, 0, GLIDER, flow, settings=settings)
    best, _ = optimal_arrival_s(start, 0.0, target, 500.0, GLIDER, flow, max_hours=120, **FAST_REFERENCE)
    tracked, _ = predict_arrival(start, 0.0, mission, 0, GLIDER, flow, None, rules=SafetyRules(), route=None,
                                 max_hours=150)
    assert plan.route.feasible, plan.route.reason
    assert best * 0.995 <= plan.arrival_s <= best * 1.035
    assert plan.arrival_s <= 0.92 * tracked           # at least 8 % sooner than the straight-line tracker
    # the route's own (grid) arrival agrees with the glider model's flight of it
    assert plan.route.arrival_s == pytest.approx(plan.arrival_s, rel=0.01)


def test_a_jet_stronger_than_the_glider_needs_more_than_16_headings_and_says_so():
    start, target = at(270, 30), at(90, 30)
    flow = jet_flow(0.75, 8_000, tide=False)
    sixteen = plan_route(start, 0.0, target, 500.0, GLIDER, flow,
                         AstarSettings(cells=60, neighbourhood=2, margin_km=30, horizon_days=6, refine=1))
    assert not sixteen.feasible and not sixteen.points
    assert "reachable set ends" in sixteen.reason and "a current stronger than the glider" in sixteen.reason
    # where it ends: on the near side of the jet
    near_side = float(sixteen.reason.split("ends ")[1].split(" km")[0])
    assert near_side > 20
    wide = plan_route(start, 0.0, target, 500.0, GLIDER, flow,
                      AstarSettings(cells=60, neighbourhood=3, margin_km=30, horizon_days=6, refine=1))
    assert wide.feasible, wide.reason
    lons = [p[1] for p in wide.points]
    assert min(lons) < CENTRE[1] < max(lons)           # it crosses the jet ...
    lats = [p[0] for p in wide.points]
    assert max(lats) > CENTRE[0] + 0.05                # ... carried downstream (north) on the way
    best, _ = optimal_arrival_s(start, 0.0, target, 500.0, GLIDER, flow, max_hours=140, **FAST_REFERENCE)
    assert wide.arrival_s >= best * 0.995


def test_the_route_goes_round_an_exclusion_area():
    start, target = at(270, 25), at(90, 25)
    wall = ((CENTRE[0] - 0.1, CENTRE[1] - 0.05), (CENTRE[0] + 0.3, CENTRE[1] - 0.05),
            (CENTRE[0] + 0.3, CENTRE[1] + 0.05), (CENTRE[0] - 0.1, CENTRE[1] + 0.05))
    rules = SafetyRules(exclusion_areas=(wall,))
    route = plan_route(start, 0.0, target, 500.0, GLIDER, Uniform(0.0, 0.0), AstarSettings(cells=60, margin_km=20, refine=1),
                       rules=rules)
    assert route.feasible, route.reason
    pts = [(lat, lon) for lat, lon, _ in route.points]
    assert not any(point_in_polygon(lat, lon, wall) for lat, lon in pts)
    assert not any(segment_crosses_polygon(a, b, wall, touching=True) for a, b in zip(pts, pts[1:]))
    straight = zermelo_h(start, target, 500.0, (0.0, 0.0), duty_speed(GLIDER))
    assert route.duration_h > straight * 1.005        # the way round is longer


def test_a_horizon_too_short_is_an_explicit_verdict():
    start, target = at(270, 30), at(90, 30)
    route = plan_route(start, 0.0, target, 500.0, GLIDER, Uniform(0.0, 0.0),
                       AstarSettings(cells=40, margin_km=10, horizon_days=1, refine=1))
    assert not route.feasible and route.arrival_s is None
    assert route.reason.startswith("no path to within 500 m of the target in 1 days: the reachable set ends")
    plan = plan_astar(start, 0.0, Mission("virtual_mooring", (target,), 500.0, planner="astar"), 0, GLIDER,
                      Uniform(0.0, 0.0), settings=AstarSettings(cells=40, margin_km=10, horizon_days=1, refine=1))
    assert plan.waypoints                               # it still tracks the target, and says why
    assert any("route planner: no path" in w for w in plan.warnings)


def test_a_start_outside_the_operating_area_is_refused_with_the_reason():
    start, target = at(270, 30), at(90, 30)
    area = (at(0, 10), at(90, 40), at(180, 10), at(270, 10))
    route = plan_route(start, 0.0, target, 500.0, GLIDER, Uniform(0.0, 0.0), AstarSettings(cells=40),
                       rules=SafetyRules(operating_area=area))
    assert not route.feasible
    assert route.reason.startswith("the start is not a usable cell")


def test_refining_near_the_route_is_never_slower_and_never_beats_physics():
    start, target = at(270, 30), at(77, 60, at(270, 30))
    flow = Uniform(0.1, 0.05)
    coarse = plan_route(start, 0.0, target, 500.0, GLIDER, flow, AstarSettings(cells=30, margin_km=15, refine=1))
    fine = plan_route(start, 0.0, target, 500.0, GLIDER, flow, AstarSettings(cells=30, margin_km=15, refine=3))
    exact = zermelo_h(start, target, 500.0, (0.1, 0.05), duty_speed(GLIDER))
    assert exact * 0.999 <= fine.duration_h <= coarse.duration_h
    assert "refined 3x" in fine.reason and fine.cells[0] > 2.5 * coarse.cells[0]


class _ForecastEnding:
    """A uniform 0.1 m/s eastward forecast valid for the first `hours`; after it, out of time."""

    def __init__(self, hours):
        self.end_s = hours * 3600.0

    def velocity(self, lat, lon, t):
        from engine.flow.base import FlowSample, FlowStatus

        lat, lon, t = np.broadcast_arrays(np.asarray(lat, float), np.asarray(lon, float), np.asarray(t, float))
        late = t > self.end_s
        return FlowSample(np.where(late, np.nan, 0.1), np.where(late, np.nan, 0.0),
                          np.where(late, FlowStatus.OUT_OF_TIME, FlowStatus.OK).astype(np.int8))


def test_past_the_forecasts_end_the_route_assumes_no_current_and_says_so():
    start, target = at(270, 30), at(90, 30)
    route = plan_route(start, 0.0, target, 500.0, GLIDER, _ForecastEnding(10), AstarSettings(cells=40, refine=1))
    assert route.feasible, route.reason
    assert route.reason.endswith("past the forecast's end the route assumes no current")
    s = duty_speed(GLIDER)
    # 10 h helped by 0.1 m/s, then still water
    assert route.duration_h == pytest.approx(10 + (60_000 - 500 - (s + 0.1) * 36_000) / s / 3600, rel=0.01)


def test_a_steady_flow_arrives_as_when_integrated_through_time():
    """In a steady flow every edge is integrated whole, in pieces of space; the same jet with a tide of a
    micrometre a second is integrated through time, in 15 min sub-steps: both plan the same crossing."""
    start, target = at(270, 30), at(90, 30)
    settings = AstarSettings(cells=60, margin_km=30, horizon_days=6, refine=1, optimise_headings=False)
    steady = plan_route(start, 0.0, target, 500.0, GLIDER, jet_flow(0.75, 8_000, tide=False), settings)
    jet = {"type": "jet", "center": list(CENTRE), "toward_deg": 0, "peak_mps": 0.75, "width_m": 8_000,
           "profile": "gaussian"}
    stirred = flow_from_spec({"type": "sum", "fields": [
        {"type": "tide", "major_mps": 1e-6, "minor_mps": 0.0, "major_axis_deg": 0, "epoch": 0}, jet]})
    timed = plan_route(start, 0.0, target, 500.0, GLIDER, stirred, settings)
    assert steady.feasible and timed.feasible, (steady.reason, timed.reason)
    assert steady.duration_h == pytest.approx(timed.duration_h, rel=0.005)   # whole kilometres: 4.4 % soon
    # its causes still reach the pilot: the jet blocks the edges straight across it
    assert steady.blocked.get("a current stronger than the glider", 0) > 0
