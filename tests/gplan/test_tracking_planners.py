"""The GENIoS and naive planners: where the waypoints take the glider, with numbers."""
import itertools
import math
import textwrap

import numpy as np
import pytest
import yaml

import engine.flow.spec as flow_spec
from engine.flow.analytic import Bounded, Uniform
from engine.flow.spec import flow_from_spec
from engine.geo import distance_m
from engine.glider.steering import heading_rad as glider_heading_rad  # the steering law, as a cross-check
from engine.gplan.model import GliderModel, Mission
from engine.gplan.naive import plan_naive
from engine.gplan.tracking import plan_genios
from engine.checks.safety import SafetyRules, check_goto_text
from engine.slocum.goto import format_goto, make_goto
from tests.gplan.reef import FIX, FRAME, GLIDER, T0, TAU, at_xy, xy

STILL = Uniform(0.0, 0.0)
MAX_LEG_M = 30_000.0  # the default safety rules' max_leg_km
FAR = SafetyRules(max_first_waypoint_km=100.0, max_leg_km=100.0)  # rules that let a 60 km target be the waypoint


def passes_the_safety_check(plan, rules=SafetyRules(), fix=None):
    text = format_goto(make_goto(plan.waypoints, num_legs_to_run=plan.num_legs_to_run, initial_wpt=0))
    verdict = check_goto_text(text, last_fix=fix or FIX, rules=rules)
    return verdict.ok or verdict.problems


def mooring(x, y, radius_m=500.0):
    return Mission("virtual_mooring", (at_xy(x, y),), radius_m)


def cross_track_m(start, end, target):
    """Signed distance of `end` to the left of the line start -> target (metres, frame coordinates)."""
    (sx, sy), (ex, ey), (tx, ty) = xy(start), xy(end), xy(target)
    dx, dy = tx - sx, ty - sy
    return (dx * (ey - sy) - dy * (ex - sx)) / math.hypot(dx, dy)


def grays_reef_flow():
    block = flow_spec.__doc__.split("    flow:\n", 1)[1]
    return flow_from_spec(yaml.safe_load(textwrap.dedent("    flow:\n" + block))["flow"])


# --- Zermelo in uniform flow ---------------------------------------------------------------

def test_in_uniform_cross_flow_genios_flies_zermelos_heading_and_makes_good_his_speed():
    target = (0.0, 60_000.0)
    plan = plan_genios(FIX, T0, mooring(*target), 0, GLIDER, Uniform(0.1, 0.0))
    leg = plan.legs[0]
    sx, sy = xy(leg.start)
    assert (sx, sy) == pytest.approx((0.1 * 720.0, 0.0), abs=1e-6)  # drifted at the surface first
    los = math.atan2(target[0] - sx, target[1] - sy)
    ex, ey = math.sin(los), math.cos(los)
    f_cross, f_along = -0.1 * ey, 0.1 * ex
    assert leg.heading_deg == pytest.approx(math.degrees(los + math.asin(f_cross / 0.3)) % 360.0, abs=0.01)
    assert leg.heading_deg == pytest.approx(340.5, abs=0.1)
    made_good = math.sqrt(0.3 ** 2 - f_cross ** 2) + f_along
    end = xy(leg.end)
    expected = (sx + made_good * TAU * ex, sy + made_good * TAU * ey)
    assert math.hypot(end[0] - expected[0], end[1] - expected[1]) < 0.01 * made_good * TAU
    assert plan.predicted_surfacing[2] == T0 + 720.0 + TAU
    assert plan.predicted_surfacing[:2] == pytest.approx(leg.end)
    assert leg.feasible and leg.note == "" and plan.warnings == ()


def test_in_cross_flow_genios_stays_on_the_line_while_naive_drifts_off_by_current_times_time():
    target = at_xy(0.0, 60_000.0)
    flow = Uniform(0.1, 0.0)
    genios = plan_genios(FIX, T0, mooring(*xy(target)), 0, GLIDER, flow)
    naive = plan_naive(FIX, T0, mooring(*xy(target)), 0, GLIDER, flow=flow, rules=FAR)
    assert len(genios.legs) == len(naive.legs) == 6  # 24 h of 4 h dives and 12 min surfacings
    for leg in genios.legs:
        assert abs(cross_track_m(leg.start, leg.end, target)) < 10.0
    # the naive glider steers by dead reckoning at the target; on its first dive it knows
    # nothing of the current and ends off the line by current x dive time
    assert cross_track_m(naive.legs[0].start, naive.legs[0].end, target) == pytest.approx(-0.1 * TAU, rel=0.01)
    for leg in naive.legs[1:]:
        # later its own estimate turns it toward the target as it drifts (a pursuit curve),
        # but without aiming off it still loses most of the current's cross-line part
        (sx, sy), (tx, ty) = xy(leg.start), xy(target)
        f_left = 0.1 * -(ty - sy) / math.hypot(tx - sx, ty - sy)
        assert 0.9 * f_left * TAU > cross_track_m(leg.start, leg.end, target) > f_left * TAU
    assert naive.waypoints == (target,)
    # what the naive pilot expects (still water) is off by the same 1.4 km
    expected = plan_naive(FIX, T0, mooring(*xy(target)), 0, GLIDER, rules=FAR)
    offset = distance_m(*expected.predicted_surfacing[:2], *naive.predicted_surfacing[:2])
    assert offset == pytest.approx(0.1 * (TAU + 720.0), rel=0.01)


def test_genios_legs_end_on_their_lines_in_a_tide_with_a_residual():
    flow = grays_reef_flow()
    target = at_xy(40_000.0, -20_000.0)
    plan = plan_genios(FIX, T0, mooring(*xy(target)), 0, GLIDER, flow)
    headings = [leg.heading_deg for leg in plan.legs]
    assert max(headings) - min(headings) > 5.0  # the tide turns and the heading with it
    for leg in plan.legs:
        assert abs(cross_track_m(leg.start, leg.end, target)) < 20.0
        assert leg.feasible
    # and every leg gets the glider closer
    remaining = [distance_m(*leg.end, *target) for leg in plan.legs]
    assert all(b < a for a, b in zip(remaining, remaining[1:]))


# --- what the glider really does with the waypoints -----------------------------------------

def fly_independently(waypoint, start_latlon, t_start, flow, glider, estimate=None, dt=20.0, *, onward=(), track=None):
    """A separate, simple glider: surface drift, then one dive steering at `waypoint` by dead reckoning
    (with its current estimate; aiming off by it with gsim's own steering law when correction is on),
    then at each of `onward` once its dead reckoning is within the waypoint radius; true positions
    (frame metres) appended to `track`."""
    def vel(x, y, t):
        s = flow.velocity(*FRAME.to_latlon(x, y), t)
        return float(s.u), float(s.v)

    def rk4(x, y, t, wx, wy, h):
        k1 = vel(x, y, t)
        k2 = vel(x + h / 2 * (wx + k1[0]), y + h / 2 * (wy + k1[1]), t + h / 2)
        k3 = vel(x + h / 2 * (wx + k2[0]), y + h / 2 * (wy + k2[1]), t + h / 2)
        k4 = vel(x + h * (wx + k3[0]), y + h * (wy + k3[1]), t + h)
        return (x + h * (wx + (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0]) / 6),
                y + h * (wy + (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1]) / 6))

    x, y = xy(start_latlon)
    t = t_start
    for _ in range(int(glider.surface_time_s / dt)):
        x, y = rk4(x, y, t, 0.0, 0.0, dt)
        t += dt
    waypoints = [xy(w) for w in (waypoint, *onward)]
    wpx, wpy = waypoints.pop(0)
    drx, dry = x, y
    cx, cy = estimate or (0.0, 0.0)
    aim = estimate if glider.current_correction else None
    for _ in range(int(glider.surfacing_interval_s / dt)):
        if waypoints and math.hypot(wpx - drx, wpy - dry) <= glider.waypoint_radius_m:
            wpx, wpy = waypoints.pop(0)
        psi = glider_heading_rad(wpx - drx, wpy - dry, glider.speed_mps, aim)
        wx, wy = glider.speed_mps * math.sin(psi), glider.speed_mps * math.cos(psi)
        x, y = rk4(x, y, t, wx, wy, dt)
        drx, dry = drx + dt * (wx + cx), dry + dt * (wy + cy)
        t += dt
        if track is not None:
            track.append((x, y))
    return at_xy(x, y), t


@pytest.mark.parametrize("planner", ["track", "naive"])
@pytest.mark.parametrize("estimate, correction", [(None, False), ((0.12, -0.05), False), ((0.12, -0.05), True)])
def test_the_predicted_surfacing_is_where_the_waypoints_really_take_the_glider(planner, estimate, correction):
    flow = grays_reef_flow()
    mission = mooring(25_000.0, 10_000.0)
    glider = GliderModel(current_correction=correction)
    if planner == "track":
        plan = plan_genios(FIX, T0, mission, 0, glider, flow, glider_current=estimate)
    else:
        plan = plan_naive(FIX, T0, mission, 0, glider, flow=flow, glider_current=estimate)
    (lat, lon), t = fly_independently(plan.waypoints[0], FIX, T0, flow, glider, estimate)
    assert t == pytest.approx(plan.predicted_surfacing[2])
    assert distance_m(lat, lon, *plan.predicted_surfacing[:2]) < 1.0


def test_genios_waypoints_are_not_reached_before_the_glider_surfaces():
    flow = Uniform(0.1, 0.05)
    plan = plan_genios(FIX, T0, mooring(60_000.0, 40_000.0), 0, GLIDER, flow)  # a day's transit away
    # no estimate on the first dive: dead reckoning covers 0.3 m/s x 4 h; the waypoint is 1.5 x that + 1 km out
    assert distance_m(*plan.legs[0].start, *plan.legs[0].waypoint) == pytest.approx(1.5 * 0.3 * TAU + 1000.0, rel=1e-3)
    for leg in plan.legs[1:]:
        # then the glider dead-reckons with its estimate (the current): it thinks it ends at
        # start + (through water + current) x dive time, still half a leg + 1 km short
        h = math.radians(leg.heading_deg)
        vx, vy = 0.3 * math.sin(h) + 0.1, 0.3 * math.cos(h) + 0.05
        sx, sy = xy(leg.start)
        wx, wy = xy(leg.waypoint)
        short_m = math.hypot(wx - (sx + vx * TAU), wy - (sy + vy * TAU))
        assert short_m >= 0.5 * math.hypot(vx, vy) * TAU + 1000.0 - 1.0


# --- saturation, station keeping, line control --------------------------------------------

def test_a_cross_flow_beating_the_glider_saturates_the_heading_and_says_so():
    plan = plan_genios(FIX, T0, mooring(0.0, 60_000.0), 0, GLIDER, Uniform(0.42, 0.0))
    leg = plan.legs[0]
    assert not leg.feasible
    assert leg.heading_deg == pytest.approx(270.0, abs=0.5)  # everything into the current
    assert leg.note == "cross-flow 0.42 m/s beats the glider (0.30): heading saturated"
    assert "leg 1: cross-flow 0.42 m/s beats the glider (0.30): heading saturated" in plan.warnings
    # it loses 0.12 m/s sideways rather than 0.42
    assert xy(leg.end)[0] - xy(leg.start)[0] == pytest.approx(0.12 * TAU, rel=0.01)


def test_a_head_current_is_reported_as_no_progress():
    plan = plan_genios(FIX, T0, mooring(0.0, 60_000.0), 0, GLIDER, Uniform(0.0, -0.35))
    assert not plan.legs[0].feasible and "no heading makes progress" in plan.legs[0].note
    assert any(w.startswith("leg 1: head current 0.35 m/s") for w in plan.warnings)


def test_on_station_the_glider_circles_an_aim_point_that_holds_it_near_the_target():
    flow = Uniform(0.1, 0.0)
    plan = plan_genios(FIX, T0, mooring(0.0, 0.0), 0, GLIDER, flow)
    leg = plan.legs[0]
    assert leg.note.startswith("station keeping")
    assert leg.feasible
    # One waypoint, looped, so the goto_list keeps circling it.
    assert plan.waypoints == (leg.waypoint,) and plan.num_legs_to_run == -1
    # The aim point sits up-current (west) of the target, against the 0.1 m/s set to the east.
    aim_x, _ = xy(leg.waypoint)
    assert aim_x < 0
    # Holding a fixed heading into the current would end 0.2 m/s x 4 h = 2.9 km west of it;
    # circling the aim point the glider surfaces within a few hundred metres.
    assert distance_m(*leg.end, *FIX) < 1000.0
    # And the choice was worth making: the target itself as the aim point does worse.
    naive = plan_naive(FIX, T0, mooring(0.0, 0.0), 0, GLIDER, flow=flow)
    assert distance_m(*leg.end, *FIX) < distance_m(*naive.legs[0].end, *FIX)


def test_arriving_during_the_horizon_ends_the_list_at_the_station_point():
    plan = plan_genios(FIX, T0, mooring(9000.0, 0.0), 0, GLIDER, STILL)   # about two dives away
    notes = [leg.note for leg in plan.legs]
    first_station = next(i for i, n in enumerate(notes) if n.startswith("station keeping"))
    assert 0 < first_station < len(plan.legs) - 1
    assert plan.waypoints == tuple(leg.waypoint for leg in plan.legs[:first_station + 1])
    assert distance_m(*plan.waypoints[-1], *at_xy(9000.0, 0.0)) < 1.0   # later legs hold at the target
    assert plan.num_legs_to_run == -2                                 # flown once, not looped back


def test_line_control_shuttles_between_targets_on_the_predicted_track():
    a, b = at_xy(0.0, 0.0), at_xy(0.0, 3000.0)
    mission = Mission("line_control", (a, b), radius_m=500.0)
    plan = plan_genios(FIX, T0, mission, 0, GLIDER, STILL)
    # at A already: off to B. Each 4.3 km dive is longer than the 3 km line, so every leg
    # reaches a target and turns there (the target is its waypoint, then one toward the other)
    assert plan.legs[0].target_index == 1
    assert all(leg.note.startswith("through target") for leg in plan.legs)
    assert plan.waypoints[:2] == (b, plan.waypoints[1]) and plan.num_legs_to_run == -2
    assert plan.target_index == 0  # the target at the next surfacing, after turning at B
    # the predicted track shuttles on the line instead of running hours past its ends
    for leg in plan.legs:
        for x, y in (xy(leg.start), xy(leg.end)):
            assert abs(x) < 50.0 and -600.0 < y < 3600.0
    assert len({leg.target_index for leg in plan.legs}) == 2
    assert plan_naive(FIX, T0, mission, 1, GLIDER).waypoints == (b, a)
    assert plan_naive(FIX, T0, mission, 0, GLIDER).waypoints == (b, a)  # at A already: B first


def test_line_control_set_off_its_line_steers_back_onto_it_within_two_dives():
    # a first dive on a wrong forecast left the glider 2.6 km east of the line A-B
    a, b = at_xy(0.0, 0.0), at_xy(0.0, 30_000.0)
    fix = at_xy(2600.0, 12_000.0)
    plan = plan_genios(fix, T0, Mission("line_control", (a, b), radius_m=500.0), 1, GLIDER, STILL)
    (x1, y1), (x2, y2) = xy(plan.legs[0].end), xy(plan.legs[1].end)
    # aimed at B itself it would still be 2.6 km x (1 - 3.7 / 18) = 2 km off after one dive
    assert abs(x1) < 600.0 and abs(x2) < 100.0
    assert 12_000.0 < y1 < y2
    (lat, lon), _ = fly_independently(plan.waypoints[0], fix, T0, STILL, GLIDER)
    assert distance_m(lat, lon, *plan.legs[0].end) < 5.0


def test_line_control_turns_off_the_target_when_turning_at_it_would_pass_outside_the_radius():
    # a 0.05 m/s cross-current the glider does not know it is in (no estimate yet): turning at
    # B by its dead reckoning, it would pass about 500 m east of B, at the edge of the radius
    a, b = at_xy(0.0, 0.0), at_xy(0.0, 6000.0)
    fix = at_xy(0.0, 3000.0)
    flow = Uniform(0.05, 0.0)
    plan = plan_genios(fix, T0, Mission("line_control", (a, b), radius_m=500.0), 1, GLIDER, flow)
    assert plan.legs[0].note.startswith("through target 2")
    assert "turning" in plan.legs[0].note and plan.waypoints[0] != b
    # where its dead reckoning will be when it is at B: the current it does not know, times the
    # dive's hours to B (3 km in about 3 h), up-current of B
    (wx, wy), (bx, by) = xy(plan.waypoints[0]), xy(b)
    assert 400.0 < bx - wx < 700.0 and abs(wy - by) < 150.0
    # flown by a separate glider: the turn brings it within 100 m of B; at B itself it would not
    # come within half the radius
    track, at_b = [], []
    fly_independently(plan.waypoints[0], fix, T0, flow, GLIDER, onward=plan.waypoints[1:2], track=track)
    fly_independently(b, fix, T0, flow, GLIDER, onward=plan.waypoints[1:2], track=at_b)
    assert min(math.hypot(x - bx, y - by) for x, y in track) < 100.0
    assert min(math.hypot(x - bx, y - by) for x, y in at_b) > 250.0


def test_line_control_turns_at_the_end_of_the_line_by_its_dead_reckoning_not_an_hour_past_it():
    # the tide has turned since the last dive: the glider's estimate says 0.1 m/s toward A, the flow
    # is 0.15 m/s toward B. Steering for B by that belief it gets there long after it truly is there:
    # turning at B itself it runs on kilometres past the end of the line before it turns
    a, b = at_xy(0.0, 0.0), at_xy(0.0, 6000.0)
    fix, stale = at_xy(0.0, 3000.0), (0.0, -0.1)
    flow = Uniform(0.0, 0.15)
    plan = plan_genios(fix, T0, Mission("line_control", (a, b), radius_m=500.0), 1, GLIDER, flow, glider_current=stale)
    assert plan.legs[0].note.startswith("through target 2") and "dead reckoning" in plan.legs[0].note
    # the turn point is short of B, by what its belief will lag: flown by a separate glider, it
    # passes B and turns there
    track, at_b = [], []
    fly_independently(plan.waypoints[0], fix, T0, flow, GLIDER, stale, onward=plan.waypoints[1:2], track=track)
    fly_independently(b, fix, T0, flow, GLIDER, stale, onward=plan.waypoints[1:2], track=at_b)
    bx, by = xy(b)
    assert xy(plan.waypoints[0])[1] < by - 1000.0
    assert min(math.hypot(x - bx, y - by) for x, y in track) < 100.0
    assert max(y for _, y in track) - by < 150.0              # not past the end of the line
    assert max(y for _, y in at_b) - by > 2000.0               # turning at B itself: kilometres past it
    # after the turn it heads back along the line, not off it
    assert max(abs(x) for x, _ in track) < 150.0


def test_line_control_with_three_targets_goes_round_the_loop():
    pts = (at_xy(0.0, 0.0), at_xy(0.0, 2000.0), at_xy(2000.0, 2000.0))
    plan = plan_genios(FIX, T0, Mission("line_control", pts, radius_m=300.0), 0,
                       GliderModel(surfacing_interval_s=3600.0, surface_time_s=0.0), STILL, horizon_s=8 * 3600.0)
    visited = [leg.target_index for leg in plan.legs]
    assert [t for i, t in enumerate(visited) if i == 0 or t != visited[i - 1]][:4] == [1, 2, 0, 1]


def test_virtual_mooring_never_switches_targets():
    plan = plan_genios(FIX, T0, mooring(0.0, 1000.0), 0, GLIDER, STILL)
    assert {leg.target_index for leg in plan.legs} == {0} and plan.target_index == 0
    two = Mission("virtual_mooring", (at_xy(0.0, 1000.0), at_xy(0.0, -20_000.0)))
    plan = plan_genios(FIX, T0, two, 1, GLIDER, STILL)
    assert {leg.target_index for leg in plan.legs} == {1} and plan.target_index == 1
    assert round(plan.legs[0].heading_deg) == 180  # toward the second target, as asked


# --- limits --------------------------------------------------------------------------------

@pytest.mark.parametrize("flow", [STILL, Uniform(0.1, 0.2), Uniform(2.0, 0.0), "grays_reef"])
def test_waypoints_stay_within_the_30_km_leg_limit(flow):
    flow = grays_reef_flow() if flow == "grays_reef" else flow
    plan = plan_genios(FIX, T0, mooring(60_000.0, 0.0), 0, GLIDER, flow, horizon_s=48 * 3600)
    assert 1 <= len(plan.waypoints) <= 8
    points = [FIX, *plan.waypoints]
    for p, q in zip(points, points[1:]):
        assert distance_m(*p, *q) < MAX_LEG_M


def test_a_long_horizon_is_cut_at_eight_waypoints_with_a_warning():
    plan = plan_genios(FIX, T0, mooring(60_000.0, 0.0), 0, GLIDER, STILL, horizon_s=48 * 3600)
    assert len(plan.legs) == len(plan.waypoints) == 8
    assert "the horizon needs 12 legs; planned the first 8 (the goto file holds at most 8 waypoints)" in plan.warnings


def test_a_strong_current_pulls_a_waypoint_in_to_keep_the_leg_limit():
    # 0.7 m/s east: after the first dive the glider's own estimate carries its dead reckoning
    # 1 m/s, so waypoint 2 would be 30.4 km from waypoint 1; it comes in to 29.5 km
    plan = plan_genios(FIX, T0, mooring(300_000.0, 0.0), 0, GLIDER, Uniform(0.7, 0.0))
    assert len(plan.waypoints) == 6 and plan.warnings == ()
    gaps = [distance_m(*p, *q) for p, q in zip(plan.waypoints, plan.waypoints[1:])]
    assert gaps[0] == pytest.approx(29_500.0, abs=5.0)
    assert all(g < MAX_LEG_M for g in gaps)


def test_a_current_that_outruns_the_leg_limit_has_the_glider_fly_through_waypoints_within_it():
    # 2 m/s carries the glider 33 km a dive: waypoints within 30 km of each other are achieved
    # mid-dive, and the glider heads for the next; the prediction follows it through the list
    plan = plan_genios(FIX, T0, mooring(300_000.0, 0.0), 0, GLIDER, Uniform(2.0, 0.0))
    assert passes_the_safety_check(plan) is True
    assert plan.num_legs_to_run == -2 and len(plan.waypoints) >= 5
    first = plan.legs[0]
    assert xy(first.end)[0] > xy(plan.waypoints[0])[0] + 1000.0       # on past waypoint 1, toward waypoint 2
    assert plan.predicted_surfacing[2] == T0 + 720.0 + TAU            # a whole dive: the list goes on
    assert "waypoint 2 is pulled in to 29.5 km from waypoint 1 (max_leg_km 30): the glider achieves it " \
           "mid-dive and heads on for waypoint 3" in plan.legs[1].note
    assert any(w.startswith("the glider would fly the whole list by leg") for w in plan.warnings)


def test_naive_targets_beyond_the_limits_get_waypoints_along_the_way():
    plan = plan_naive(FIX, T0, mooring(45_000.0, 0.0), 0, GLIDER)
    assert "target 1 is 45.0 km from the fix and max_first_waypoint_km is 30: heading for a point 29.5 km " \
           "along the way (1 waypoint before the target)" in plan.warnings
    assert len(plan.waypoints) == 2 and distance_m(*plan.waypoints[1], *at_xy(45_000.0, 0.0)) < 1.0
    assert distance_m(*FIX, *plan.waypoints[0]) == pytest.approx(29_500.0, abs=150.0)
    assert plan.num_legs_to_run == -2          # flown once: it ends at the target, never back
    assert passes_the_safety_check(plan) is True


# --- the glider's own current correction ---------------------------------------------------

def test_genios_allows_for_the_gliders_own_current_correction():
    target = (0.0, 60_000.0)
    flow = Uniform(0.1, 0.0)
    plain = plan_genios(FIX, T0, mooring(*target), 0, GLIDER, flow)
    corrected_glider = GliderModel(current_correction=True)
    corrected = plan_genios(FIX, T0, mooring(*target), 0, corrected_glider, flow, glider_current=(0.1, 0.0))
    # the same heading is flown, so the same surfacing, but the waypoint sits on the line itself
    assert corrected.legs[0].heading_deg == pytest.approx(plain.legs[0].heading_deg, abs=0.01)
    assert distance_m(*corrected.predicted_surfacing[:2], *plain.predicted_surfacing[:2]) < 1.0
    assert abs(cross_track_m(corrected.legs[0].start, corrected.waypoints[0], at_xy(*target))) < 1.0
    assert abs(cross_track_m(plain.legs[0].start, plain.waypoints[0], at_xy(*target))) > 1000.0
    naive = plan_naive(FIX, T0, mooring(*target), 0, corrected_glider, flow=flow, glider_current=(0.1, 0.0), rules=FAR)
    assert abs(cross_track_m(naive.legs[0].start, naive.legs[0].end, at_xy(*target))) < 1.0


def test_current_correction_without_an_estimate_is_assumed_zero_and_said():
    plan = plan_genios(FIX, T0, mooring(0.0, 60_000.0), 0, GliderModel(current_correction=True), STILL)
    assert any("current estimate is unknown" in w for w in plan.warnings)
    plan = plan_genios(FIX, T0, mooring(0.0, 60_000.0), 0, GliderModel(current_correction=True), STILL,
                       glider_current=(float("nan"), 0.1))
    assert any("is not usable" in w for w in plan.warnings)


# --- where the flow has no answer ----------------------------------------------------------

def test_outside_the_flow_field_the_flow_counts_as_zero_with_a_warning():
    far_away = Bounded(Uniform(0.3, 0.0), lat_min=20.0, lat_max=21.0, lon_min=-70.0, lon_max=-69.0)
    plan = plan_genios(FIX, T0, mooring(10_000.0, 10_000.0), 0, GLIDER, far_away)
    still = plan_genios(FIX, T0, mooring(10_000.0, 10_000.0), 0, GLIDER, STILL)
    assert plan.predicted_surfacing == pytest.approx(still.predicted_surfacing)
    assert "leg 1: 100% of the predicted track is outside the flow field; the flow there was taken as zero" \
        in plan.warnings


# --- refusals ------------------------------------------------------------------------------

@pytest.mark.parametrize("make", [
    lambda: Mission("orbit", (FIX,)),
    lambda: Mission("line_control", (FIX,)),
    lambda: Mission("virtual_mooring", ()),
    lambda: Mission("virtual_mooring", (FIX,), radius_m=0.0),
    lambda: GliderModel(speed_mps=0.0),
    lambda: GliderModel(surface_time_s=-1.0),
    lambda: plan_genios(FIX, T0, mooring(0.0, 1000.0), 1, GLIDER, STILL),
    lambda: plan_genios(FIX, T0, mooring(0.0, 1000.0), 0, GLIDER, STILL, dt_s=120.0),
    lambda: plan_naive(FIX, T0, mooring(0.0, 1000.0), 0, GLIDER, horizon_s=0.0),
])
def test_impossible_inputs_are_refused(make):
    with pytest.raises(ValueError):
        make()


def test_the_vectorised_and_the_stepwise_rk4_give_the_same_plan():
    flow = grays_reef_flow()
    mission = mooring(30_000.0, -15_000.0)
    fast = plan_genios(FIX, T0, mission, 0, GLIDER, flow)
    slow = plan_genios(FIX, T0, mission, 0, GLIDER, flow, integrator="stepwise")
    for a, b in zip(fast.legs, slow.legs):
        assert distance_m(*a.end, *b.end) < 0.5 and distance_m(*a.waypoint, *b.waypoint) < 0.5


# --- the antimeridian ---------------------------------------------------------------------

def test_a_target_across_the_antimeridian_is_reached_the_short_way():
    fix, target = (-17.0, 179.95), (-17.0, -179.9)   # 15.9 km east, across 180
    plan = plan_genios(fix, T0, Mission("virtual_mooring", (target,)), 0, GLIDER, STILL)
    assert plan.legs[0].heading_deg == pytest.approx(90.0, abs=0.1)
    assert distance_m(*plan.legs[0].end, *target) < distance_m(*fix, *target) - 3000.0
    for lat, lon in plan.waypoints:
        assert -180.0 <= lon <= 180.0


def test_a_flow_source_giving_nan_as_ok_counts_as_no_data_not_nan_waypoints():
    from engine.flow.base import FlowSample

    class NanInside:  # a broken source: NaN velocities with status OK
        def velocity(self, lat, lon, t):
            shape = np.broadcast(np.asarray(lat), np.asarray(lon), np.asarray(t)).shape
            return FlowSample(np.full(shape, np.nan), np.full(shape, np.nan), np.zeros(shape, dtype=np.int8))

    plan = plan_genios(FIX, T0, mooring(10_000.0, 10_000.0), 0, GLIDER, NanInside())
    still = plan_genios(FIX, T0, mooring(10_000.0, 10_000.0), 0, GLIDER, STILL)
    assert np.allclose(plan.waypoints, still.waypoints, rtol=0, atol=1e-9)
    assert "leg 1: 100% of the predicted track is without flow data; the flow there was taken as zero" \
        in plan.warnings


def test_line_control_turns_at_the_end_of_the_shelf_line_whatever_its_stale_estimate_says():
    # the shipped line off Gray's Reef in its tide and residual, the glider 2.5-3.5 km short of its far end
    # with a current estimate from the dive before (0.1-0.2 m/s, two directions), at two hours of the
    # tide: flown by a separate glider, each plan turns it at the end of the line within the dive, and it
    # surfaces on its way back, never on past the end. The planner used to keep a turn point its own
    # prediction never achieved over one it did: 4 of these 16 surfaced 0.6-2.1 km past the end (and 4 of
    # 192 over every hour of the tide, 8 directions, 1.5-3.5 km short; none now).
    from engine.config import load_config
    from engine.geo import bearing_deg, destination
    from tests.engine.shelf import CONFIG_DIR, TRUTH

    cfg = load_config(CONFIG_DIR / "sim-grays-reef-line.yaml").gliders[0]
    mission, glider, flow = cfg.mission, cfg.glider, flow_from_spec(TRUTH)
    (ax, ay), (bx, by) = xy(mission.targets[0]), xy(mission.targets[1])
    length = math.hypot(bx - ax, by - ay)
    ux, uy = (bx - ax) / length, (by - ay) / length
    back = bearing_deg(*mission.targets[1], *mission.targets[0])
    start = 1678406400.0     # the shelf tide's epoch, 2023-03-10
    for short_km, tide_h, toward, speed in itertools.product((2.5, 3.5), (3.0, 6.0), (270, 315), (0.1, 0.2)):
        fix = tuple(float(c) for c in destination(*mission.targets[1], back, short_km * 1000.0))
        estimate = (speed * math.sin(math.radians(toward)), speed * math.cos(math.radians(toward)))
        t = start + tide_h * 3600.0
        plan = plan_genios(fix, t, mission, 1, glider, flow, horizon_s=8 * 3600, glider_current=estimate,
                           rules=cfg.safety)
        assert plan.legs[0].note.startswith("through target 2")
        track = []
        fly_independently(plan.waypoints[0], fix, t, flow, glider, estimate, 60.0, onward=plan.waypoints[1:2],
                          track=track)
        along = [(x - ax) * ux + (y - ay) * uy for x, y in track]
        case = f"{short_km} km short, tide hour {tide_h:g}, estimate {speed} m/s toward {toward}"
        assert along[-1] < length + mission.radius_m, f"{case}: surfaces {along[-1] - length:.0f} m past the end"
        assert along[-1] < max(along) - 100.0, f"{case}: never turned"
