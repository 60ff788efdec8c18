"""Yo geometry and the horizontal integrator against closed forms and plain RK4."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from engine.flow.analytic import RankineVortex, Sum, Uniform
from engine.flow.spec import flow_from_spec
from engine.gsim.kinematics import (
    DiveProfile, FlowInFrame, integrate_path, integrate_path_stepwise, rk4_step, step_times,
)

T0 = 1678406400.0  # 2023-03-10T00:00:00Z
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


def _flows():
    grays = flow_from_spec({"type": "sum", "fields": [
        {"type": "tide", "major_mps": 0.25, "minor_mps": -0.05, "major_axis_deg": 300, "epoch": 0,
         "reference": [31.4, -80.87], "amplitude_gradient_per_km": [-0.008, 0.005],
         "phase_gradient_deg_per_km": [0.2, -0.1]},
        {"type": "jet", "center": [31.3, -80.7], "toward_deg": 30, "peak_mps": 0.3, "width_m": 8000}]})
    eddy = Sum((RankineVortex(center=(31.42, -80.85), core_radius_m=3000.0, max_speed_mps=0.4), Uniform(0.05, 0.02)))
    return {"grays": grays, "eddy": eddy}


@pytest.mark.parametrize("name", ["grays", "eddy"])
@given(heading=st.floats(0, 2 * math.pi), speed=st.floats(0, 0.4), hours=st.floats(0.1, 6))
@settings(max_examples=15, deadline=None)
def test_vectorised_sweeps_give_the_stepwise_rk4_path(name, heading, speed, hours):
    flow = FlowInFrame(_flows()[name], 31.40, -80.87)
    times = step_times(T0, T0 + hours * 3600.0)
    n = len(times) - 1
    turn = np.linspace(0, 1.5, n)            # a turning glider
    vx, vy = speed * np.sin(heading + turn), speed * np.cos(heading + turn)
    X, Y = integrate_path(flow, 100.0, -50.0, times, vx, vy)
    Xs, Ys = integrate_path_stepwise(flow, 100.0, -50.0, times, vx, vy)
    assert np.max(np.hypot(X - Xs, Y - Ys)) < 1e-3


def test_strong_shear_falls_back_to_stepping_and_still_matches():
    tight = FlowInFrame(RankineVortex(center=(31.40, -80.87), core_radius_m=50.0, max_speed_mps=1.5), 31.40, -80.87)
    times = step_times(T0, T0 + 6 * 3600.0)
    n = len(times) - 1
    X, Y = integrate_path(tight, 60.0, 0.0, times, np.zeros(n), np.zeros(n), max_sweeps=3)
    Xs, Ys = integrate_path_stepwise(tight, 60.0, 0.0, times, np.zeros(n), np.zeros(n))
    assert np.array_equal(X, Xs) and np.array_equal(Y, Ys)


def test_uniform_flow_displacement_is_exact():
    flow = FlowInFrame(Uniform(0.1, -0.2), 31.4, -80.87)
    times = step_times(T0, T0 + 3 * 3600.0 + 17.0)
    n = len(times) - 1
    X, Y = integrate_path(flow, 0.0, 0.0, times, np.full(n, 0.25), np.zeros(n))
    assert X[-1] == pytest.approx((0.25 + 0.1) * (3 * 3600 + 17), rel=1e-12)
    assert Y[-1] == pytest.approx(-0.2 * (3 * 3600 + 17), rel=1e-12)


def test_rk4_step_is_fourth_order_in_a_vortex():
    flow = FlowInFrame(RankineVortex(center=(31.40, -80.87), core_radius_m=100.0, max_speed_mps=0.5), 31.40, -80.87)
    # outside the core the flow is 1/r: compare one step with many small ones
    def error(dt):
        x, y = rk4_step(flow, 1000.0, 0.0, T0, dt, 0.0, 0.0)
        xr, yr = 1000.0, 0.0
        for _ in range(200):
            xr, yr = rk4_step(flow, xr, yr, T0, dt / 200, 0.0, 0.0)
        return math.hypot(x - xr, y - yr)
    ratio = error(600.0) / error(300.0)
    assert 20 < ratio < 40    # halving the step cuts the error ~16-32 fold


def test_step_times_keep_marks_and_never_step_more_than_60_s():
    times = step_times(0.0, 1000.0, [30.0, 30.0, 95.5, 2000.0])
    assert times[0] == 0.0 and times[-1] == 1000.0
    assert {30.0, 95.5} <= set(times)
    assert max(np.diff(times)) <= 60.0 + 1e-9 and min(np.diff(times)) > 0
