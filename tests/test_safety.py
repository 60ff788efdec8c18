"""The safety guard: each rule passes a sound plan and refuses a broken one, naming waypoint and rule."""
from __future__ import annotations

import math

import pytest
from hypothesis import given, settings, strategies as st

from engine.geo import LocalFrame, destination
from engine.checks.safety import SafetyRules, SafetyVerdict, check_goto_text, point_in_polygon
from engine.slocum.goto import format_goto, make_goto, parse_goto

FIX = (61.4, 2.5)  # the NoSE 2025 glider's patch of the North Sea
RULES = SafetyRules()


def at(km: float, bearing: float, origin=FIX) -> tuple[float, float]:
    lat, lon = destination(origin[0], origin[1], bearing, km * 1000.0)
    return float(lat), float(lon)


def text_for(points, **kwargs) -> str:
    return format_goto(make_goto(points, **kwargs))


def check(text, rules=RULES, fix=FIX) -> SafetyVerdict:
    verdict = check_goto_text(text, last_fix=fix, rules=rules)
    assert verdict.ok == (verdict.problems == ())
    assert all(isinstance(p, str) and "\n" not in p for p in verdict.problems)
    return verdict


def only_problem(verdict: SafetyVerdict) -> str:
    assert not verdict.ok
    assert len(verdict.problems) == 1, verdict.problems
    return verdict.problems[0]


# A triangle with 10 km sides starting 5 km from the fix: sound under the default rules.
_START = at(5, 0)
TRIANGLE = [_START, at(10, 30, _START), at(10, 90, _START)]


def test_a_sound_plan_passes_and_comes_back_parsed():
    text = text_for(TRIANGLE)
    verdict = check(text)
    assert verdict.ok and verdict.problems == ()
    assert verdict.goto == parse_goto(text)
    assert len(verdict.goto.waypoints) == 3


# ---------------------------------------------------------------- parse back


def test_text_that_does_not_parse_is_refused_naming_the_line():
    text = text_for(TRIANGLE).replace("\tb_arg: num_waypoints(nodim) 3", "\tb_arg: num_waypoints(nodim) 4")
    verdict = check(text)
    problem = only_problem(verdict)
    assert verdict.goto is None
    assert problem.startswith("goto_l10.ma:")
    assert "does not parse back" in problem and "num_waypoints" in problem


def test_minutes_of_sixty_in_a_row_are_refused_naming_the_waypoint():
    lines = text_for(TRIANGLE).splitlines()
    row = lines.index("<start:waypoints>") + 2  # the second waypoint row
    lines[row] = "230.0000\t6160.0000"
    problem = only_problem(check("\n".join(lines) + "\n"))
    assert problem.startswith(f"waypoint 2 (goto_l10.ma:{row + 1}):")
    assert "minutes" in problem


# ---------------------------------------------------------------- lat/lon swapped


def test_rows_written_latitude_first_are_caught_as_swapped():
    good = text_for(TRIANGLE)
    assert check(good).ok
    lines = good.splitlines()
    start = lines.index("<start:waypoints>")
    lon, lat = lines[start + 1].split("\t")
    lines[start + 1] = f"{lat}\t{lon}"  # a writer that put latitude first
    verdict = check("\n".join(lines) + "\n")
    swap = [p for p in verdict.problems if "swap" in p]
    assert len(swap) == 1 and swap[0].startswith("waypoint 1 ")
    assert "lat/lon swap check" in swap[0]


def test_a_swapped_latitude_beyond_90_is_refused_with_the_swap_named():
    oregon_fix = (44.655, -124.102)
    good = text_for([oregon_fix])
    assert check(good, fix=oregon_fix).ok
    bad = good.replace("-12406.1200\t4439.3000", "4439.3000\t-12406.1200")
    problem = only_problem(check(bad, fix=oregon_fix))
    assert problem.startswith("waypoint 1 (goto_l10.ma:")
    assert "lat/lon swap check" in problem


# ---------------------------------------------------------------- waypoint count


def test_waypoint_count_limit():
    rules = SafetyRules(max_waypoints=3)
    assert check(text_for(TRIANGLE), rules).ok
    four = TRIANGLE + [at(3, 180, TRIANGLE[2])]
    problem = only_problem(check(text_for(four, num_legs_to_run=-2), rules))
    assert "waypoint 4" in problem and "max_waypoints 3" in problem


# ---------------------------------------------------------------- first waypoint


def test_first_waypoint_distance_from_the_fix():
    assert check(text_for([at(29, 45)])).ok
    problem = only_problem(check(text_for([at(31, 45)])))
    assert problem.startswith("waypoint 1 ")
    assert "31.0 km" in problem and "max_first_waypoint_km 30 km" in problem


def test_first_waypoint_is_the_one_initial_wpt_names():
    points = [at(5, 0), at(25, 100), at(40, 100)]  # waypoint 3 is 40 km out, legs 20 and 15 km
    assert check(text_for(points, initial_wpt=0, num_legs_to_run=-2)).ok
    problem = only_problem(check(text_for(points, initial_wpt=2, num_legs_to_run=-2)))
    assert problem.startswith("waypoint 3 ") and "max_first_waypoint_km" in problem


def test_closest_waypoint_is_first_when_initial_wpt_is_minus_2():
    points = [at(40, 100), at(25, 100), at(5, 100)]
    problem = only_problem(check(text_for(points, initial_wpt=0, num_legs_to_run=-2)))
    assert problem.startswith("waypoint 1 ") and "max_first_waypoint_km" in problem
    assert check(text_for(points, initial_wpt=-2, num_legs_to_run=-2)).ok


# ---------------------------------------------------------------- legs


def test_each_leg_length():
    near = at(5, 0)
    assert check(text_for([near, at(29, 90, near)], num_legs_to_run=-2)).ok
    problem = only_problem(check(text_for([near, at(10, 90, near), at(41, 90, near)], num_legs_to_run=-2)))
    assert "the leg from waypoint 2 to waypoint 3 is 31.0 km" in problem
    assert "max_leg_km 30 km" in problem


def test_the_closing_leg_counts_when_the_list_loops():
    near = at(5, 0)
    points = [near, at(20, 90, near), at(40, 90, near)]  # legs 20, 20; back from 3 to 1 is 40 km
    assert check(text_for(points, num_legs_to_run=-2)).ok  # traverse once: no way back
    problem = only_problem(check(text_for(points, num_legs_to_run=-1)))
    assert "the leg from waypoint 3 back to waypoint 1 is 40.0 km" in problem and "max_leg_km" in problem


# ---------------------------------------------------------------- areas

BOX = ((61.0, 2.0), (61.0, 3.5), (61.8, 3.5), (61.8, 2.0))


def test_every_waypoint_inside_the_operating_area():
    rules = SafetyRules(operating_area=BOX)
    assert check(text_for(TRIANGLE), rules).ok
    points = [at(5, 0), at(25, 270)]  # 25 km west of the fix is 2.03 E: still inside
    assert check(text_for(points, num_legs_to_run=-2), rules).ok
    points = [at(5, 0), at(29, 270)]  # 29 km west is 1.96 E: outside
    problem = only_problem(check(text_for(points, num_legs_to_run=-2), rules))
    assert problem.startswith("waypoint 2 ") and "outside the operating area (operating_area)" in problem


def test_every_waypoint_outside_the_exclusion_areas():
    wind_farm = tuple(at(2, b, TRIANGLE[1]) for b in (0, 90, 180, 270))  # a diamond round waypoint 2
    elsewhere = tuple(at(2, b, at(20, 200)) for b in (0, 90, 180, 270))
    assert check(text_for(TRIANGLE), SafetyRules(exclusion_areas=(elsewhere,))).ok
    problems = check(text_for(TRIANGLE), SafetyRules(exclusion_areas=(elsewhere, wind_farm))).problems
    assert [p for p in problems if p.startswith("waypoint")] == [
        p for p in problems if p.startswith("waypoint 2 ") and "inside exclusion area 2 (exclusion_areas[1])" in p]
    # the legs into and out of waypoint 2 cross the wind farm too
    assert sorted(p for p in problems if p.startswith("the leg")) == [
        "the leg from waypoint 1 to waypoint 2 crosses exclusion area 2 (exclusion_areas[1])",
        "the leg from waypoint 2 to waypoint 3 crosses exclusion area 2 (exclusion_areas[1])",
    ]


def test_a_leg_between_allowed_waypoints_must_not_cross_an_exclusion_area():
    a, b = at(5, 0), at(5, 0, at(10, 90))                   # 10 km apart, west to east
    mid = at(5, 90, a)
    platform = tuple(at(1, bearing, mid) for bearing in (0, 90, 180, 270))   # a 1 km diamond on the leg
    beside = tuple(at(1, bearing, at(3, 0, mid)) for bearing in (0, 90, 180, 270))  # 3 km north of it
    text = text_for([a, b], num_legs_to_run=-2)
    assert check(text, SafetyRules(exclusion_areas=(beside,))).ok
    problem = only_problem(check(text, SafetyRules(exclusion_areas=(platform,))))
    assert problem == "the leg from waypoint 1 to waypoint 2 crosses exclusion area 1 (exclusion_areas[0])"


def test_the_leg_from_the_fix_to_the_first_waypoint_counts_too():
    first = at(10, 0)
    on_the_way = tuple(at(1, bearing, at(5, 0)) for bearing in (0, 90, 180, 270))
    problem = only_problem(check(text_for([first], num_legs_to_run=-1), SafetyRules(exclusion_areas=(on_the_way,))))
    assert problem == "the leg from the last GPS fix to waypoint 1 crosses exclusion area 1 (exclusion_areas[0])"


def test_a_leg_must_not_cut_across_a_bay_outside_a_concave_operating_area():
    frame = LocalFrame(*FIX)

    def km(x, y):
        lat, lon = frame.to_latlon(x * 1000.0, y * 1000.0)
        return float(lat), float(lon)

    # A U open to the north: two arms (x -15..-5 and 5..15) on a base (y -15..-5); the bay between is outside.
    u_shape = tuple(km(x, y) for x, y in
                    ((-15, 5), (-5, 5), (-5, -5), (5, -5), (5, 5), (15, 5), (15, -15), (-15, -15)))
    rules = SafetyRules(operating_area=u_shape)
    fix = km(-10, 2)
    across_the_bay = text_for([km(-10, 0), km(10, 0)], num_legs_to_run=-2)
    assert only_problem(check(across_the_bay, rules, fix=fix)) == (
        "the leg from waypoint 1 to waypoint 2 leaves the operating area between its ends (operating_area)")
    round_the_bay = text_for([km(-10, -10), km(10, -10), km(10, 0)], num_legs_to_run=-2)
    assert check(round_the_bay, rules, fix=fix).ok


# ---------------------------------------------------------------- what the guard cannot judge


def test_rows_the_glider_would_ignore_are_refused():
    lines = text_for(TRIANGLE).splitlines()
    lines.insert(lines.index("<end:waypoints>"), "230.0000\t6124.0000")
    problem = only_problem(check("\n".join(lines) + "\n"))
    assert "beyond num_waypoints 3" in problem


@pytest.mark.parametrize("hidden", ["\r", "\u2028", "\x0c"])
def test_a_row_hidden_behind_a_lone_line_break_in_a_comment_is_refused(hidden):
    # To a reader that ends lines at CR (or U+2028, FF) the comment hides a second row
    # thousands of km away, which the glider would fly as waypoint 2 of 3.
    lines = text_for(TRIANGLE).splitlines()
    first = lines.index("<start:waypoints>") + 1
    lines[first] += f" # start{hidden}-7000.0000\t2000.0000"
    problem = only_problem(check("\n".join(lines) + "\n"))
    assert f"waypoint 1 (goto_l10.ma:{first + 1})" in problem and "inside the line" in problem


def test_fields_split_by_non_ascii_whitespace_are_refused():
    lines = text_for(TRIANGLE).splitlines()
    first = lines.index("<start:waypoints>") + 1
    lines[first] = lines[first].replace("\t", "\u00a0")
    problem = only_problem(check("\n".join(lines) + "\n"))
    assert f"waypoint 1 (goto_l10.ma:{first + 1})" in problem and "outside a comment" in problem


@pytest.mark.parametrize("fix", [(math.nan, 2.5), (61.4, math.inf), (95.0, 2.5), (None, None), ()])
def test_no_valid_fix_means_no_upload(fix):
    problem = only_problem(check(text_for(TRIANGLE), fix=fix))
    assert "last GPS fix" in problem


def test_without_a_fix_the_other_rules_are_still_checked():
    near = at(5, 0)
    verdict = check(text_for([near, at(31, 90, near)], num_legs_to_run=-2), fix=(math.nan, math.nan))
    assert len(verdict.problems) == 2
    assert "last GPS fix" in verdict.problems[0]
    assert "waypoint 1 to waypoint 2" in verdict.problems[1] and "max_leg_km" in verdict.problems[1]


def test_a_bad_latitude_far_from_the_fix_is_not_called_a_swap():
    lines = text_for(TRIANGLE).splitlines()
    row = lines.index("<start:waypoints>") + 1
    lines[row] = "230.0000\t9224.0000"  # read lat-first it would be (2.5, 92.4): nowhere near the fix
    problem = only_problem(check("\n".join(lines) + "\n"))
    assert problem.startswith("waypoint 1 (") and "92.4000 degrees" in problem
    assert "swap" not in problem


@pytest.mark.parametrize("rules, name", [
    (SafetyRules(max_leg_km=math.nan), "max_leg_km"),
    (SafetyRules(max_first_waypoint_km=-1.0), "max_first_waypoint_km"),
    (SafetyRules(max_waypoints=0), "max_waypoints"),
    (SafetyRules(operating_area=((61.0, 2.0), (62.0, 3.0))), "operating_area"),
    (SafetyRules(exclusion_areas=(BOX, ((61.0, 2.0), (61.0, math.nan), (62.0, 3.0)))), "exclusion_areas[1]"),
])
def test_rules_that_cannot_be_checked_against_refuse(rules, name):
    problem = only_problem(check(text_for(TRIANGLE), rules))
    assert name in problem


def test_real_sfmc_file_is_judged(goto_files):
    text = (goto_files / "sfmc-api-python_goto_l90.ma").read_text()
    fix = (44.66, -124.11)
    verdict = check(text, fix=fix)
    # -12406.12 4439.3 to -12507.75 4439.36 is about 81 km of longitude at 44.66 N
    assert [p for p in verdict.problems if "waypoint 1 to waypoint 2" in p and "max_leg_km" in p]
    assert check(text, SafetyRules(max_leg_km=100), fix=fix).ok


# ---------------------------------------------------------------- polygons


def test_point_in_polygon():
    square = ((0, 0), (0, 1), (1, 1), (1, 0))
    assert point_in_polygon(0.5, 0.5, square)
    assert not point_in_polygon(1.5, 0.5, square)
    assert not point_in_polygon(0.5, -0.01, square)
    assert point_in_polygon(0.0, 0.5, square)  # on an edge counts as inside
    assert point_in_polygon(1.0, 1.0, square + ((0, 0),))  # a closed ring works too
    # (lat, lon): a U open to the north, its notch between lon 1 and 2 above lat 1
    u_shape = ((0, 0), (0, 3), (3, 3), (3, 2), (1, 2), (1, 1), (3, 1), (3, 0))
    assert point_in_polygon(0.5, 0.5, u_shape) and point_in_polygon(2.5, 2.5, u_shape)
    assert not point_in_polygon(2.0, 1.5, u_shape)  # in the notch
    assert point_in_polygon(1.5, 2.0, u_shape)  # on the notch's edge
    dateline = ((-1, 179), (-1, -179), (1, -179), (1, 179))
    assert point_in_polygon(0, 179.5, dateline) and point_in_polygon(0, -179.5, dateline)
    assert not point_in_polygon(0, 0, dateline)
    assert not point_in_polygon(0.5, 0.5, ((0, 0), (1, 1)))
    assert not point_in_polygon(math.nan, 0.5, square)


# ---------------------------------------------------------------- never raises

finite_or_not = st.floats(allow_nan=True, allow_infinity=True)


def assert_judged(verdict: SafetyVerdict) -> None:
    """The check really judged the file: it did not fall back to its fail-closed catch-all.

    The catch-all refuses whatever it is handed, so "never raises" alone would also pass
    for a check that crashes on every input (and so refuses every plan).
    """
    assert isinstance(verdict, SafetyVerdict)
    assert verdict.ok == (verdict.problems == ())
    assert not any("could not judge" in p for p in verdict.problems), verdict.problems


def test_assert_judged_catches_a_check_that_always_crashes(monkeypatch):
    import engine.checks.safety

    def broken(*args, **kwargs):
        raise RuntimeError("bug")

    monkeypatch.setattr(engine.checks.safety, "_judge", broken)
    verdict = check_goto_text(text_for(TRIANGLE), last_fix=FIX, rules=RULES)
    assert not verdict.ok                       # still fails closed: nothing would be sent
    with pytest.raises(AssertionError):
        assert_judged(verdict)


@settings(max_examples=300, deadline=None)
@given(st.text() | st.lists(st.sampled_from(text_for(TRIANGLE).splitlines()) | st.text(max_size=10),
                            max_size=20).map("\n".join),
       st.tuples(finite_or_not, finite_or_not))
def test_check_never_raises(text, fix):
    assert_judged(check_goto_text(text, last_fix=fix, rules=SafetyRules(operating_area=BOX)))


@settings(max_examples=100, deadline=None)
@given(st.lists(st.tuples(st.floats(-90, 90), st.floats(-180, 180)), min_size=1, max_size=8),
       st.tuples(st.floats(-90, 90), st.floats(-180, 180)))
def test_any_written_plan_is_judged_without_raising(points, fix):
    verdict = check_goto_text(text_for(points), last_fix=fix,
                              rules=SafetyRules(exclusion_areas=(BOX,), operating_area=BOX))
    assert verdict.goto is not None
    assert_judged(verdict)


@pytest.mark.parametrize("thing", [None, b"behavior_name=goto_list\n", 42])
def test_not_even_text_is_refused_without_raising(thing):
    verdict = check_goto_text(thing, last_fix=FIX, rules=RULES)
    assert not verdict.ok and verdict.goto is None
