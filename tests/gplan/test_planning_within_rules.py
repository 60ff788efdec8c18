"""Both planners plan inside the configured safety rules, or say why they cannot."""
from __future__ import annotations


import numpy as np
import pytest

from engine.flow.analytic import Uniform
from engine.geo import distance_m
from engine.gplan.model import Mission
from engine.gplan.rules import RuleFit
from engine.gplan.naive import plan_naive
from engine.gplan.tracking import plan_genios
from engine.checks.safety import SafetyRules, check_goto_text, point_in_polygon
from engine.slocum.goto import format_goto, make_goto
from tests.gplan.reef import FIX, FRAME, GLIDER, T0, TAU, at_xy, xy

SIX_KM = SafetyRules(max_first_waypoint_km=6, max_leg_km=6)


def box(x0, y0, x1, y1):
    return tuple(at_xy(x, y) for x, y in ((x0, y0), (x0, y1), (x1, y1), (x1, y0)))


def verdict(plan, rules, fix=FIX):
    text = format_goto(make_goto(plan.waypoints, num_legs_to_run=plan.num_legs_to_run, initial_wpt=0))
    return check_goto_text(text, last_fix=fix, rules=rules)


def test_genios_pulls_its_waypoints_in_to_six_km_and_passes_the_check():
    target = at_xy(70_000.0, -10_000.0)
    plan = plan_genios(FIX, T0, Mission("virtual_mooring", (target,)), 0, GLIDER, Uniform(0.05, 0.1), rules=SIX_KM)
    assert verdict(plan, SIX_KM).ok
    points = [FIX, *plan.waypoints]
    assert all(distance_m(*a, *b) < 6000.0 for a, b in zip(points, points[1:]))
    assert "waypoint 1 is pulled in to 5.9 km from the fix (max_first_waypoint_km 6)" in plan.warnings
    assert len(plan.legs) == 6 and all(leg.feasible for leg in plan.legs)


def test_naive_heads_for_a_point_along_the_way_when_the_target_is_beyond_the_limits():
    target = at_xy(40_000.0, 0.0)
    plan = plan_naive(FIX, T0, Mission("virtual_mooring", (target,)), 0, GLIDER, rules=SIX_KM)
    assert verdict(plan, SIX_KM).ok
    assert "target 1 is 40.0 km from the fix and max_first_waypoint_km is 6: heading for a point 5.9 km " \
           "along the way (6 waypoints before the target)" in plan.warnings
    assert len(plan.waypoints) == 7 and plan.waypoints[-1] == pytest.approx(target)
    assert plan.num_legs_to_run == -2
    for lat, lon in plan.waypoints:                    # on the straight line
        assert abs(xy((lat, lon))[1]) < 1.0
    # a target within the limits is the one waypoint, looped, as before
    near = plan_naive(FIX, T0, Mission("virtual_mooring", (at_xy(4000.0, 0.0),)), 0, GLIDER, rules=SIX_KM)
    assert near.waypoints == (at_xy(4000.0, 0.0),) and near.num_legs_to_run == -1


def test_naive_line_control_fills_the_list_and_flies_it_once_when_the_way_back_is_too_long():
    a, b = at_xy(0.0, 0.0), at_xy(0.0, 19_500.0)
    mission = Mission("line_control", (a, b))
    plan = plan_naive(FIX, T0, mission, 0, GLIDER, rules=SIX_KM)       # at A: B first, then back to A
    assert verdict(plan, SIX_KM).ok
    assert plan.waypoints[3] == pytest.approx(b) and plan.waypoints[-1] == pytest.approx(a)
    assert len(plan.waypoints) == 8 and plan.num_legs_to_run == -1     # A back to the first: 5.9 km
    far = plan_naive(FIX, T0, Mission("line_control", (a, at_xy(0.0, 30_000.0))), 0, GLIDER, rules=SIX_KM)
    assert verdict(far, SIX_KM).ok and far.num_legs_to_run == -2
    assert any("the list stops" in w for w in far.warnings)


def test_an_exclusion_area_across_the_route_is_gone_round_and_the_predicted_track_keeps_clear():
    zone = box(8000.0, -4000.0, 14_000.0, 4000.0)
    rules = SafetyRules(exclusion_areas=(zone,))
    mission = Mission("virtual_mooring", (at_xy(30_000.0, 0.0),))
    plan = plan_genios(FIX, T0, mission, 0, GLIDER, Uniform(0.0, 0.05), rules=rules, horizon_s=48 * 3600)
    assert verdict(plan, rules).ok
    fit = RuleFit(rules, FRAME)
    for leg in plan.legs:   # every predicted dive start and surfacing keeps the clearance
        assert fit.track_problem(*np.array([xy(leg.start), xy(leg.end)]).T) is None
    assert any("turned" in leg.note or "pulled back" in leg.note for leg in plan.legs)
    # and it still gets there: the last leg ends nearer the target than the first began
    assert distance_m(*plan.legs[-1].end, *mission.targets[0]) < 10_000.0
    naive = plan_naive(FIX, T0, mission, 0, GLIDER, rules=rules)
    assert verdict(naive, rules).ok
    assert all(not point_in_polygon(lat, lon, zone) for lat, lon in naive.waypoints)


def test_max_waypoints_caps_the_legs_and_says_so():
    rules = SafetyRules(max_waypoints=3)
    plan = plan_genios(FIX, T0, Mission("virtual_mooring", (at_xy(60_000.0, 0.0),)), 0, GLIDER, Uniform(0, 0),
                       rules=rules)
    assert len(plan.waypoints) == len(plan.legs) == 3
    assert "the horizon needs 6 legs; planned the first 3 (max_waypoints is 3)" in plan.warnings
    assert verdict(plan, rules).ok


def test_when_nothing_fits_the_plan_says_why_and_the_check_refuses_it():
    rules = SafetyRules(operating_area=box(60_000.0, 60_000.0, 70_000.0, 70_000.0))
    mission = Mission("virtual_mooring", (at_xy(65_000.0, 65_000.0),))
    for plan in (plan_genios(FIX, T0, mission, 0, GLIDER, Uniform(0, 0), rules=rules),
                 plan_naive(FIX, T0, mission, 0, GLIDER, rules=rules)):
        assert any("fits the safety rules (outside the operating area)" in w for w in plan.warnings)
        assert any(w.endswith("the safety check will refuse this plan") for w in plan.warnings)
        assert not verdict(plan, rules).ok


def test_a_pulled_in_waypoint_achieved_mid_dive_leads_to_the_next_and_the_prediction_follows():
    # waypoint 1 within 2 km: the glider's 4.3 km dive achieves it and flies on to waypoint 2, 3 ...
    rules = SafetyRules(max_first_waypoint_km=2, max_leg_km=2)
    plan = plan_genios(FIX, T0, Mission("virtual_mooring", (at_xy(60_000.0, 0.0),)), 0, GLIDER, Uniform(0, 0),
                       rules=rules)
    assert verdict(plan, rules).ok
    assert plan.num_legs_to_run == -2 and len(plan.waypoints) == 6
    end_x, _ = xy(plan.predicted_surfacing[:2])
    assert end_x == pytest.approx(0.3 * TAU, rel=0.01)          # a whole dive due east, through the waypoints
    assert plan.predicted_surfacing[2] == pytest.approx(T0 + 720.0 + TAU)
    assert xy(plan.waypoints[1])[0] < end_x < xy(plan.waypoints[2])[0]
