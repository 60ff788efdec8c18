"""The glider's steering law: make good the direction to the waypoint, one saturation rule, one rule on it."""
from __future__ import annotations

import math

import pytest
from hypothesis import assume, given, settings, strategies as st

from engine.glider.steering import ON_WAYPOINT_M, heading_rad, line_components, saturated


def test_no_current_heads_straight_at_the_waypoint():
    assert math.degrees(heading_rad(1.0, 1.0, 0.3, None)) == pytest.approx(45.0)
    assert math.degrees(heading_rad(0.0, -5.0, 0.3, (0.0, 0.0))) % 360 == pytest.approx(180.0)


@given(bearing=st.floats(0, 2 * math.pi), cx=st.floats(-0.5, 0.5), cy=st.floats(-0.5, 0.5),
       speed=st.floats(0.05, 0.5))
@settings(max_examples=200, deadline=None)
def test_heading_makes_good_the_track_when_the_current_allows(bearing, cx, cy, speed):
    ex, ey = math.sin(bearing), math.cos(bearing)
    cross = -cx * ey + cy * ex
    h = heading_rad(ex * 1000, ey * 1000, speed, (cx, cy))
    assert 0.0 <= h < 2 * math.pi
    gx, gy = speed * math.sin(h) + cx, speed * math.cos(h) + cy
    if abs(cross) < speed * 0.999:
        assert abs(gx * ey - gy * ex) < 1e-9                      # on the track line
        along = math.sqrt(speed ** 2 - cross ** 2)
        assert gx * ex + gy * ey == pytest.approx(along + cx * ex + cy * ey, abs=1e-9)
    else:
        # cannot hold the track: all speed against the cross-current
        assume(abs(cross) > speed * 1.001)
        assert (speed * math.sin(h)) * -ey + (speed * math.cos(h)) * ex == pytest.approx(
            -math.copysign(speed, cross), abs=1e-9)


def test_one_saturation_rule_and_no_jump_at_its_edge():
    # waypoint due north, a current toward the west (to the left of the line) at exactly the glider's speed: feasible,
    # and the cancelling heading is the saturated one, straight east into the current
    speed = 0.3
    _, _, cross = line_components((0.0, 0.0), (0.0, 1000.0), (-speed, 0.0))
    assert cross == speed and not saturated(cross, speed) and saturated(cross * (1 + 1e-12), speed)
    at_edge = heading_rad(0.0, 1000.0, speed, (-speed, 0.0))
    beyond = heading_rad(0.0, 1000.0, speed, (-speed * 1.0001, 0.0))
    just_inside = heading_rad(0.0, 1000.0, speed, (-speed * 0.9999, 0.0))
    assert math.degrees(at_edge) == pytest.approx(90.0, abs=1e-9)
    assert math.degrees(beyond) == pytest.approx(90.0, abs=1e-9)
    assert math.degrees(just_inside) == pytest.approx(90.0, abs=1.0)


def test_on_the_waypoint_it_heads_into_the_current_it_allows_for_else_north():
    assert math.degrees(heading_rad(0.0, 0.0, 0.3, (0.1, 0.0))) == pytest.approx(270.0)   # current east: face west
    assert math.degrees(heading_rad(ON_WAYPOINT_M / 2, 0.0, 0.3, (0.0, -0.2))) == pytest.approx(0.0)
    assert heading_rad(0.0, 0.0, 0.3, None) == 0.0
    assert heading_rad(0.0, 0.0, 0.3, (0.0, 0.0)) == 0.0
