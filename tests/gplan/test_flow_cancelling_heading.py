"""The flow-cancelling heading: Zermelo's closed form, saturation, and no-progress reports."""
import math

import pytest
from hypothesis import given, settings, strategies as st

from engine.glider.steering import line_components
from engine.gplan.heading import flow_cancelling_heading, speed_made_good_mps


def ground_velocity(heading, speed, flow):
    return speed * math.sin(heading) + flow[0], speed * math.cos(heading) + flow[1]


def test_cross_flow_heading_and_speed_made_good_match_zermelo():
    # target due north, current 0.1 m/s east, glider 0.3 m/s: aim 19.47 deg west of north
    heading, feasible, note = flow_cancelling_heading((0.0, 0.0), (0.0, 10_000.0), (0.1, 0.0), 0.3)
    assert math.degrees(heading) == pytest.approx(360.0 - math.degrees(math.asin(1 / 3)))
    assert feasible and note == ""
    gx, gy = ground_velocity(heading, 0.3, (0.1, 0.0))
    assert gx == pytest.approx(0.0, abs=1e-12)
    assert gy == pytest.approx(math.sqrt(0.3 ** 2 - 0.1 ** 2))


def test_a_following_current_faster_than_the_glider_is_fine():
    heading, feasible, note = flow_cancelling_heading((0.0, 0.0), (5000.0, 0.0), (0.8, 0.0), 0.3)
    assert math.degrees(heading) == pytest.approx(90.0) and feasible and note == ""
    assert speed_made_good_mps(*line_components((0, 0), (5000, 0), (0.8, 0.0))[1:], 0.3) == pytest.approx(1.1)


def test_cross_flow_beating_the_glider_saturates_into_the_current():
    heading, feasible, note = flow_cancelling_heading((0.0, 0.0), (0.0, 10_000.0), (0.42, 0.05), 0.3)
    assert math.degrees(heading) == pytest.approx(270.0)  # straight across the line, into the current
    assert not feasible
    assert note == "cross-flow 0.42 m/s beats the glider (0.30): heading saturated"
    heading, _, _ = flow_cancelling_heading((0.0, 0.0), (0.0, 10_000.0), (-0.42, 0.0), 0.3)
    assert math.degrees(heading) == pytest.approx(90.0)


def test_a_head_current_leaves_no_heading_that_makes_progress():
    heading, feasible, note = flow_cancelling_heading((0.0, 0.0), (0.0, 10_000.0), (0.1, -0.35), 0.3)
    assert not feasible
    assert "no heading makes progress" in note and "0.35 m/s" in note
    gx, _ = ground_velocity(heading, 0.3, (0.1, -0.35))
    assert gx == pytest.approx(0.0, abs=1e-12)  # it still holds the line while losing ground


def test_on_the_target_the_glider_faces_the_current():
    heading, feasible, _ = flow_cancelling_heading((5.0, 5.0), (5.0, 5.0), (0.1, 0.0), 0.3)
    assert math.degrees(heading) == pytest.approx(270.0) and feasible


def test_speed_must_be_positive():
    with pytest.raises(ValueError):
        flow_cancelling_heading((0, 0), (0, 1000), (0.1, 0), 0.0)


@settings(max_examples=200, deadline=None)
@given(
    bearing=st.floats(0, 360), dist=st.floats(10, 50_000), speed=st.floats(0.1, 1.0),
    fu=st.floats(-1.5, 1.5), fv=st.floats(-1.5, 1.5),
)
def test_cancelling_heading_keeps_the_ground_track_on_the_line(bearing, dist, speed, fu, fv):
    b = math.radians(bearing)
    target = (dist * math.sin(b), dist * math.cos(b))
    heading, feasible, note = flow_cancelling_heading((0.0, 0.0), target, (fu, fv), speed)
    assert 0.0 <= heading < math.tau
    los, f_along, f_cross = line_components((0.0, 0.0), target, (fu, fv))
    gx, gy = ground_velocity(heading, speed, (fu, fv))
    ex, ey = math.sin(los), math.cos(los)
    across, along = -gx * ey + gy * ex, gx * ex + gy * ey
    if abs(f_cross) <= speed:
        assert across == pytest.approx(0.0, abs=1e-9)
        # squared: near the saturation the square root turns a rounding error of 1e-16 into 1e-8
        assert along >= f_along - 1e-9
        assert (along - f_along) ** 2 == pytest.approx(speed ** 2 - f_cross ** 2, abs=1e-9)
        if abs(along) > 1e-9:  # exactly zero progress may round either way
            assert feasible == (along > 0)
        assert feasible or "no heading makes progress" in note
    else:
        # saturated: all of the glider's speed against the cross-flow, and it says so
        assert abs(across) == pytest.approx(abs(f_cross) - speed, abs=1e-9)
        assert not feasible and "heading saturated" in note
