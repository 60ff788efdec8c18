"""The prediction: the glider's own dead-reckoned steering, then RK4 through the flow, against closed forms."""
import math
from datetime import datetime, timezone

import numpy as np
import pytest

from engine.flow import M2_PERIOD_S, Bounded, FlowStatus, Jet, RankineVortex, Sum, Tide, Uniform
from engine.geo import LocalFrame
from engine.gplan.predict import FlowProbe, mean_heading_deg, rk4_path, rk4_path_stepwise, steer

REEF = (31.4, -80.9)
T0 = datetime(2023, 3, 1, tzinfo=timezone.utc).timestamp()
FRAME = LocalFrame(*REEF)


def constant_heading(deg, speed, n):
    return np.full(n, speed * math.sin(math.radians(deg))), np.full(n, speed * math.cos(math.radians(deg)))


def test_uniform_flow_moves_the_glider_by_water_plus_current_exactly():
    probe = FlowProbe(Uniform(0.1, -0.05), FRAME)
    wx, wy = constant_heading(30.0, 0.3, 240)
    path = rk4_path(probe, 100.0, -50.0, T0, 60.0, wx, wy)
    t = 240 * 60.0
    assert path.end[0] == pytest.approx(100.0 + (0.15 + 0.1) * t, rel=1e-12)
    assert path.end[1] == pytest.approx(-50.0 + (0.3 * math.cos(math.radians(30)) - 0.05) * t, rel=1e-12)
    assert path.mean_flow() == pytest.approx((0.1, -0.05))
    assert path.worst_status == FlowStatus.OK and path.not_ok_fraction == 0.0


def test_surface_drift_in_a_uniform_tide_matches_its_integral():
    tide = Tide(major_mps=0.3, minor_mps=0.1, major_axis_deg=300.0, phase_deg=25.0, epoch_s=T0)
    probe = FlowProbe(tide, FRAME)
    n, h = 300, 50.0  # 4 h 10 min
    path = rk4_path(probe, 0.0, 0.0, T0 + 3600.0, h, np.zeros(n), np.zeros(n))
    w = 2 * math.pi / M2_PERIOD_S
    th0, th1 = (w * (t - T0) - math.radians(25.0) for t in (T0 + 3600.0, T0 + 3600.0 + n * h))
    along = 0.3 * (math.sin(th1) - math.sin(th0)) / w
    across = 0.1 * -(math.cos(th1) - math.cos(th0)) / w
    e, nn = math.sin(math.radians(300.0)), math.cos(math.radians(300.0))
    expected = (along * e - across * nn, along * nn + across * e)
    moved = math.hypot(*expected)
    assert moved > 1000.0  # a real excursion, not a rounding error
    assert math.hypot(path.end[0] - expected[0], path.end[1] - expected[1]) < 1e-6 * moved


def test_drift_in_a_solid_body_vortex_turns_on_a_circle():
    center_frame = LocalFrame(31.3, -80.5)
    vortex = RankineVortex(center=(31.3, -80.5), core_radius_m=20_000.0, max_speed_mps=0.5)
    probe = FlowProbe(vortex, center_frame)
    n, h = 600, 60.0  # 10 h: omega * t = 0.9 rad
    path = rk4_path(probe, 8000.0, 0.0, T0, h, np.zeros(n), np.zeros(n))
    angle = 0.5 / 20_000.0 * n * h
    expected = (8000.0 * math.cos(angle), 8000.0 * math.sin(angle))  # counter-clockwise
    assert math.hypot(path.end[0] - expected[0], path.end[1] - expected[1]) < 0.01 * 8000.0
    assert math.hypot(*path.end) == pytest.approx(8000.0, rel=1e-3)


@pytest.mark.parametrize("field", [
    Sum((Tide(0.25, -0.05, 300.0, 0.0, M2_PERIOD_S, T0, REEF, (-0.008, 0.005), (0.2, -0.1)),
         Jet(REEF, 30.0, 0.1, 40_000.0))),
    RankineVortex(center=(31.42, -80.88), core_radius_m=1500.0, max_speed_mps=0.6),  # strong shear
])
def test_sweeps_give_the_same_path_as_stepping_one_rk4_step_at_a_time(field):
    probe = FlowProbe(field, FRAME)
    rng = np.random.default_rng(1)
    headings = np.radians(100.0 + np.cumsum(rng.normal(0, 2.0, 240)))
    wx, wy = 0.3 * np.sin(headings), 0.3 * np.cos(headings)
    fast = rk4_path(probe, 0.0, 0.0, T0, 60.0, wx, wy)
    slow = rk4_path_stepwise(probe, 0.0, 0.0, T0, 60.0, wx, wy)
    assert np.max(np.hypot(fast.x - slow.x, fast.y - slow.y)) < 0.01
    assert fast.mean_flow() == pytest.approx(slow.mean_flow(), abs=1e-6)


def test_the_flow_counts_as_zero_where_the_field_has_none_and_says_so():
    boxed = Bounded(Uniform(0.5, 0.0), lat_min=31.0, lat_max=31.405, lon_min=-81.5, lon_max=-80.0)
    probe = FlowProbe(boxed, FRAME)
    # flying north out of the box: the box edge is about 555 m north of the origin
    path = rk4_path(probe, 0.0, 0.0, T0, 60.0, np.zeros(100), np.full(100, 0.3))
    assert path.worst_status == FlowStatus.OUTSIDE
    assert 0.6 < path.not_ok_fraction < 0.75  # 4150 of 6000 s beyond the edge
    inside_s = 555.0 / 0.3
    assert path.end[0] == pytest.approx(0.5 * inside_s, rel=0.05)  # pushed east only while inside
    assert path.end[1] == pytest.approx(0.3 * 6000.0)


def test_the_glider_steers_a_straight_dead_reckoned_line_to_its_waypoint():
    s = steer((0.0, 0.0), [(3000.0, 4000.0)], 0, 240, 60.0, 0.3, 100.0, None)
    assert np.allclose(np.degrees(s.headings_rad), math.degrees(math.atan2(3, 4)))
    assert s.achieved == () and s.final_index == 0


def test_the_glider_achieves_waypoints_in_turn_by_dead_reckoning():
    wpts = [(0.0, 1000.0), (1000.0, 1000.0)]
    s = steer((0.0, 0.0), wpts, 0, 120, 60.0, 0.3, 100.0, None)
    # 900 m of dead reckoning at 0.3 m/s: 3000 s = 50 steps to be within 100 m of the first
    assert s.achieved[:2] == (0, 1)
    assert int(np.argmax(s.indices == 1)) == 50
    assert np.allclose(np.degrees(s.headings_rad[51:60]), 90.0, atol=6.0)


def test_with_current_correction_the_glider_aims_off_by_its_estimate():
    s = steer((0.0, 0.0), [(0.0, 20_000.0)], 0, 60, 60.0, 0.3, 100.0, (0.1, 0.0), correction=True)
    assert np.allclose(np.degrees(s.headings_rad), 360.0 - math.degrees(math.asin(1 / 3)))


def test_without_correction_its_estimate_still_moves_its_dead_reckoning():
    # it thinks it drifts east at 0.1 m/s, so it keeps turning back toward the waypoint
    s = steer((0.0, 0.0), [(0.0, 20_000.0)], 0, 240, 60.0, 0.3, 100.0, (0.1, 0.0), correction=False)
    headings = np.degrees(s.headings_rad)
    assert headings[0] == 0.0
    assert np.all(np.diff(np.unwrap(s.headings_rad)) < 0)  # turning west, step after step
    dr_x = 0.1 * 60.0 * 239 + 0.3 * 60.0 * np.sum(np.sin(s.headings_rad[:-1]))
    dr_y = 0.3 * 60.0 * np.sum(np.cos(s.headings_rad[:-1]))
    assert headings[-1] == pytest.approx(math.degrees(math.atan2(-dr_x, 20_000.0 - dr_y)) % 360.0)


def test_mean_heading_wraps_through_north():
    north = mean_heading_deg(np.radians([358.0, 2.0]))
    assert min(north, 360.0 - north) < 1e-9
    assert mean_heading_deg(np.radians([80.0, 100.0])) == pytest.approx(90.0)
