"""The real 3-D model files (../shared/data/ocean3d) averaged over a band, against computations that share no
code with the reader: quadrature of np.interp through the stored levels, and the models' own ubar/vbar."""
from __future__ import annotations

import netCDF4
import numpy as np
import pytest
from scipy.integrate import quad

from engine.flow.base import FlowStatus
from engine.flow.ocean_model import read_ocean_model
from engine.flow.spec import flow_from_spec

CMEMS = "ocean3d/cmt_dataset_french_coast.nc"
FVCOM = "ocean3d/gridded_tri_grid_example-FVCOM.nc"
NORDIC = "ocean3d/opendrift_Nordic_subset.nc"
ARCTIC = "ocean3d/opendrift_Arctic20_1to5Feb_2016.nc"


def mean_by_quadrature(depths, values, top, bottom):
    """The profile (np.interp through the valid levels, constant beyond them) averaged top..bottom by quad."""
    ok = np.isfinite(values)
    z, f = np.asarray(depths, float)[ok], np.asarray(values, float)[ok]
    order = np.argsort(z)
    z, f = z[order], f[order]
    inner = [p for p in z if top < p < bottom]
    value, _ = quad(lambda x: np.interp(x, z, f), top, bottom, points=inner or None, limit=200, epsabs=1e-13)
    return value / (bottom - top)


def masked_to_nan(a):
    return np.ma.filled(np.ma.asarray(a).astype(float), np.nan)


@pytest.mark.parametrize("band", [(0.0, 30.0), (5.0, 200.0), (12.0, 12.0)])
def test_cmems_at_its_grid_points_and_records_is_the_mean_of_its_levels(shared_data, band):
    path = shared_data / CMEMS
    field = read_ocean_model([path], depth_m=band)
    with netCDF4.Dataset(path) as ds:
        depth = ds["depth"][:].astype(float)
        lon, lat = ds["longitude"][:].astype(float), ds["latitude"][:].astype(float)
        times = netCDF4.num2date(ds["time"][:], ds["time"].units, only_use_cftime_datetimes=False)
        k = 4
        u, v = masked_to_nan(ds["uo"][k]), masked_to_nan(ds["vo"][k])
    t = times[k].replace(tzinfo=__import__("datetime").timezone.utc).timestamp()
    wet = np.isfinite(u[0])
    rows, cols = np.nonzero(wet)
    assert rows.size > 500                                  # the clip is 95.6 % masked; the rest is read
    pick = np.random.default_rng(1).choice(rows.size, 40, replace=False)
    s = field.velocity(lat[rows[pick]], lon[cols[pick]], t)
    assert np.all(s.status == FlowStatus.OK)
    for i, p in enumerate(pick):
        r, c = rows[p], cols[p]
        top, bottom = band
        want_u = (np.interp(top, depth[np.isfinite(u[:, r, c])], u[np.isfinite(u[:, r, c]), r, c]) if top == bottom
                  else mean_by_quadrature(depth, u[:, r, c], top, bottom))
        want_v = (np.interp(top, depth[np.isfinite(v[:, r, c])], v[np.isfinite(v[:, r, c]), r, c]) if top == bottom
                  else mean_by_quadrature(depth, v[:, r, c], top, bottom))
        assert abs(s.u[i] - want_u) < 1e-9 and abs(s.v[i] - want_v) < 1e-9
    # land and the clipped-away sea: no value, never a zero
    dry_r, dry_c = np.nonzero(~wet)
    assert np.all(field.velocity(lat[dry_r[:300]], lon[dry_c[:300]], t).status == FlowStatus.NO_DATA)


def test_fvcom_at_its_element_centres_and_records_is_the_mean_over_its_sigma_layers(shared_data):
    path = shared_data / FVCOM
    field = read_ocean_model([path], depth_m=(0.0, 1000.0))
    with netCDF4.Dataset(path) as ds:
        nv = ds["nv"][:].T - 1
        siglay, h = ds["siglay"][:].astype(float), ds["h"][:].astype(float)
        k = 6
        zeta = ds["zeta"][k].astype(float)
        u, v = ds["u"][k].astype(float), ds["v"][k].astype(float)
        lonc, latc = ds["lonc"][:].astype(float) - 360.0, ds["latc"][:].astype(float)
    t = field.forecast.valid_from_s + k * 3600.0            # hourly from 2024-05-23 00:00 (its Times strings)
    assert field.forecast.valid_from_s == 1716422400.0
    s = field.velocity(latc, lonc, t)
    assert np.all(s.status == FlowStatus.OK)
    for e in range(0, nv.shape[0], 37):
        total = h[nv[e]] + zeta[nv[e]]
        depths = (-siglay[:, nv[e]] * total).mean(axis=1)
        water = total.mean()
        assert abs(s.u[e] - mean_by_quadrature(depths, u[:, e], 0.0, water)) < 1e-9
        assert abs(s.v[e] - mean_by_quadrature(depths, v[:, e], 0.0, water)) < 1e-9
    # a shallower band: the top 2 m only, where the element is deeper than that
    top2 = read_ocean_model([path], depth_m=(0.0, 2.0)).velocity(latc, lonc, t)
    deep = h[nv].mean(axis=1) > 5
    assert np.abs(top2.u[deep] - s.u[deep]).max() > 1e-3   # a different band is a different current


def roms_ubar_at_rho(ds, k):
    """The file's own depth means, onto rho points (the two faces either side) and turned by angle."""
    ub, vb = ds["ubar"][k].astype(float), ds["vbar"][k].astype(float)
    angle = ds["angle"][:].astype(float)
    mr, mu, mv = ds["mask_rho"][:] > 0.5, ds["mask_u"][:] > 0.5, ds["mask_v"][:] > 0.5
    ur = np.full(mr.shape, np.nan)
    vr = np.full(mr.shape, np.nan)
    ur[:, 1:] = 0.5 * (ub[:, :-1] + ub[:, 1:])
    vr[1:, :] = 0.5 * (vb[:-1, :] + vb[1:, :])
    wet = mr.copy()
    wet[:, 1:] &= mu[:, :-1] & mu[:, 1:]
    wet[1:, :] &= mv[:-1, :] & mv[1:, :]
    wet[:, 0] = wet[0, :] = False
    return ur * np.cos(angle) - vr * np.sin(angle), ur * np.sin(angle) + vr * np.cos(angle), wet, mr


def test_nordic_roms_whole_column_agrees_with_its_own_ubar_vbar(shared_data):
    path = shared_data / NORDIC
    field = read_ocean_model([path], depth_m=(0.0, 11000.0))
    with netCDF4.Dataset(path) as ds:
        ds.set_auto_mask(False)          # its int16 _FillValue 1e37 cannot be used; land is in the masks
        lon, lat = ds["lon_rho"][:].astype(float), ds["lat_rho"][:].astype(float)
        for k in range(3):
            east, north, wet, mask_rho = roms_ubar_at_rho(ds, k)
            t = float(ds["ocean_time"][k])
            s = field.velocity(lat[wet], lon[wet], t)
            assert np.all(s.status == FlowStatus.OK) and wet.sum() > 300
            assert np.abs(s.u - east[wet]).max() < 0.02 and np.abs(s.v - north[wet]).max() < 0.02
            assert np.all(field.velocity(lat[~mask_rho], lon[~mask_rho], t).status == FlowStatus.NO_DATA)


def test_the_arctic_z_level_roms_whole_column_speed_agrees_with_its_ubar_vbar(shared_data):
    """Within 0.03 m/s but where a fifth or more of the column lies below its deepest z-level (left empty
    by the interpolation to z), where the profile held constant there cannot know the deep flow."""
    path = shared_data / ARCTIC
    field = read_ocean_model([path], depth_m=(0.0, 11000.0))
    with netCDF4.Dataset(path) as ds:
        lon, lat, h = ds["longitude"][:], ds["latitude"][:], ds["h"][:].astype(float)
        depth = ds["depth"][:].astype(float)
        u = ds["u"][0]
        deepest = np.where(np.ma.getmaskarray(u), -np.inf, depth[:, None, None]).max(axis=0)
        for k in range(5):
            want = masked_to_nan(np.hypot(ds["ubar"][k], ds["vbar"][k]))
            s = field.velocity(lat.ravel(), lon.ravel(), float(ds["time"][k]))
            got = np.hypot(s.u, s.v).reshape(lon.shape)
            both = np.isfinite(want) & np.isfinite(got)
            assert both.sum() > 4000
            off = both & (np.abs(got - want) > 0.03)
            assert off.sum() <= 0.005 * both.sum()
            assert np.all((h[off] - deepest[off]) / h[off] > 0.2)


def test_every_real_ocean_file_is_read_through_the_configuration(shared_data):
    for name in (CMEMS, FVCOM, NORDIC, ARCTIC):
        field = flow_from_spec({"type": "ocean_model", "files": [str(shared_data / name)], "depth_m": [0, 30]})
        assert field.band_m == (0.0, 30.0)
        assert "mean over 0-30 m" in field.forecast.source


def test_a_region_crops_the_nordic_grid_and_keeps_its_values(shared_data):
    path = shared_data / NORDIC
    whole = read_ocean_model([path], depth_m=(0.0, 50.0))
    part = flow_from_spec({"type": "ocean_model", "files": [str(path)], "depth_m": [0, 50],
                           "region": {"lat_min": 67.2, "lat_max": 67.5, "lon_min": 13.5, "lon_max": 14.5}})
    assert part.node_count < whole.node_count
    lat, lon = np.random.default_rng(2).uniform(67.25, 67.45, 50), np.random.default_rng(3).uniform(13.6, 14.4, 50)
    t = whole.forecast.valid_from_s + 3600.0
    a, b = whole.velocity(lat, lon, t), part.velocity(lat, lon, t)
    np.testing.assert_array_equal(a.status, b.status)
    np.testing.assert_allclose(a.u, b.u, atol=1e-12, equal_nan=True)


def test_each_real_file_is_told_apart_by_what_it_holds(shared_data):
    """3-D models are ocean models; HF-radar totals (one surface level of z) stay 2-D grids; ADCIRC meshes."""
    from engine.flow.ncfile_forecast import file_kind

    for name in (CMEMS, FVCOM, NORDIC, ARCTIC):
        assert file_kind(shared_data / name) == "ocean_model", name
    for name in ("hfradar/maracoos_totals/hfr_rtv_midatl_6km_oi_maracoos_2022_02_21_1200.nc",
                 "hfradar/maracoos_totals/RU_MARA_20190101T000000Z-20190101T230000Z_aggregated.nc"):
        assert file_kind(shared_data / name) == "grid", name
    assert file_kind(shared_data / "adcirc/guanabara_bay_remo/ADCIRC_BG_20190910_1t.nc") == "adcirc"
