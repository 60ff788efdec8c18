"""Fitting waypoints to the safety rules: budgets, the check's own geometry, shorten then turn away."""
from __future__ import annotations

import math

import numpy as np
import pytest

from engine.gplan.rules import CLEARANCE_M, RuleFit
from engine.checks.safety import SafetyRules
from tests.gplan.reef import FIX, FRAME


def box(x0, y0, x1, y1):
    """A (lat, lon) rectangle from frame metres."""
    corners = [(x0, y0), (x0, y1), (x1, y1), (x1, y0)]
    return tuple(tuple(float(c) for c in FRAME.to_latlon(x, y)) for x, y in corners)


def fit(**rules) -> RuleFit:
    return RuleFit(SafetyRules(**rules), FRAME)


def test_budgets_keep_inside_each_limit_and_distances_are_the_checks():
    f = fit(max_first_waypoint_km=6, max_leg_km=30)
    assert f.budget_m(True) == pytest.approx(6000 - 120)       # 2 % of a short limit
    assert f.budget_m(False) == pytest.approx(30000 - 500)     # at most 500 m
    assert f.problem((0.0, 0.0), (5900.0, 0.0), first=True) is None
    assert f.problem((0.0, 0.0), (6100.0, 0.0), first=True) == \
        "6.1 km from the fix: more than max_first_waypoint_km 6"
    assert f.problem((0.0, 0.0), (6100.0, 0.0), first=False) is None   # a leg may be 30 km


def test_areas_are_judged_as_the_safety_check_judges_them():
    f = fit(operating_area=box(-20_000, -20_000, 20_000, 20_000), exclusion_areas=(box(4000, -2000, 6000, 2000),))
    assert f.problem((0.0, 0.0), (25_000.0, 0.0), first=False) == "outside the operating area"
    assert f.problem((0.0, 0.0), (5000.0, 0.0), first=False) == "inside exclusion area 1"
    assert f.problem((0.0, 0.0), (9000.0, 0.0), first=False) == "the leg to it crosses exclusion area 1"
    assert f.problem((0.0, 0.0), (3800.0, 0.0), first=False) == \
        f"within {CLEARANCE_M:g} m of exclusion area 1"           # the planner's own margin
    assert f.problem((0.0, 0.0), (0.0, 5000.0), first=False) is None


def test_a_leg_starting_nearer_than_the_clearance_may_move_away():
    f = fit(exclusion_areas=(box(100, -2000, 2100, 2000),))   # 100 m east of the fix
    assert f.problem((0.0, 0.0), (-3000.0, 0.0), first=True) is None
    assert f.problem((0.0, 0.0), (0.0, 3000.0), first=True) is None     # along the edge, no nearer
    assert f.problem((0.0, 0.0), (50.0, 3000.0), first=True) is not None  # nearer


def test_a_waypoint_is_shortened_along_its_line_first():
    f = fit(exclusion_areas=(box(6000, -3000, 8000, 3000),))
    wanted = (10_000.0, 0.0)
    (point, how), *_ = f.candidates((0.0, 0.0), wanted, lambda w: f.problem((0.0, 0.0), w, first=False))
    assert point[1] == pytest.approx(0.0, abs=1e-9)
    assert 6000 - CLEARANCE_M - 10.0 < point[0] <= 6000 - CLEARANCE_M + 1.0
    assert how == "pulled back to 5.7 km"


def test_then_turned_away_alternately_clockwise_first():
    # a wall right ahead (nearer than half the line) and to the south-east: clockwise is blocked,
    # so 15 degrees anticlockwise is the first that fits
    f = fit(exclusion_areas=(box(2000, -20_000, 3000, 1000), box(0, -20_000, 20_000, -3000)))
    wanted = (10_000.0, 0.0)
    candidates = list(f.candidates((0.0, 0.0), wanted, lambda w: f.problem((0.0, 0.0), w, first=False)))
    point, how = candidates[0]
    bearing = math.degrees(math.atan2(point[0], point[1]))
    assert how.startswith("turned ") and "anticlockwise" in how
    assert bearing < 90.0
    # every candidate fits, in the promised order of turns
    turns = [int(h.split("°")[0].split()[-1]) * (1 if "clockwise" in h and "anti" not in h else -1)
             for _, h in candidates if h.startswith("turned")]
    assert turns == sorted(turns, key=lambda a: (abs(a), -a))
    assert all(f.problem((0.0, 0.0), p, first=False) is None for p, _ in candidates)


def test_waypoint_1_may_turn_right_round_later_ones_only_to_90_degrees():
    # a glider in the corner of its area with the target outside: only a way back in fits
    f = fit(operating_area=box(-20_000, -20_000, 1000, 1000))
    wanted = (7000.0, 7000.0)

    def problem(w):
        return f.problem((0.0, 0.0), w, first=True)

    assert next(f.candidates((0.0, 0.0), wanted, problem), None) is None
    point, how = next(f.candidates((0.0, 0.0), wanted, problem, first=True))
    assert point[0] <= 0 and point[1] < 0 and "turned" in how


def test_the_predicted_track_keeps_clear_of_exclusion_areas_and_inside_the_operating_area():
    f = fit(operating_area=box(-20_000, -20_000, 20_000, 20_000), exclusion_areas=(box(5000, -1000, 6000, 1000),))
    xs = np.linspace(0.0, 4000.0, 50)
    assert f.track_problem(xs, np.zeros(50)) is None
    assert "comes within" in f.track_problem(np.linspace(0.0, 4800.0, 50), np.zeros(50))
    assert f.track_problem(np.linspace(0.0, 25_000.0, 50), np.full(50, 5000.0)) == \
        "the predicted track leaves the operating area"
    assert fit().track_problem(xs, xs) is None


@pytest.mark.parametrize("rules, words", [
    (dict(max_leg_km=float("nan")), "max_leg_km"),
    (dict(max_first_waypoint_km=0), "max_first_waypoint_km"),
    (dict(max_waypoints=0), "max_waypoints"),
    (dict(max_waypoints=2.5), "max_waypoints"),
])
def test_rules_that_cannot_be_planned_within_are_refused(rules, words):
    with pytest.raises(ValueError, match=words):
        fit(**rules)


def test_a_waypoint_on_a_boundary_is_judged_where_the_file_will_put_it():
    # an exclusion area whose west edge is a fifth of the file's last digit (0.0001 minute) west of
    # a longitude the file can hold
    lat0, lon0 = FIX
    edge = lon0 + 0.05 - 0.2 / 600_000
    zone = ((lat0 - 0.05, edge), (lat0 + 0.05, edge), (lat0 + 0.05, edge + 0.05), (lat0 - 0.05, edge + 0.05))
    f = RuleFit(SafetyRules(exclusion_areas=(zone,)), FRAME)
    x_edge = float(FRAME.to_xy(lat0, edge)[0])
    lat, lon = f.on_file((x_edge - 0.02, 0.0))
    assert lon >= edge            # 2 cm outside here, rounded into the area in the file
    assert f.area_problem(FIX, (lat, lon)) is not None
