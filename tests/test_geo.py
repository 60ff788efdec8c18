"""Distances, bearings and the local metre frame: known values, round trips, and the antimeridian."""
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from engine.geo import EARTH_RADIUS_M, LocalFrame, bearing_deg, destination, distance_m, wrap_lon_deg

ONE_DEGREE_M = math.pi * EARTH_RADIUS_M / 180.0  # 111.195 km


def test_known_distances_and_bearings():
    assert float(distance_m(31.0, -80.9, 32.0, -80.9)) == pytest.approx(ONE_DEGREE_M)
    assert float(distance_m(0.0, 10.0, 0.0, 11.0)) == pytest.approx(ONE_DEGREE_M)
    assert float(bearing_deg(31.4, -80.9, 31.5, -80.9)) == pytest.approx(0.0)
    assert float(bearing_deg(31.4, -80.9, 31.4, -80.8)) == pytest.approx(90.0, abs=0.05)  # east
    assert float(bearing_deg(31.4, -80.9, 31.3, -80.9)) == pytest.approx(180.0)
    assert float(bearing_deg(31.4, -80.9, 31.4, -81.0)) == pytest.approx(270.0, abs=0.05)  # west


@settings(max_examples=100, deadline=None)
@given(lat=st.floats(-70, 70), lon=st.floats(-180, 180), bearing=st.floats(0, 360), range_m=st.floats(1, 100_000))
def test_destination_is_where_distance_and_bearing_say(lat, lon, bearing, range_m):
    lat2, lon2 = destination(lat, lon, bearing, range_m)
    assert -180.0 <= lon2 <= 180.0
    assert float(distance_m(lat, lon, lat2, lon2)) == pytest.approx(range_m, rel=1e-6)
    diff = (float(bearing_deg(lat, lon, lat2, lon2)) - bearing + 180.0) % 360.0 - 180.0
    assert abs(diff) < 1e-4


@settings(max_examples=100, deadline=None)
@given(lat0=st.floats(-70, 70), lon0=st.floats(-180, 180),
       x=st.floats(-50_000, 50_000), y=st.floats(-50_000, 50_000))
def test_the_local_frame_round_trips_and_measures_metres(lat0, lon0, x, y):
    frame = LocalFrame(lat0, lon0)
    lat, lon = frame.to_latlon(x, y)
    assert -180.0 <= lon <= 180.0
    bx, by = frame.to_xy(lat, lon)
    assert (float(bx), float(by)) == pytest.approx((x, y), abs=1e-6)
    # metres in the frame are metres on the Earth (to well under 0.5 % at these ranges)
    assert float(distance_m(lat0, lon0, lat, lon)) == pytest.approx(math.hypot(x, y), rel=5e-3, abs=1e-3)


def test_across_the_antimeridian_the_frame_takes_the_short_way():
    frame = LocalFrame(-17.0, 179.95)
    x, y = frame.to_xy(-17.0, -179.95)          # 0.1 degree east, across 180
    assert float(x) == pytest.approx(float(distance_m(-17.0, 179.95, -17.0, -179.95)), rel=1e-6)
    assert x > 0 and float(y) == 0.0
    lat, lon = frame.to_latlon(20_000.0, 0.0)   # 20 km east is in the western hemisphere
    assert float(lon) == pytest.approx(float(destination(-17.0, 179.95, 90.0, 20_000.0)[1]), abs=1e-3)
    assert float(lon) < -179.0


def test_wrap_lon_leaves_ordinary_longitudes_exactly_alone():
    lons = np.array([-180.0, -80.9, 0.0, 1e-9, 179.99, 180.0])
    assert np.array_equal(wrap_lon_deg(lons), lons)
    assert wrap_lon_deg(180.5) == pytest.approx(-179.5) and wrap_lon_deg(-190.0) == pytest.approx(170.0)


# ---------------------------------------------------------------------------- the one point-to-segment distance

from engine.geo import distance_to_edges, distance_to_polyline, point_segment_distance, point_to_edges  # noqa: E402

coord = st.floats(-5e4, 5e4, allow_nan=False)


@given(coord, coord, coord, coord, coord, coord)
def test_a_point_is_no_farther_from_a_segment_than_from_its_ends(px, py, ax, ay, bx, by):
    d = point_segment_distance(px, py, ax, ay, bx, by)
    assert isinstance(d, float)
    assert d <= math.hypot(px - ax, py - ay) + 1e-6 and d <= math.hypot(px - bx, py - by) + 1e-6
    # the same answer for an array of points, as the alert conditions and the simulator ask it
    many = point_segment_distance(np.array([px, px]), np.array([py, py]), ax, ay, bx, by)
    assert np.allclose(many, d, atol=1e-6)


@given(coord, coord, coord, coord, st.floats(0, 1))
def test_a_point_on_the_segment_is_on_it(ax, ay, bx, by, u):
    assert point_segment_distance(ax + u * (bx - ax), ay + u * (by - ay), ax, ay, bx, by) < 1e-6 * (
        1 + abs(ax) + abs(ay) + abs(bx) + abs(by))


@given(coord, coord, st.lists(st.tuples(coord, coord), min_size=3, max_size=8))
def test_one_point_is_as_far_from_a_polygons_edges_as_any_array_of_points_says(px, py, vertices):
    """The planner's rule checks ask one waypoint at a time (`point_to_edges`, on the float path), the track
    checks whole tracks (`distance_to_edges`, numpy): the same distance, to the rounding of a square root."""
    poly = np.array(vertices)
    one = point_to_edges(px, py, poly)
    assert isinstance(one, float)
    assert one == pytest.approx(float(distance_to_edges(np.array([px, px]), np.array([py, py]), poly)[0]),
                                rel=1e-12, abs=1e-9)


def test_a_line_of_three_targets_measures_every_leg():
    line = [(0.0, 0.0), (1000.0, 0.0), (1000.0, 1000.0)]   # A-B east, B-C north
    on_bc = distance_to_polyline([1000.0], [500.0], line, closed=False)
    assert on_bc[0] == pytest.approx(0.0)                 # on B-C, though 500 m from A-B
    assert distance_to_polyline([500.0], [600.0], line, closed=False)[0] == pytest.approx(500.0)
    # looped (line control goes back from C to A): the point on C-A is on the line too
    assert distance_to_polyline([500.0], [500.0], line, closed=True)[0] == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize("north_km", [-40.0, -5.0, 0.0, 30.0])
def test_the_frames_east_scale_turns_a_metre_really_travelled_east_into_frame_metres(north_km):
    frame = LocalFrame(32.0, -65.0)
    y = north_km * 1000.0
    lat, lon0 = frame.to_latlon(0.0, y)
    lat1, lon1 = frame.to_latlon(1000.0, y)          # 1 km east in the frame, on the parallel at y
    true_m = distance_m(float(lat), float(lon0), float(lat1), float(lon1))
    assert 1000.0 / true_m == pytest.approx(float(frame.east_scale(y)), rel=1e-6)
    if north_km < 0:
        assert frame.east_scale(y) < 1.0              # south of the origin a frame metre east is longer
