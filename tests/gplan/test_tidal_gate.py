"""A transit where timing the tide pays: a channel flooding at five times the glider's speed, crossed.

A reduced config/bench-tidal-gate.yaml (the same channel and start, a coarser grid). The reference
is optimum.py's fan of Pontryagin extremals (no planner code); its `one_heading` fan is the best
crossing on one heading through the water, with no waiting.
"""
from __future__ import annotations

import sys
from pathlib import Path

import pytest

from engine.checks.safety import SafetyRules, check_goto_text
from engine.flow.spec import flow_from_spec
from engine.geo import LocalFrame
from engine.gplan.astar import AstarSettings
from engine.gplan.model import Mission
from engine.gplan.choice import plan_fastest
from engine.gplan.route import _RouteTracker, plan_astar, predict_arrival
from engine.slocum.goto import format_goto, make_goto

sys.path.insert(0, str(Path(__file__).resolve().parent))
from optimum import optimal_arrival_s  # noqa: E402
from jet_sea import CENTRE, GLIDER, at  # noqa: E402

REFERENCE = dict(dt_s=240.0, rays=120, rounds=4, refine_rays=24)
# room for the far waypoints a per-dive route is flown with
AREA = ((31.75, -65.3), (32.25, -65.3), (32.25, -64.7), (31.75, -64.7))


def channel():
    """0.6 m/s north on the axis, plus a 0.9 m/s tide at full flood 3.1 h after t = 0: 1.5 m/s flood, 0.3 ebb."""
    def jet(peak):
        return {"type": "jet", "center": list(CENTRE), "toward_deg": 0, "peak_mps": peak, "width_m": 3000,
                "profile": "gaussian"}
    return flow_from_spec({"type": "sum", "fields": [
        jet(0.6), {"type": "tidal_stream", "epoch": 0, "phase_deg": 90, "field": jet(0.9)}]})


def test_the_route_times_the_tide_and_is_flown_in_sooner_than_any_single_heading_or_the_naive_pilot():
    start, target = at(270, 5), at(90, 5)
    flow = channel()
    rules = SafetyRules(operating_area=AREA)
    mission = Mission("virtual_mooring", (target,), 500.0, planner="astar")
    plan = plan_astar(start, 0.0, mission, 0, GLIDER, flow, rules=rules,
                      settings=AstarSettings(cells=100, neighbourhood=4, horizon_days=2, refine=1))
    best, _ = optimal_arrival_s(start, 0.0, target, 500.0, GLIDER, flow, max_hours=40, **REFERENCE)
    straight, _ = optimal_arrival_s(start, 0.0, target, 500.0, GLIDER, flow, max_hours=40, one_heading=True,
                                    **REFERENCE)
    naive, _ = predict_arrival(start, 0.0, mission, 0, GLIDER, flow, None, rules=rules, route=None,
                               planner="naive", max_hours=40)
    route = plan.route
    assert route.feasible and route.per_dive, route.reason
    # timing the tide is worth hours here: one heading all the way arrives a fifth later than the optimum
    assert straight > 1.2 * best
    # the glider model flies the route in (it used to hold the line into the flood and never came in)
    assert plan.arrival_s is not None and abs(plan.arrival_s - route.arrival_s) <= 0.005 * route.arrival_s
    assert plan.arrival_s < straight and plan.arrival_s < naive
    # the route's first dive waits: it makes good toward the target less than half what the glider runs
    # through the water (edging south, up-stream of the flood, as the optimum does)
    (lat0, lon0, t0), (lat1, lon1, t1) = route.points[1], route.points[2]
    x, y = LocalFrame(lat0, lon0).to_xy(lat1, lon1)
    tx, ty = LocalFrame(lat0, lon0).to_xy(*target)
    assert (x * tx + y * ty) / (tx * tx + ty * ty) ** 0.5 < 0.5 * GLIDER.speed_mps * (t1 - t0)
    assert best * 0.999 <= route.arrival_s
    # it turns within its first dive (engine.gplan.turn): the turn point, then the waypoint after it; so the
    # prediction lands within 0.3 % of the optimum, where one heading a dive could not (+1 %: bench_astar.py)
    assert route.turn is not None and plan.waypoints[:2] == route.turn
    assert plan.legs[0].note.startswith("turns mid-dive")
    # the notes count waypoints as the goto file does: the next leg's is waypoint 3, after the turn's two
    assert "waypoint 3 pulled back" in plan.legs[1].note, plan.legs[1].note
    assert plan.arrival_s <= best * 1.003


def test_a_turn_a_safety_rule_refuses_is_not_flown_and_the_plan_says_so():
    start, target = at(270, 5), at(90, 5)
    flow = channel()
    mission = Mission("virtual_mooring", (target,), 500.0, planner="astar")
    settings = AstarSettings(cells=100, neighbourhood=4, horizon_days=2, refine=1)
    route = plan_astar(start, 0.0, mission, 0, GLIDER, flow, rules=SafetyRules(operating_area=AREA),
                       settings=settings).route
    lat, lon = route.turn[0]
    # an exclusion area about the turn point, which the search never saw
    d = 0.005
    box = ((lat - d, lon - d), (lat + d, lon - d), (lat + d, lon + d), (lat - d, lon + d))
    rules = SafetyRules(operating_area=AREA, exclusion_areas=(box,))
    tracker = _RouteTracker(start, 0.0, mission, 0, GLIDER, flow, 24 * 3600, None, rules, 60.0, "sweeps", route=route)
    plan = tracker.run()
    assert any(w.startswith("the route's turn within the first dive is refused (") for w in plan.warnings)
    assert plan.waypoints[0] != route.turn[0] and not plan.legs[0].note.startswith("turns mid-dive")


@pytest.mark.parametrize("flood_mps, width_m, tide_later_h", [(0.6, 4000, 0.0), (0.9, 4000, 3.0), (1.3, 2000, 0.0)])
def test_a_turning_plan_in_any_channel_passes_the_gates_safety_check_and_beats_both_baselines(flood_mps, width_m,
                                                                                               tide_later_h):
    """Variants of the gate (flood, width, the tide's timing) where the plan turns within its first dive: its goto
    file, parsed back as the gate parses it, breaks no rule, and A* is predicted no later than naive or tracking."""
    start, target = at(270, 5), at(90, 5)

    def jet(peak):
        return {"type": "jet", "center": list(CENTRE), "toward_deg": 0, "peak_mps": peak, "width_m": width_m,
                "profile": "gaussian"}
    flow = flow_from_spec({"type": "sum", "fields": [jet(flood_mps * 2 / 3), {
        "type": "tidal_stream", "epoch": 0, "phase_deg": 90 + 360 * tide_later_h / 12.42, "field": jet(flood_mps)}]})
    rules = SafetyRules(max_first_waypoint_km=30, max_leg_km=30, operating_area=AREA)
    mission = Mission("virtual_mooring", (target,), 500.0, planner="astar",
                      astar=AstarSettings(cells=100, neighbourhood=4, horizon_days=2, refine=1))
    plan = plan_fastest(start, 0.0, mission, 0, GLIDER, flow, 24 * 3600, None, rules=rules)
    assert plan.choice.chosen == "astar" and plan.route.turn is not None, plan.choice.reason
    assert plan.waypoints[:2] == plan.route.turn
    text = format_goto(make_goto(plan.waypoints, num_legs_to_run=plan.num_legs_to_run,
                                 list_when_wpt_dist_m=GLIDER.waypoint_radius_m))
    verdict = check_goto_text(text, last_fix=start, rules=rules)
    assert verdict.ok, verdict.problems
    arrivals = plan.choice.arrivals_h
    assert all(arrivals[m] is None or arrivals["astar"] <= arrivals[m] for m in ("naive", "track")), arrivals

