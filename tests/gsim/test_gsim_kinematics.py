"""Yo geometry: depths, inflections and the final climb (the horizontal motion is tests/glider's)."""
from __future__ import annotations

import math

import pytest
from hypothesis import given, settings, strategies as st

from engine.gsim.kinematics import DiveProfile

PROFILE = DiveProfile(vertical_speed_mps=0.15, pitch_deg=26, angle_of_attack_deg=2.5, min_depth_m=3, max_depth_m=30)


def test_through_water_speed_is_w_over_tan_of_glide_angle():
    assert PROFILE.horizontal_speed_mps == pytest.approx(0.15 / math.tan(math.radians(28.5)))
    assert 0.25 < PROFILE.horizontal_speed_mps < 0.35


@given(st.floats(0, 20000))
@settings(max_examples=60, deadline=None)
def test_depth_stays_between_surface_and_max_depth_and_reaches_the_inflections(t):
    d = PROFILE.depth_at(t)
    assert 0 <= d <= 30 + 1e-9
    if t > PROFILE.first_descent_s:
        assert 3 - 1e-9 <= d


def test_depth_inflections_and_final_climb():
    assert PROFILE.depth_at(200.0) == pytest.approx(30.0)             # first bottom
    assert PROFILE.depth_at(200.0 + 180.0) == pytest.approx(3.0)      # first top
    climb = PROFILE.climb_start_after_yos(2)
    assert PROFILE.depth_at(climb) == pytest.approx(30.0)
    assert PROFILE.underwater_s(climb) == pytest.approx(climb + 200.0)
    assert PROFILE.depth_at(climb + 100.0, climb) == pytest.approx(15.0)
    assert PROFILE.inflections(climb + 10, climb) == 3                 # bottom, top, bottom
    # a climb ordered while diving adds the turn
    mid_dive = 200.0 + 180.0 + 90.0
    assert PROFILE.inflections(mid_dive + 1, mid_dive) == 3
