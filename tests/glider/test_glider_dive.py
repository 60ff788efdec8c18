"""Flying a dive by dead reckoning: headings from the goto_list, achievements, completion."""
from __future__ import annotations

import math

import numpy as np
import pytest

from engine.geo import LocalFrame
from engine.glider.dive import fly_dive
from engine.glider.goto_list import GotoList, WaypointList

FRAME = LocalFrame(31.4, -80.9)
T0 = 1677628800.0


def goto(points_xy, legs=-1, radius=100.0, initial=0):
    latlon = tuple(tuple(float(c) for c in FRAME.to_latlon(x, y)) for x, y in points_xy)
    return GotoList(WaypointList(latlon, num_legs_to_run=legs, initial_wpt=initial, list_when_wpt_dist_m=radius,
                                 source="test"), FRAME, 0.0, 0.0, T0)


def fly(g, n_steps, estimate=None, correction=False, speed=0.3, dr_fix=(0.0, 0.0, T0), **kw):
    return fly_dive(g, dr_fix, estimate, correction=correction, speed_mps=speed, t0=T0,
                    duration_s=60.0 * n_steps, **kw)


def test_the_glider_steers_a_straight_dead_reckoned_line_to_its_waypoint():
    f = fly(goto([(3000.0, 4000.0)]), 240)
    assert np.allclose(np.degrees(f.headings_rad), math.degrees(math.atan2(3, 4)))
    assert f.achieved == () and f.goto.index == 0 and f.completed_s is None
    assert len(f.times) == 241 and f.duration_s == 240 * 60.0
    assert (f.water_dx, f.water_dy) == pytest.approx((0.3 * 0.6 * 14400, 0.3 * 0.8 * 14400))


def test_the_glider_achieves_waypoints_in_turn_by_dead_reckoning():
    f = fly(goto([(0.0, 1000.0), (1000.0, 1000.0)]), 120)
    # 900 m of dead reckoning at 0.3 m/s: 3000 s = 50 steps to be within 100 m of the first
    assert [a.index for _, a in f.achieved][:2] == [0, 1]
    assert T0 + 3000.0 <= f.achieved[0][0] <= T0 + 3060.0     # on a step start, within a rounding
    assert int(np.argmax(f.indices == 1)) == round((f.achieved[0][0] - T0) / 60.0)
    assert np.allclose(np.degrees(f.headings_rad[51:60]), 90.0, atol=6.0)


def test_with_current_correction_the_glider_aims_off_by_its_estimate():
    f = fly(goto([(0.0, 20_000.0)]), 60, estimate=(0.1, 0.0), correction=True)
    assert np.allclose(np.degrees(f.headings_rad), 360.0 - math.degrees(math.asin(1 / 3)))


def test_without_correction_its_estimate_still_moves_its_dead_reckoning():
    # it thinks it drifts east at 0.1 m/s, so it keeps turning back toward the waypoint
    f = fly(goto([(0.0, 20_000.0)]), 240, estimate=(0.1, 0.0))
    headings = np.degrees(f.headings_rad)
    assert headings[0] == 0.0
    assert np.all(np.diff(np.unwrap(f.headings_rad)) < 0)  # turning west, step after step
    dr_x = 0.1 * 60.0 * 239 + 0.3 * 60.0 * np.sum(np.sin(f.headings_rad[:-1]))
    dr_y = 0.3 * 60.0 * np.sum(np.cos(f.headings_rad[:-1]))
    assert headings[-1] == pytest.approx(math.degrees(math.atan2(-dr_x, 20_000.0 - dr_y)) % 360.0)


def test_dead_reckoning_starts_at_the_fix_and_counts_the_estimate_from_the_fix_time():
    # the fix was 100 s before the dive: the glider believes it has drifted 0.1 x 100 m east since
    f = fly(goto([(10.0, 5000.0)]), 1, estimate=(0.1, 0.0), dr_fix=(0.0, 0.0, T0 - 100.0))
    north = math.degrees(f.headings_rad[0])
    assert min(north, 360.0 - north) < 1e-9


def test_a_traverse_once_list_completes_steers_no_more_and_the_dive_ends_after_the_climb():
    g = goto([(0.0, 900.0), (0.0, 2700.0)], legs=-2)
    f = fly(g, 240, end_after_completion=lambda elapsed: elapsed + 90.0)
    assert [(a.index, a.completed) for _, a in f.achieved] == [(0, False), (1, True)]
    assert f.completed_s == 8700.0                     # 2600 m of dead reckoning at 0.3 m/s, on the next step
    assert f.duration_s == pytest.approx(8700.0 + 90.0)  # the climb, on the last heading
    assert np.all(np.degrees(f.headings_rad) == 0.0) and f.goto.completed
    assert g.index == 0 and not g.completed            # the caller's list is not touched
    planner = fly(g, 240)                              # a planner that knows no depths surfaces at once
    assert planner.duration_s == 8700.0


def test_a_looped_list_wraps_and_n_legs_stop_after_n():
    square = [(0.0, 600.0), (600.0, 600.0), (600.0, 0.0), (0.0, 0.0)]
    looped = fly(goto(square, legs=-1), 240)
    assert [a.index for _, a in looped.achieved][:6] == [0, 1, 2, 3, 0, 1] and looped.completed_s is None
    five = fly(goto(square, legs=5), 240)
    assert [a.index for _, a in five.achieved] == [0, 1, 2, 3, 0] and five.achieved[-1][1].completed


def test_an_already_completed_list_is_a_dive_of_nothing():
    g = goto([(0.0, 0.0)], legs=-2)
    g.check(0.0, 0.0, T0)
    assert g.completed
    f = fly(g, 240)
    assert f.duration_s == 0.0 and f.completed_s == 0.0


def test_states_after_each_achievement_when_asked():
    f = fly(goto([(0.0, 900.0), (0.0, 2700.0)], legs=-2), 240, keep_states=True)
    assert [s.index for s in f.states] == [1, 1] and [s.completed for s in f.states] == [False, True]


@pytest.mark.parametrize("fraction", [0.0, 0.4, 1.0])
def test_past_its_expected_time_the_glider_flies_on_at_the_fraction_of_its_speed_it_was_learned_to(fraction):
    """A 4 h dive expected to end after 3 h 10 min 30 s (mid-step): the speed changes there, to the second,
    and dead reckoning measures the speed flown."""
    after = 3 * 3600.0 + 630.0
    f = fly(goto([(0.0, 50_000.0)]), 240, overrun=(after, fraction))
    run = 0.3 * (after + fraction * (4 * 3600.0 - after))
    assert float(np.sum(f.water_v * np.diff(f.times))) == pytest.approx(run)
    assert f.water_dy == pytest.approx(run) and f.duration_s == 4 * 3600.0
    assert np.isclose(f.times - T0, after).any()          # a step ends where the speed changes
