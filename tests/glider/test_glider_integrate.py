"""The true motion: RK4 through the flow, by sweeps and stepwise, against closed forms and each other."""
from __future__ import annotations

import math
from datetime import datetime, timezone

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from engine.flow.tide import M2_PERIOD_S, Tide
from engine.flow.analytic import Bounded, Jet, RankineVortex, Sum, Uniform
from engine.flow.base import FlowStatus
from engine.flow.spec import flow_from_spec
from engine.geo import LocalFrame
from engine.glider.flow_frame import FlowInFrame
from engine.glider.integrate import rk4_path, rk4_path_stepwise, rk4_paths, step_times

REEF = (31.4, -80.9)
T0 = datetime(2023, 3, 1, tzinfo=timezone.utc).timestamp()
FRAME = LocalFrame(*REEF)


def constant_heading(deg, speed, n):
    return np.full(n, speed * math.sin(math.radians(deg))), np.full(n, speed * math.cos(math.radians(deg)))


def grid(n, h=60.0, t0=T0):
    return t0 + h * np.arange(n + 1)


def test_uniform_flow_moves_the_glider_by_water_plus_current_exactly():
    flow = FlowInFrame(Uniform(0.1, -0.05), FRAME)
    wx, wy = constant_heading(30.0, 0.3, 240)
    path = rk4_path(flow, 100.0, -50.0, grid(240), wx, wy)
    t = 240 * 60.0
    assert path.end[0] == pytest.approx(100.0 + (0.15 + 0.1) * t, rel=1e-12)
    assert path.end[1] == pytest.approx(-50.0 + (0.3 * math.cos(math.radians(30)) - 0.05) * t, rel=1e-12)
    assert path.mean_flow() == pytest.approx((0.1, -0.05))
    assert path.worst_status == FlowStatus.OK and path.not_ok_fraction == 0.0


def test_uneven_steps_are_exact_in_uniform_flow_too():
    flow = FlowInFrame(Uniform(0.1, -0.2), LocalFrame(31.4, -80.87))
    times = step_times(T0, T0 + 3 * 3600.0 + 17.0, [T0 + 1000.5, T0 + 1001.0])
    n = len(times) - 1
    path = rk4_path(flow, 0.0, 0.0, times, np.full(n, 0.25), np.zeros(n))
    assert path.x[-1] == pytest.approx((0.25 + 0.1) * (3 * 3600 + 17), rel=1e-12)
    assert path.y[-1] == pytest.approx(-0.2 * (3 * 3600 + 17), rel=1e-12)


def test_surface_drift_in_a_uniform_tide_matches_its_integral():
    tide = Tide(major_mps=0.3, minor_mps=0.1, major_axis_deg=300.0, phase_deg=25.0, epoch_s=T0)
    n, h = 300, 50.0  # 4 h 10 min
    path = rk4_path(FlowInFrame(tide, FRAME), 0.0, 0.0, grid(n, h, T0 + 3600.0), np.zeros(n), np.zeros(n))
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
    vortex = RankineVortex(center=(31.3, -80.5), core_radius_m=20_000.0, max_speed_mps=0.5)
    n = 600  # 10 h: omega * t = 0.9 rad
    path = rk4_path(FlowInFrame(vortex, LocalFrame(31.3, -80.5)), 8000.0, 0.0, grid(n), np.zeros(n), np.zeros(n))
    angle = 0.5 / 20_000.0 * n * 60.0
    expected = (8000.0 * math.cos(angle), 8000.0 * math.sin(angle))  # counter-clockwise
    assert math.hypot(path.end[0] - expected[0], path.end[1] - expected[1]) < 0.01 * 8000.0
    assert math.hypot(*path.end) == pytest.approx(8000.0, rel=1e-3)


def _fields():
    grays = flow_from_spec({"type": "sum", "fields": [
        {"type": "tide", "major_mps": 0.25, "minor_mps": -0.05, "major_axis_deg": 300, "epoch": 0,
         "reference": [31.4, -80.87], "amplitude_gradient_per_km": [-0.008, 0.005],
         "phase_gradient_deg_per_km": [0.2, -0.1]},
        {"type": "jet", "center": [31.3, -80.7], "toward_deg": 30, "peak_mps": 0.3, "width_m": 8000}]})
    eddy = Sum((RankineVortex(center=(31.42, -80.85), core_radius_m=3000.0, max_speed_mps=0.4), Uniform(0.05, 0.02)))
    tide_jet = Sum((Tide(0.25, -0.05, 300.0, 0.0, M2_PERIOD_S, T0, REEF, (-0.008, 0.005), (0.2, -0.1)),
                    Jet(REEF, 30.0, 0.1, 40_000.0)))
    shear = RankineVortex(center=(31.42, -80.88), core_radius_m=1500.0, max_speed_mps=0.6)
    return {"grays": grays, "eddy": eddy, "tide_jet": tide_jet, "shear": shear}


@pytest.mark.parametrize("name", ["grays", "eddy", "tide_jet", "shear"])
@given(heading=st.floats(0, 2 * math.pi), speed=st.floats(0, 0.4), hours=st.floats(0.1, 6))
@settings(max_examples=10, deadline=None)
def test_sweeps_give_the_stepwise_rk4_path(name, heading, speed, hours):
    flow = FlowInFrame(_fields()[name], LocalFrame(31.40, -80.87))
    times = step_times(T0, T0 + hours * 3600.0)
    n = len(times) - 1
    turn = np.linspace(0, 1.5, n)            # a turning glider
    wx, wy = speed * np.sin(heading + turn), speed * np.cos(heading + turn)
    fast = rk4_path(flow, 100.0, -50.0, times, wx, wy)
    slow = rk4_path_stepwise(flow, 100.0, -50.0, times, wx, wy)
    assert np.max(np.hypot(fast.x - slow.x, fast.y - slow.y)) < 1e-3
    assert fast.mean_flow() == pytest.approx(slow.mean_flow(), abs=1e-6)


@pytest.mark.parametrize("name", ["grays", "eddy", "mesh"])
def test_paths_swept_together_are_each_the_path_swept_alone_bit_for_bit(name):
    # the planner's candidate dives share each sweep's flow call; each must still be its own path
    if name == "mesh":
        from engine.config import load_config
        from tests_paths import CONFIG_DIR
        field = load_config(CONFIG_DIR / "sim-grays-reef-mooring.yaml").gliders[0].flow   # GliADCIRC on ADCIRC
        t0 = datetime(2023, 3, 10, 6, tzinfo=timezone.utc).timestamp()
    else:
        field, t0 = _fields()[name], T0
    flow = FlowInFrame(field, LocalFrame(31.40, -80.87))
    paths = []
    for k, (hours, heading) in enumerate([(4.0, 0.3), (4.0, 2.0), (1.5, 4.0), (4.2, 5.5), (0.0, 0.0)]):
        times = step_times(t0, t0 + hours * 3600.0)
        n = len(times) - 1
        turn = np.linspace(0, 1.0, n)
        paths.append((300.0 * k, -200.0 * k, times, 0.28 * np.sin(heading + turn), 0.28 * np.cos(heading + turn)))
    together = rk4_paths(flow, paths)
    for p, got in zip(paths, together):
        alone = rk4_path(flow, *p)
        assert np.array_equal(got.x, alone.x) and np.array_equal(got.y, alone.y) and np.array_equal(got.t, alone.t)
        assert (got.water_x, got.water_y, got.worst_status, got.not_ok_steps) == \
            (alone.water_x, alone.water_y, alone.worst_status, alone.not_ok_steps)
    assert together[-1].steps == 0 and together[0].end != together[1].end
    # one that will not converge in three sweeps is stepped, the others still swept
    tight = FlowInFrame(RankineVortex(center=(31.40, -80.87), core_radius_m=50.0, max_speed_mps=1.5),
                        LocalFrame(31.40, -80.87))
    stepped = rk4_paths(tight, [(60.0, 0.0, *p[2:]) for p in paths[:2]], max_sweeps=3)
    slow = rk4_path_stepwise(tight, 60.0, 0.0, *paths[0][2:])
    assert np.array_equal(stepped[0].x, slow.x) and np.array_equal(stepped[0].y, slow.y)


def _rhumb_lon_deg(lat0_deg, lat1_deg, east_over_north):
    """Longitude gained sailing from lat0 to lat1 with ground velocity east/north in a fixed ratio: on the
    sphere dlon/dlat = ratio x sec(lat), so the gain is ratio x (gd^-1(lat1) - gd^-1(lat0)), in degrees."""
    def inverse_gudermannian(deg):
        return math.log(math.tan(math.pi / 4 + math.radians(deg) / 2))
    return math.degrees(east_over_north * (inverse_gudermannian(lat1_deg) - inverse_gudermannian(lat0_deg)))


@pytest.mark.parametrize("stepwise", [False, True])
def test_on_the_sphere_a_glider_carried_far_north_gains_the_longitude_of_its_rhumb_line(stepwise):
    # 48 h at 0.3 m/s east through water in a 0.5 m/s current north, from 60 N: 86 km north, where a metre
    # east is 2.4 % more longitude than on the start's parallel (gsim's true ocean flies this way)
    frame = LocalFrame(60.0, 5.0)
    flow = FlowInFrame(Uniform(0.0, 0.5), frame)
    times = step_times(T0, T0 + 48 * 3600.0)
    n = len(times) - 1
    wx, wy = np.full(n, 0.3), np.zeros(n)
    integrate = rk4_path_stepwise if stepwise else rk4_path
    lat, lon = frame.to_latlon(*integrate(flow, 0.0, 0.0, times, wx, wy, sphere=True).end)
    assert lat == pytest.approx(60.0 + 0.5 * 48 * 3600 / frame.m_per_deg_lat, abs=1e-9)
    expected = 5.0 + _rhumb_lon_deg(60.0, float(lat), 0.3 / 0.5)
    assert abs(lon - expected) * frame.m_per_deg_lon < 1.0            # within a metre after 52 km east
    # the flat frame puts it on the start parallel's metres: a kilometre short of where the sphere does
    _, flat_lon = frame.to_latlon(*integrate(flow, 0.0, 0.0, times, wx, wy).end)
    assert (expected - flat_lon) * frame.m_per_deg_lon > 500.0


def test_strong_shear_falls_back_to_stepping_and_still_matches():
    tight = FlowInFrame(RankineVortex(center=(31.40, -80.87), core_radius_m=50.0, max_speed_mps=1.5),
                        LocalFrame(31.40, -80.87))
    times = step_times(T0, T0 + 6 * 3600.0)
    n = len(times) - 1
    fast = rk4_path(tight, 60.0, 0.0, times, np.zeros(n), np.zeros(n), max_sweeps=3)
    slow = rk4_path_stepwise(tight, 60.0, 0.0, times, np.zeros(n), np.zeros(n))
    assert np.array_equal(fast.x, slow.x) and np.array_equal(fast.y, slow.y)


def test_rk4_is_fourth_order_in_a_vortex():
    flow = FlowInFrame(RankineVortex(center=(31.40, -80.87), core_radius_m=100.0, max_speed_mps=0.5),
                       LocalFrame(31.40, -80.87))

    # outside the core the flow is 1/r: compare one step with many small ones
    def error(dt):
        one = rk4_path_stepwise(flow, 1000.0, 0.0, [T0, T0 + dt], [0.0], [0.0])
        fine = rk4_path_stepwise(flow, 1000.0, 0.0, T0 + np.linspace(0.0, dt, 201), np.zeros(200), np.zeros(200))
        return math.hypot(one.end[0] - fine.end[0], one.end[1] - fine.end[1])

    assert 20 < error(600.0) / error(300.0) < 40    # halving the step cuts the error ~16-32 fold


def test_the_flow_counts_as_zero_where_the_field_has_none_and_says_so():
    boxed = Bounded(Uniform(0.5, 0.0), lat_min=31.0, lat_max=31.405, lon_min=-81.5, lon_max=-80.0)
    # flying north out of the box: the box edge is about 555 m north of the origin
    path = rk4_path(FlowInFrame(boxed, FRAME), 0.0, 0.0, grid(100), np.zeros(100), np.full(100, 0.3))
    assert path.worst_status == FlowStatus.OUTSIDE
    assert 0.6 < path.not_ok_fraction < 0.75  # 4150 of 6000 s beyond the edge
    assert path.not_ok_steps == round(path.not_ok_fraction * 100)
    inside_s = 555.0 / 0.3
    assert path.end[0] == pytest.approx(0.5 * inside_s, rel=0.05)  # pushed east only while inside
    assert path.end[1] == pytest.approx(0.3 * 6000.0)


def test_a_source_giving_nan_as_ok_is_no_data_and_no_flow_is_still_water():
    from engine.flow.base import FlowSample

    class NanInside:
        def velocity(self, lat, lon, t):
            shape = np.broadcast(np.asarray(lat), np.asarray(lon), np.asarray(t)).shape
            return FlowSample(np.full(shape, np.nan), np.full(shape, np.nan), np.zeros(shape, dtype=np.int8))

    u, v, status = FlowInFrame(NanInside(), FRAME).sample(np.zeros(3), np.zeros(3), T0)
    assert np.all(u == 0) and np.all(v == 0) and np.all(status == FlowStatus.NO_DATA)
    u, v, status = FlowInFrame(None, FRAME).sample(np.zeros(2), 0.0, T0)
    assert u.shape == (2,) and np.all(u == 0) and np.all(status == FlowStatus.OK)


def test_step_times_keep_marks_and_never_step_more_than_60_s():
    times = step_times(0.0, 1000.0, [30.0, 30.0, 95.5, 2000.0])
    assert times[0] == 0.0 and times[-1] == 1000.0
    assert {30.0, 95.5} <= set(times)
    assert max(np.diff(times)) <= 60.0 + 1e-9 and min(np.diff(times)) > 0
