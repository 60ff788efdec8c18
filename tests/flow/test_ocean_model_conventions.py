"""Each model's conventions, in small files written here: the band mean comes out where the metadata says."""
from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
import yaml

from engine.errors import ConfigError
from engine.flow.base import FlowStatus
from engine.flow.forecast import ForecastError
from engine.flow.ncfile_forecast import read_forecast
from engine.flow.ocean_model import read_ocean_model
from engine.flow.spec import flow_from_spec
from tests.flow.ocean_files import T0, linear_ocean, roms_depths, vstretching4, write_roms, write_zlevel
from tests.flow.test_ocean_model_files import mean_by_quadrature

# points between grid points and a time between records
LON = np.array([9.63, 9.91, 10.27, 10.44])
LAT = np.array([59.61, 59.95, 60.12, 60.38])
T = T0 + 4.5 * 3600.0


def expected(top, bottom, east=True):
    return linear_ocean(0.5 * (top + bottom), LON, LAT, T, east=east)


@pytest.mark.parametrize("name, kwargs", [
    ("hycom: water_u/water_v, 0-360 longitudes, latitudes north to south, int16 packed",
     dict(u_name="water_u", v_name="water_v", lon_360=True, lat_decreasing=True, packed=True)),
    ("cmems: uo/vo", dict(u_name="uo", v_name="vo")),
    ("rtofs: u/v with no standard_name on Depth, 2-D Longitude/Latitude in 0-360",
     dict(u_name="u", v_name="v", standard=None, z_name="Depth", z_attrs={"units": "meters", "standard_name": "depth"},
          curvilinear=True, lon_360=True)),
    ("mom6: uo/vo as sea_water_x/y_velocity on z_l (a lat-lon grid: x is east)",
     dict(u_name="uo", v_name="vo", standard=("sea_water_x_velocity", "sea_water_y_velocity"), z_name="z_l",
          z_attrs={"units": "meter", "positive": "down", "axis": "Z"})),
    ("a height axis, positive up, in centimetres per second",
     dict(z_name="z", z_attrs={"units": "m", "positive": "up", "axis": "Z"}, units="cm/s")),
])
def test_z_level_conventions_give_the_band_mean(tmp_path, name, kwargs):
    cm = kwargs.get("units") == "cm/s"
    value = (lambda *a, **k: 100.0 * linear_ocean(*a, **k)) if cm else linear_ocean
    path = write_zlevel(tmp_path / "model.nc", value=value, **kwargs)
    for top, bottom in ((0.0, 30.0), (10.0, 95.0), (20.0, 20.0)):
        field = read_ocean_model([path], depth_m=(top, bottom))
        s = field.velocity(LAT, LON, T)
        assert np.all(s.status == FlowStatus.OK), name
        tol = 2e-5 if kwargs.get("packed") else 1e-9
        np.testing.assert_allclose(s.u, expected(top, bottom), atol=tol, err_msg=name)
        np.testing.assert_allclose(s.v, expected(top, bottom, east=False), atol=tol, err_msg=name)


def test_below_the_deepest_valid_level_the_profile_is_held_and_the_water_depth_cuts_nothing_it_lacks(tmp_path):
    path = write_zlevel(tmp_path / "m.nc", bottom_fill=30.0)     # column (0, 0): levels below 30 m masked
    field = read_ocean_model([path], depth_m=(0.0, 100.0))
    lon, lat = 9.5, 59.5
    s = field.velocity(lat, lon, T0)
    # the profile 0..20 m linear, held at the 20 m value below: mean = (20 * mid(0..20) + 80 * f(20)) / 100
    f = lambda d: linear_ocean(d, lon, lat, T0)     # noqa: E731
    assert abs(float(s.u) - (20 * f(10.0) + 80 * f(20.0)) / 100) < 1e-9


@pytest.mark.parametrize("store_angle, tol", [(True, 1e-12), (False, 2e-3)])
def test_grid_relative_currents_are_turned_east_north(tmp_path, store_angle, tol):
    """0.2 m/s along a grid turned 30 degrees: the file's angle, or (met.no z-level ROMS) the grid's own."""
    a = np.radians(30.0)
    path = write_zlevel(tmp_path / "r.nc", standard=("x_sea_water_velocity", "y_sea_water_velocity"),
                        u_name="u", v_name="v", curvilinear=True, grid_relative_angle=a, store_angle=store_angle)
    field = read_ocean_model([path], depth_m=(0.0, 50.0))
    s = field.velocity(field.node_lat, field.node_lon, T0)
    assert np.all(s.status == FlowStatus.OK)
    np.testing.assert_allclose(s.u, 0.2 * np.cos(a), atol=tol)
    np.testing.assert_allclose(s.v, 0.2 * np.sin(a), atol=tol)


def test_roms_s_levels_on_a_rotated_c_grid(tmp_path):
    a = 0.5
    field = read_ocean_model([write_roms(tmp_path / "roms.nc", angle=a)], depth_m=(0.0, 30.0))
    s = field.velocity(field.node_lat, field.node_lon, T0)
    ny, nx = 7, 9
    status = s.status.reshape(ny, nx)
    assert status[0, 0] == FlowStatus.NO_DATA                  # mask_rho 0: land
    inner = (slice(1, ny - 1), slice(1, nx - 1))              # rho points with a face either side
    np.testing.assert_allclose(s.u.reshape(ny, nx)[inner], 0.3 * np.cos(a), atol=1e-12)
    np.testing.assert_allclose(s.v.reshape(ny, nx)[inner], 0.3 * np.sin(a) * 1.0, atol=1e-12)


def test_roms_depths_from_the_stretching_when_cs_r_is_absent(tmp_path):
    """A profile varying with depth: the whole-column mean at each u face (quadrature over the test's own
    Vtransform 2 depths) averaged onto rho; the file without Cs_r gives the same (computed from Vstretching 4)."""
    profile = lambda d: 0.4 - 0.003 * d + 0.2 * np.sin(d / 7.0)   # noqa: E731
    with_cs = read_ocean_model([write_roms(tmp_path / "a.nc", angle=0.0, profile=profile)], depth_m=(0.0, 1e4))
    without = read_ocean_model([write_roms(tmp_path / "b.nc", angle=0.0, profile=profile, with_cs=False)],
                               depth_m=(0.0, 1e4))
    ny, nx, n = 7, 9, 8
    h = np.linspace(30, 120, nx)
    s = (np.arange(n) - n + 0.5) / n
    cs = vstretching4(s, 5.0, 0.4)
    face = []
    for i in range(nx - 1):
        hu = 0.5 * (h[i] + h[i + 1])
        d = roms_depths(s, cs, 20.0, hu, 0.3)
        face.append(mean_by_quadrature(d, profile(d), 0.0, hu + 0.3))
    want = 0.5 * (np.array(face[:-1]) + np.array(face[1:]))        # rho columns 1..nx-2
    got_a = with_cs.velocity(with_cs.node_lat, with_cs.node_lon, T0).u.reshape(ny, nx)
    got_b = without.velocity(without.node_lat, without.node_lon, T0).u.reshape(ny, nx)
    np.testing.assert_allclose(got_a[3, 1:nx - 1], want, atol=1e-9)
    np.testing.assert_allclose(got_b, got_a, atol=1e-12, equal_nan=True)


def test_forecast_cycles_join_and_the_newest_issued_wins(tmp_path):
    old = write_zlevel(tmp_path / "old.nc", hours=(0, 3, 6, 9), issued="2023-11-14T22:13:20Z")
    new = write_zlevel(tmp_path / "new.nc", hours=(3, 6, 9, 12), issued="2023-11-15T01:13:20Z",
                       value=lambda *a, **k: linear_ocean(*a, **k) + 0.5)
    field = read_ocean_model([old, new], depth_m=(0.0, 30.0))
    assert field.forecast.valid_until_s == T0 + 12 * 3600
    first = field.velocity(LAT, LON, T0).u                    # only the old cycle has hour 0
    between = field.velocity(LAT, LON, T0 + 1.5 * 3600).u      # old hour 0 blended with the new hour 3
    late = field.velocity(LAT, LON, T0 + 7.5 * 3600).u         # both have it: the new one
    np.testing.assert_allclose(first, linear_ocean(15.0, LON, LAT, T0), atol=1e-9)
    np.testing.assert_allclose(between, linear_ocean(15.0, LON, LAT, T0 + 1.5 * 3600) + 0.25, atol=1e-9)
    np.testing.assert_allclose(late, linear_ocean(15.0, LON, LAT, T0 + 7.5 * 3600) + 0.5, atol=1e-9)


@pytest.mark.parametrize("kwargs, words", [
    (dict(z_attrs={"units": "m", "axis": "Z"}), "cannot tell which way the vertical axis depth points"),
    (dict(z_attrs={"units": "fathoms", "positive": "down"}), "not a length"),
    (dict(units="furlongs/fortnight"), "not a speed GENIoS knows"),
])
def test_what_is_not_understood_is_refused_in_one_line(tmp_path, kwargs, words):
    path = write_zlevel(tmp_path / "bad.nc", **kwargs)
    with pytest.raises(ForecastError) as exc:
        read_forecast([path])
    assert words in str(exc.value) and "\n" not in str(exc.value) and str(path) in str(exc.value)
    run = subprocess.run([sys.executable, "-m", "engine.cli", "flow", "sample", "--model", str(path),
                          "--at", "10,60,2023-11-15T00:00:00Z"], capture_output=True, text=True)
    assert run.returncode != 0 and words in run.stderr and "Traceback" not in run.stderr


def test_flow_sample_averages_over_the_band_given_and_prints_the_profile(tmp_path):
    path = write_zlevel(tmp_path / "m.nc")
    run = subprocess.run([sys.executable, "-m", "engine.cli", "flow", "sample", "--model", str(path), "--at",
                          "9.91,59.95,2023-11-14T22:13:20Z", "--depth", "10,50", "--profile", "--json"],
                         capture_output=True, text=True, check=True)
    import json

    sample = json.loads(run.stdout)["samples"][0]
    assert sample["depth_m"] == [10.0, 50.0]
    assert abs(sample["u"] - linear_ocean(30.0, 9.91, 59.95, T0)) < 1e-9
    p = sample["profile"]
    assert p["depth_m"] == [0.0, 10.0, 20.0, 50.0, 100.0] and (p["lat"], p["lon"]) == (60.0, 9.9)
    assert abs(p["u"][3] - linear_ocean(50.0, 9.9, 60.0, T0)) < 1e-6


def test_the_band_defaults_to_the_glider_s_dive_depths(tmp_path):
    from engine.config import GliderSettings
    from engine.schema import check

    path = write_zlevel(tmp_path / "m.nc")
    glider = {"name": "unit_1", "dockserver": {"path": str(tmp_path)},
              "mission": {"type": "virtual_mooring", "target": [60.0, 10.0]},
              "glider": {"dive_depths_m": [5, 25]},
              "flow": {"type": "gliadcirc", "model": {"type": "ocean_model", "files": [str(path)]}}}
    settings = check(GliderSettings, glider, where="gliders[0]")
    assert settings.flow.model.build().band_m == (5.0, 25.0)
    glider["flow"]["model"]["depth_m"] = [0, 100]
    assert check(GliderSettings, glider, where="gliders[0]").flow.model.build().band_m == (0.0, 100.0)
    # no glider: the 0-1000 m default, said in the forecast's name
    assert flow_from_spec({"type": "ocean_model", "files": [str(path)]}).band_m == (0.0, 1000.0)
    with pytest.raises(ConfigError) as exc:
        flow_from_spec({"type": "ocean_model", "files": [str(path)], "depth_m": [50, 10]})
    assert "depth_m" in str(exc.value) and "top <= bottom" in str(exc.value)


def test_a_2d_grid_type_on_a_3d_file_points_to_ocean_model(tmp_path):
    path = write_zlevel(tmp_path / "m.nc", u_name="uo", v_name="vo")
    with pytest.raises(ConfigError) as exc:
        flow_from_spec({"type": "grid", "files": [str(path)]})
    assert "ocean_model" in str(exc.value)
    assert yaml  # the YAML loader is what pilots write these in


def test_a_simulated_glider_s_true_ocean_is_averaged_over_its_own_yos(tmp_path):
    from engine.settings.simulation import SimGliderSettings
    from engine.schema import check

    path = write_zlevel(tmp_path / "m.nc")
    glider = {"name": "sim_1", "start": [60.0, 10.0], "dive": {"min_depth_m": 3, "max_depth_m": 80},
              "surfacing": {"every_min": 240}, "goto": {"waypoints": [[60.1, 10.1]]},
              "flow": {"type": "ocean_model", "files": [str(path)]}}
    settings = check(SimGliderSettings, glider, where="simulation.gliders[0]")
    assert settings.flow.build().band_m == (0.0, 80.0)
