"""A* that earns its keep: headings optimised dive by dive land on the optimum, and a slower route is not flown.

Reduced problems (tens of km, coarse grids) so the file runs in about a minute; the
full-size figures are bench_astar.py's. The reference optimum is `optimum.py`'s fan of
Pontryagin extremals (RK4, continuous headings), which shares no code with the planner.
"""
from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

import pytest

from engine.flow.analytic import Uniform
from engine.flow.spec import flow_from_spec
from engine.gplan.astar import AstarSettings, plan_route
from engine.gplan.choice import choose, plan_fastest
from engine.gplan.model import Mission
from engine.gplan.route import plan_astar
from engine.checks.safety import SafetyRules, point_in_polygon

sys.path.insert(0, str(Path(__file__).resolve().parent))
from optimum import optimal_arrival_s  # noqa: E402
from jet_sea import CENTRE, GLIDER, at, jet_flow  # noqa: E402

REFERENCE = dict(dt_s=240.0, rays=120, rounds=4, refine_rays=24)


def test_a_coarse_grid_route_refined_lands_within_0_3_percent_of_the_optimum_predicted_too():
    start, target = at(270, 40), at(90, 40)
    flow = jet_flow()
    mission = Mission("virtual_mooring", (target,), 500.0, planner="astar")
    coarse = AstarSettings(cells=40, margin_km=20, horizon_days=5, refine=1, optimise_headings=False)
    grid = plan_route(start, 0.0, target, 500.0, GLIDER, flow, coarse)
    plan = plan_astar(start, 0.0, mission, 0, GLIDER, flow,
                      settings=AstarSettings(cells=40, margin_km=20, horizon_days=5, refine=1))
    best, _ = optimal_arrival_s(start, 0.0, target, 500.0, GLIDER, flow, max_hours=120, **REFERENCE)
    assert grid.feasible and plan.route.feasible, plan.route.reason
    assert grid.arrival_s > 1.01 * best                   # the 40-cell grid alone is more than 1 % late
    assert "headings optimised dive by dive" in plan.route.reason and plan.route.per_dive
    assert best * 0.999 <= plan.route.arrival_s <= best * 1.003
    # the glider model flying it (waypoints, dead reckoning, surfacings) arrives as the route says
    assert best * 0.999 <= plan.arrival_s <= best * 1.003
    assert plan.route.refine_s > 0 and plan.route.compute_s >= plan.route.refine_s


def test_refined_headings_keep_out_of_an_exclusion_area():
    start, target = at(270, 25), at(90, 25)
    wall = ((CENTRE[0] - 0.1, CENTRE[1] - 0.05), (CENTRE[0] + 0.3, CENTRE[1] - 0.05),
            (CENTRE[0] + 0.3, CENTRE[1] + 0.05), (CENTRE[0] - 0.1, CENTRE[1] + 0.05))
    rules = SafetyRules(exclusion_areas=(wall,))
    route = plan_route(start, 0.0, target, 500.0, GLIDER, Uniform(0.05, 0.0),
                       AstarSettings(cells=50, margin_km=20, refine=1), rules=rules)
    assert route.feasible, route.reason
    assert not any(point_in_polygon(lat, lon, wall) for lat, lon, _ in route.points)


def test_the_choice_is_the_earliest_predicted_arrival_and_says_why_in_one_line():
    slower = choose({"astar": 101.0, "naive": 99.5, "track": 120.0})
    assert slower.chosen == "naive"
    assert "not the A* route" in slower.reason and "astar 101.00 h" in slower.reason and "\n" not in slower.reason
    kept = choose({"astar": 99.0, "naive": None, "track": 120.0}, {"naive": 99.0})
    assert kept.chosen == "astar" and "1" in kept.reason and "naive not within 99.00 h" in kept.reason
    tie = choose({"astar": 100.0, "naive": 100.0 - 30 / 3600, "track": None})   # 30 s: a tie goes to the route
    assert tie.chosen == "astar"
    nothing = choose({"astar": None, "naive": None, "track": None})
    assert nothing.chosen == "astar" and "nothing is predicted to arrive" in nothing.reason


def test_the_engine_does_not_fly_an_a_star_route_its_own_prediction_says_is_slower_than_naive():
    # a coarse 8-heading grid across a 0.2 m/s jet (no tide): its route is 3 % slower than the naive pilot
    # heading at the target every dive, carried north in the jet and recovering
    start, target = at(270, 40), at(90, 40)
    flow = flow_from_spec({"type": "jet", "center": list(CENTRE), "toward_deg": 0, "peak_mps": 0.2,
                           "width_m": 10_000, "profile": "gaussian"})
    mission = Mission("virtual_mooring", (target,), 500.0, planner="astar")
    coarse = dict(cells=12, neighbourhood=1, margin_km=20, horizon_days=5, refine=1)
    plan = plan_fastest(start, 0.0, mission, 0, GLIDER, flow, 24 * 3600.0, None, rules=SafetyRules(),
                        settings=AstarSettings(**coarse, optimise_headings=False))
    c = plan.choice
    assert c.arrivals_h["naive"] is not None and c.arrivals_h["astar"] is not None
    assert c.arrivals_h["naive"] < c.arrivals_h["astar"]
    assert c.chosen == "naive" and plan.planner == "naive"
    assert "not the A* route" in c.reason and "\n" not in c.reason
    assert plan.arrival_s / 3600.0 == pytest.approx(c.arrivals_h["naive"])
    # the same grid with its headings optimised is no slower than naive, and is flown
    flown = plan_fastest(start, 0.0, mission, 0, GLIDER, flow, 24 * 3600.0, None, rules=SafetyRules(),
                         settings=AstarSettings(**coarse))
    assert flown.choice.chosen == "astar" and flown.planner == "astar"
    assert flown.arrival_s / 3600.0 <= c.arrivals_h["naive"]
    assert "flying the A* route" in flown.choice.reason


def test_a_route_far_off_its_starts_parallel_arrives_when_the_glider_model_flying_it_says():
    # 80 km from south-west to north-east across the jet at 55 N: the route's frame about the start takes a
    # degree of longitude as long as on the start's parallel (0.6 % too long 28 km north of it), and the
    # glider, its current correction off, swings its heading toward each far waypoint. The route is
    # optimised as the glider model flies it (each dive in a frame about its own fix), so what it
    # promises is what that model predicts: unmodelled, the route said 69.58 h and the model 69.40 h
    origin = (55.0, -65.0)
    start, target = at(225, 40, origin), at(45, 40, origin)
    flow = flow_from_spec({"type": "sum", "fields": [
        {"type": "tide", "major_mps": 0.2, "minor_mps": 0.15, "major_axis_deg": 0, "epoch": 0},
        {"type": "jet", "center": list(origin), "toward_deg": 0, "peak_mps": 0.2, "width_m": 10_000,
         "profile": "gaussian"}]})
    mission = Mission("virtual_mooring", (target,), 500.0, planner="astar")
    plan = plan_astar(start, 0.0, mission, 0, GLIDER, flow,
                      settings=AstarSettings(cells=40, margin_km=20, horizon_days=5, refine=1))
    assert plan.route.feasible and plan.route.per_dive, plan.route.reason
    # the independent optimum where a metre east is the sphere's (the glider model's world)
    best, _ = optimal_arrival_s(start, 0.0, target, 500.0, GLIDER, flow, max_hours=120, true_east=True, **REFERENCE)
    assert plan.route.arrival_s == pytest.approx(plan.arrival_s, rel=0.001)
    assert best * 0.999 <= plan.arrival_s <= best * 1.003


def test_a_route_round_an_eddy_on_a_real_slocums_schedule_is_optimised_and_lands_on_the_optimum():
    # 40 km round a Rankine eddy (5 km core, 0.5 m/s) on the schedule a Slocum really keeps and the vehicle
    # learner measures: its 4 h timer, then the climb from mid-yo (about 3 min), and 11.5 min from the fix to
    # the dive. Flown as the glider steers (its heading swinging toward far waypoints), the route's own
    # headings pass the target outside its 500 m circle and come in only after drifting about it; the
    # extremals must start from where it passes, not from that late arrival (it was 1.7 % late, unoptimised)
    glider = dataclasses.replace(GLIDER, surfacing_interval_s=243.4 * 60, surface_time_s=11.5 * 60)
    flow = flow_from_spec({"type": "rankine_vortex", "center": list(CENTRE), "core_radius_m": 5000,
                           "max_speed_mps": 0.5, "rotation": "counterclockwise"})
    start, target = at(270, 20), at(90, 20)
    mission = Mission("virtual_mooring", (target,), 500.0, planner="astar")
    plan = plan_astar(start, 0.0, mission, 0, glider, flow,
                      settings=AstarSettings(cells=30, neighbourhood=3, horizon_days=14, refine=1))
    best, _ = optimal_arrival_s(start, 0.0, target, 500.0, glider, flow, max_hours=60, true_east=True, **REFERENCE)
    assert plan.route.per_dive and "headings optimised dive by dive" in plan.route.reason, plan.route.reason
    assert best * 0.999 <= plan.arrival_s <= best * 1.003
