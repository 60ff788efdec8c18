"""Analytic flow fields give the velocities their formulas promise, vectorised, with honest statuses."""
from datetime import datetime, timezone

import numpy as np
import pytest

from engine.flow.tide import M2_PERIOD_S, Tide
from engine.flow.analytic import Bounded, DoubleGyre, Jet, RankineVortex, Sum, Uniform
from engine.flow.base import FlowStatus
from engine.geo import LocalFrame, destination

REEF = (31.4, -80.9)
T0 = datetime(2023, 3, 1, tzinfo=timezone.utc).timestamp()


def speed(sample):
    return np.hypot(sample.u, sample.v)


def toward_deg(sample):
    return np.degrees(np.arctan2(sample.u, sample.v)) % 360.0


def at(bearing, range_m, center=REEF):
    return destination(center[0], center[1], bearing, range_m)


# --- uniform -------------------------------------------------------------------------------

def test_uniform_is_the_same_everywhere_and_always():
    s = Uniform(0.1, -0.2).velocity([30.0, 31.0, -40.0], [-80.0, 10.0, 170.0], [0.0, T0, 1e10])
    assert np.allclose(s.u, 0.1) and np.allclose(s.v, -0.2) and s.ok.all()


def test_uniform_toward_a_bearing():
    s = Uniform.toward(0.3, 30.0).velocity(*REEF, T0)
    assert float(speed(s)) == pytest.approx(0.3)
    assert float(toward_deg(s)) == pytest.approx(30.0)


# --- tide ----------------------------------------------------------------------------------

def one_period(tide, n=2001, where=REEF):
    t = tide.epoch_s + np.linspace(0.0, M2_PERIOD_S, n)
    return t, tide.velocity(where[0], where[1], t)


def test_tide_repeats_every_m2_period_exactly_and_reverses_at_half_period():
    tide = Tide(major_mps=0.25, minor_mps=0.08, major_axis_deg=300.0, phase_deg=40.0, epoch_s=T0)
    t = T0 + np.linspace(0.0, 3 * 86400.0, 97)
    now, later = tide.velocity(*REEF, t), tide.velocity(*REEF, t + 12.42 * 3600.0)
    half = tide.velocity(*REEF, t + 6.21 * 3600.0)
    assert np.allclose(later.u, now.u, atol=1e-9) and np.allclose(later.v, now.v, atol=1e-9)
    assert np.allclose(half.u, -now.u, atol=1e-9) and np.allclose(half.v, -now.v, atol=1e-9)
    twelve_hours = tide.velocity(*REEF, t + 12 * 3600.0)
    assert np.abs(twelve_hours.u - now.u).max() > 0.01  # 12 h is not the M2 period


def test_tide_ellipse_axes_and_orientation():
    tide = Tide(major_mps=0.3, minor_mps=0.1, major_axis_deg=30.0, epoch_s=T0)
    t, s = one_period(tide)
    assert speed(s).max() == pytest.approx(0.3, abs=1e-6)
    assert speed(s).min() == pytest.approx(0.1, abs=1e-6)
    peak = np.argmax(speed(s))
    assert toward_deg(s)[peak] in (pytest.approx(30.0, abs=0.2), pytest.approx(210.0, abs=0.2))
    # at phase 0 (the epoch) the current flows toward the major-axis bearing at full strength
    assert float(speed(s)[0]) == pytest.approx(0.3) and float(toward_deg(s)[0]) == pytest.approx(30.0)


@pytest.mark.parametrize("minor, sense", [(0.1, +1), (-0.1, -1), (0.3, +1)])
def test_tide_rotation_sense_follows_the_sign_of_the_minor_axis(minor, sense):
    tide = Tide(major_mps=0.3, minor_mps=minor, major_axis_deg=120.0, epoch_s=T0)
    _, s = one_period(tide, n=400)
    # z-component of v(t) x v(t+dt): positive when the vector turns counter-clockwise
    cross = s.u[:-1] * s.v[1:] - s.v[:-1] * s.u[1:]
    assert np.all(np.sign(cross) == sense)


def test_rotary_tide_has_constant_speed():
    _, s = one_period(Tide(major_mps=0.2, minor_mps=-0.2, epoch_s=T0))
    assert np.allclose(speed(s), 0.2)


def test_tide_phase_lag_delays_the_peak():
    tide = Tide(major_mps=0.2, major_axis_deg=0.0, phase_deg=90.0, epoch_s=T0)
    quarter = tide.velocity(*REEF, T0 + M2_PERIOD_S / 4)
    assert float(quarter.v) == pytest.approx(0.2) and float(quarter.u) == pytest.approx(0.0, abs=1e-12)
    assert float(tide.velocity(*REEF, T0).v) == pytest.approx(0.0, abs=1e-12)


def test_tide_amplitude_and_phase_change_across_the_region():
    tide = Tide(
        major_mps=0.2, major_axis_deg=0.0, epoch_s=T0, reference=REEF,
        amplitude_gradient_per_km=(0.01, 0.0), phase_gradient_deg_per_km=(0.0, 3.0),
    )
    east_lat, east_lon = LocalFrame(*REEF).to_latlon(10_000.0, 0.0)
    _, s_east = one_period(tide, where=(east_lat, east_lon))
    assert speed(s_east).max() == pytest.approx(0.22, abs=1e-6)  # 10 km east: 1.1 x
    far_lat, far_lon = LocalFrame(*REEF).to_latlon(-200_000.0, 0.0)
    assert np.all(speed(tide.velocity(far_lat, far_lon, T0 + np.arange(10) * 3000.0)) == 0.0)  # never negative
    north_lat, north_lon = LocalFrame(*REEF).to_latlon(0.0, 10_000.0)
    t, s_north = one_period(tide, where=(north_lat, north_lon))
    delay_s = t[np.argmax(s_north.v)] - T0  # 30 degrees of lag
    assert delay_s == pytest.approx(M2_PERIOD_S * 30.0 / 360.0, abs=M2_PERIOD_S / 2000)


def test_tide_accepts_datetimes():
    tide = Tide(major_mps=0.2, epoch_s=T0)
    when = datetime(2023, 3, 1, 3, tzinfo=timezone.utc)
    assert float(tide.velocity(*REEF, when).v) == pytest.approx(float(tide.velocity(*REEF, T0 + 3 * 3600.0).v))


def test_tide_refuses_impossible_ellipses():
    with pytest.raises(ValueError):
        Tide(major_mps=0.1, minor_mps=0.2)
    with pytest.raises(ValueError):
        Tide(major_mps=0.1, amplitude_gradient_per_km=(0.01, 0.0))  # gradient from where?


# --- jet -----------------------------------------------------------------------------------

@pytest.mark.parametrize("profile, at_width", [("sech2", 1 / np.cosh(1.0) ** 2), ("gaussian", np.exp(-1.0))])
def test_jet_peak_on_axis_and_falloff_at_one_width(profile, at_width):
    jet = Jet(center=REEF, toward_deg=30.0, peak_mps=0.75, width_m=5000.0, profile=profile)
    on_axis = jet.velocity(*at(30.0, 20_000.0), T0)    # 20 km downstream, still on the axis
    assert float(speed(on_axis)) == pytest.approx(0.75, rel=1e-4)
    assert float(toward_deg(on_axis)) == pytest.approx(30.0, abs=0.01)
    for side in (120.0, 300.0):
        s = jet.velocity(*at(side, 5000.0), T0)
        assert float(speed(s)) == pytest.approx(0.75 * at_width, rel=2e-3)
        assert float(toward_deg(s)) == pytest.approx(30.0, abs=0.01)
    assert float(speed(jet.velocity(*at(120.0, 50_000.0), T0))) < 1e-6


# --- Rankine vortex ------------------------------------------------------------------------

def test_rankine_vortex_solid_body_inside_one_over_r_outside():
    vortex = RankineVortex(center=REEF, core_radius_m=2000.0, max_speed_mps=0.5)
    radii = np.array([0.0, 500.0, 1000.0, 2000.0, 4000.0, 8000.0])
    lat, lon = at(0.0, radii)
    got = speed(vortex.velocity(lat, lon, T0))
    assert np.allclose(got, [0.0, 0.125, 0.25, 0.5, 0.25, 0.125], rtol=2e-3, atol=1e-12)
    ring_lat, ring_lon = at(np.linspace(0, 360, 37), 1900.0 + np.zeros(37))
    everywhere = speed(vortex.velocity(np.r_[lat, ring_lat], np.r_[lon, ring_lon], T0))
    assert everywhere.max() == pytest.approx(0.5, rel=2e-3)


@pytest.mark.parametrize("clockwise, north_side_flows", [(False, 270.0), (True, 90.0)])
def test_rankine_vortex_rotation_sense(clockwise, north_side_flows):
    vortex = RankineVortex(center=REEF, core_radius_m=2000.0, max_speed_mps=0.5, clockwise=clockwise)
    s = vortex.velocity(*at(0.0, 3000.0), T0)
    assert float(toward_deg(s)) == pytest.approx(north_side_flows, abs=0.1)


# --- double gyre ---------------------------------------------------------------------------

BOX = dict(lat_min=31.0, lat_max=31.5, lon_min=-81.0, lon_max=-80.0)


def test_double_gyre_has_no_flow_through_its_walls():
    gyre = DoubleGyre(**BOX, speed_mps=0.2, epsilon=0.25, epoch_s=T0)
    t = T0 + np.linspace(0, M2_PERIOD_S, 13)[:, None]
    lons = np.linspace(-81.0, -80.0, 21)[None, :]
    lats = np.linspace(31.0, 31.5, 21)[None, :]
    assert np.allclose(gyre.velocity(31.0, lons, t).v, 0.0, atol=1e-12)
    assert np.allclose(gyre.velocity(31.5, lons, t).v, 0.0, atol=1e-12)
    assert np.allclose(gyre.velocity(lats, -81.0, t).u, 0.0, atol=1e-12)
    assert np.allclose(gyre.velocity(lats, -80.0, t).u, 0.0, atol=1e-12)
    assert np.abs(gyre.velocity(lats, -80.5, t).u).max() > 0.1  # but inside it does flow


def test_double_gyre_classic_values_and_period():
    still = DoubleGyre(**BOX, speed_mps=0.2, epsilon=0.0)
    # x = 0.5 of 2 is a quarter of the box east; the south wall flows west, the north wall east
    assert float(still.velocity(31.0, -80.75, T0).u) == pytest.approx(-0.2)
    assert float(still.velocity(31.5, -80.75, T0).u) == pytest.approx(0.2)
    assert float(speed(still.velocity(31.25, -80.75, T0))) == pytest.approx(0.0, abs=1e-12)  # gyre centre
    wobbly = DoubleGyre(**BOX, speed_mps=0.2, epsilon=0.25, period_s=36000.0, epoch_s=T0)
    a, b = wobbly.velocity(31.2, -80.4, T0 + 1000.0), wobbly.velocity(31.2, -80.4, T0 + 37000.0)
    assert float(a.u) == pytest.approx(float(b.u)) and float(a.v) == pytest.approx(float(b.v))


def test_double_gyre_is_divergence_free_in_metres():
    gyre = DoubleGyre(**BOX, speed_mps=0.2, epsilon=0.25, epoch_s=T0)
    frame = LocalFrame(31.25, -80.5)
    x, y = np.meshgrid(np.linspace(-30e3, 30e3, 7), np.linspace(-20e3, 20e3, 5))
    h, t = 10.0, T0 + 5000.0
    du = gyre.velocity(*frame.to_latlon(x + h, y), t).u - gyre.velocity(*frame.to_latlon(x - h, y), t).u
    dv = gyre.velocity(*frame.to_latlon(x, y + h), t).v - gyre.velocity(*frame.to_latlon(x, y - h), t).v
    divergence = (du + dv) / (2 * h)
    assert np.abs(divergence).max() < 1e-9  # s^-1; the velocity gradients are ~1e-5


def test_double_gyre_is_outside_beyond_its_box():
    s = DoubleGyre(**BOX, speed_mps=0.2).velocity([31.25, 31.6, 31.25], [-80.5, -80.5, -79.9], T0)
    assert list(s.status) == [FlowStatus.OK, FlowStatus.OUTSIDE, FlowStatus.OUTSIDE]
    assert np.isnan(s.u[1:]).all() and np.isnan(s.v[1:]).all() and np.isfinite(s.u[0])


# --- sum and bounded -----------------------------------------------------------------------

def test_sum_adds_velocities():
    tide = Tide(major_mps=0.2, minor_mps=0.05, major_axis_deg=300.0, epoch_s=T0)
    vortex = RankineVortex(center=REEF, core_radius_m=2000.0, max_speed_mps=0.5)
    lat, lon = at(np.array([0.0, 90.0, 200.0]), np.array([500.0, 3000.0, 9000.0]))
    t = T0 + np.array([0.0, 7000.0, 20000.0])
    total = Sum((Uniform(0.1, 0.05), tide, vortex)).velocity(lat, lon, t)
    parts = [f.velocity(lat, lon, t) for f in (Uniform(0.1, 0.05), tide, vortex)]
    assert np.allclose(total.u, sum(p.u for p in parts)) and np.allclose(total.v, sum(p.v for p in parts))
    assert total.ok.all()


def test_sum_takes_the_worst_status_and_bounded_marks_outside():
    inner = Bounded(Uniform(0.1, 0.0), lat_min=31.0, lat_max=31.5, lon_min=-81.0, lon_max=-80.0)
    gyre = DoubleGyre(lat_min=30.0, lat_max=31.2, lon_min=-82.0, lon_max=-79.0, speed_mps=0.1)
    lat = np.array([31.1, 31.3, 30.5, 31.0, 31.5])
    lon = np.array([-80.5, -80.5, -80.5, -81.0, -80.0])
    b = inner.velocity(lat, lon, T0)
    assert list(b.status) == [FlowStatus.OK, FlowStatus.OK, FlowStatus.OUTSIDE, FlowStatus.OK, FlowStatus.OK]
    assert np.isnan(b.u[2]) and b.u[0] == 0.1
    s = Sum([inner, gyre]).velocity(lat, lon, T0)
    assert list(s.status) == [FlowStatus.OK, FlowStatus.OUTSIDE, FlowStatus.OUTSIDE, FlowStatus.OK, FlowStatus.OUTSIDE]
    assert np.isnan(s.u[~s.ok]).all() and np.isnan(s.v[~s.ok]).all() and np.isfinite(s.u[s.ok]).all()


def test_sum_status_prefers_no_data_over_outside():
    class Dry:
        def velocity(self, lat, lon, t):
            shape = np.broadcast(np.asarray(lat), np.asarray(lon), np.asarray(t)).shape
            from engine.flow.base import FlowSample
            return FlowSample(np.full(shape, np.nan), np.full(shape, np.nan),
                              np.full(shape, FlowStatus.NO_DATA, dtype=np.int8))
    boxed = Bounded(Uniform(0.1, 0.0), lat_min=31.0, lat_max=31.5, lon_min=-81.0, lon_max=-80.0)
    s = Sum((boxed, Dry())).velocity([31.2, 32.0], [-80.5, -80.5], T0)
    assert list(s.status) == [FlowStatus.NO_DATA, FlowStatus.NO_DATA]


# --- vectorisation -------------------------------------------------------------------------

FIELDS = {
    "uniform": Uniform(0.1, -0.05),
    "tide": Tide(major_mps=0.25, minor_mps=-0.07, major_axis_deg=300.0, phase_deg=15.0, epoch_s=T0,
                 reference=REEF, amplitude_gradient_per_km=(-0.008, 0.005), phase_gradient_deg_per_km=(0.2, -0.1)),
    "jet": Jet(center=REEF, toward_deg=30.0, peak_mps=0.6, width_m=8000.0),
    "rankine": RankineVortex(center=REEF, core_radius_m=5000.0, max_speed_mps=0.4, clockwise=True),
    "gyre": DoubleGyre(**BOX, speed_mps=0.2, epoch_s=T0),
    "sum+bounded": Sum((Uniform(0.05, 0.02), Bounded(Jet(REEF, 120.0, 0.3, 4000.0, "gaussian"), **BOX))),
}


@pytest.mark.parametrize("name", FIELDS)
def test_arrays_give_the_same_answers_as_one_point_at_a_time(name):
    field = FIELDS[name]
    rng = np.random.default_rng(7)
    lat = rng.uniform(30.9, 31.6, 40)
    lon = rng.uniform(-81.1, -79.9, 40)
    t = T0 + rng.uniform(0, 2 * 86400.0, 40)
    whole = field.velocity(lat, lon, t)
    assert whole.u.shape == whole.v.shape == whole.status.shape == (40,)
    for i in range(40):
        one = field.velocity(lat[i], lon[i], t[i])
        assert np.shape(one.u) == ()
        assert int(one.status) == int(whole.status[i])
        np.testing.assert_allclose([one.u, one.v], [whole.u[i], whole.v[i]], rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("name", FIELDS)
def test_arguments_broadcast(name):
    s = FIELDS[name].velocity(np.linspace(31.1, 31.4, 3)[:, None], np.linspace(-80.9, -80.1, 4)[None, :], T0)
    assert s.u.shape == s.v.shape == s.status.shape == (3, 4)
    assert s.status.dtype == np.int8
