"""HF-radar totals (MARACOOS) sample to their stored values, in m/s whatever unit the file uses."""
from __future__ import annotations

import netCDF4
import numpy as np

from engine.flow.base import FlowStatus
from engine.flow.grid import read_grid
from engine.flow.spec import flow_from_spec

TOTALS_2022 = "hfradar/maracoos_totals/hfr_rtv_midatl_6km_oi_maracoos_2022_02_21_1200.nc"
HOURLY_2019 = "hfradar/maracoos_totals/RU_MARA_20190101T000000Z-20190101T230000Z_aggregated.nc"


def raw(path):
    """u, v in m/s, their mask, lon, lat and the raw hours, straight from the file."""
    with netCDF4.Dataset(path) as ds:
        ds.set_auto_maskandscale(False)
        u, v = ds["u"][:, 0].astype(float), ds["v"][:, 0].astype(float)
        scale = float(getattr(ds["u"], "scale_factor", 1.0))
        to_mps = 0.01 if ds["u"].units == "cm/s" else 1.0
        masked = u == ds["u"]._FillValue
        return (u * scale * to_mps, v * scale * to_mps, masked, ds["lon"][:].astype(float),
                ds["lat"][:].astype(float))


def test_the_2022_totals_in_m_per_s_sample_to_their_cells(shared_data):
    path = shared_data / TOTALS_2022
    field = read_grid([path])
    u, v, masked, lon, lat = raw(path)
    t = 1645444800.0    # 2022-02-21 12:00 Z
    assert field.forecast.valid_from_s == field.forecast.valid_until_s == t
    rows, cols = np.nonzero(~masked[0])
    assert 0.10 < rows.size / masked[0].size < 0.2          # about 85 % masked
    s = field.velocity(lat[rows], lon[cols], t)
    assert np.all(s.status == FlowStatus.OK)
    np.testing.assert_allclose(s.u, u[0, rows, cols], atol=1e-12)
    np.testing.assert_allclose(s.v, v[0, rows, cols], atol=1e-12)
    assert np.abs(s.u).max() < 1.5                          # metres, not centimetres, per second
    mr, mc = np.nonzero(masked[0])
    assert np.all(field.velocity(lat[mr[:200]], lon[mc[:200]], t).status == FlowStatus.NO_DATA)
    assert field.velocity(30.0, -70.0, t).status == FlowStatus.OUTSIDE


def test_the_2019_hourly_totals_in_cm_per_s_blend_in_space_and_time(shared_data):
    path = shared_data / HOURLY_2019
    field = read_grid([path])
    u, v, masked, lon, lat = raw(path)
    start = 1546300800.0   # 2019-01-01 00:00 Z: its time _FillValue is 0, the first hour: still read
    assert (field.forecast.valid_from_s, field.forecast.valid_until_s) == (start, start + 23 * 3600)
    # cells whose four corners hold data at hours 5 and 6
    good = ~masked[5] & ~masked[6]
    quad = good[:-1, :-1] & good[1:, :-1] & good[:-1, 1:] & good[1:, 1:]
    r, c = np.nonzero(quad)
    r, c = r[:300], c[:300]
    fx, fy = 0.3, 0.6
    plon, plat = lon[c] + fx * (lon[c + 1] - lon[c]), lat[r] + fy * (lat[r + 1] - lat[r])

    def bilinear(a):
        return ((1 - fx) * (1 - fy) * a[r, c] + fx * (1 - fy) * a[r, c + 1] + (1 - fx) * fy * a[r + 1, c]
                + fx * fy * a[r + 1, c + 1])
    t = start + 5.25 * 3600
    s = field.velocity(plat, plon, t)
    assert np.all(s.status == FlowStatus.OK)
    np.testing.assert_allclose(s.u, 0.75 * bilinear(u[5]) + 0.25 * bilinear(u[6]), atol=1e-9)
    np.testing.assert_allclose(s.v, 0.75 * bilinear(v[5]) + 0.25 * bilinear(v[6]), atol=1e-9)
    # the first hour, at its grid points
    rows, cols = np.nonzero(~masked[0])
    s = field.velocity(lat[rows], lon[cols], start)
    np.testing.assert_allclose(s.u, u[0, rows, cols], atol=1e-12)
    assert field.velocity(lat[rows[0]], lon[cols[0]], start + 23 * 3600 + 1).status == FlowStatus.OUT_OF_TIME


def test_a_grid_in_the_configuration_cropped_to_the_deployment(shared_data):
    path = shared_data / HOURLY_2019
    field = flow_from_spec({"type": "grid", "files": [str(path)],
                            "region": {"lat_min": 38, "lat_max": 40, "lon_min": -74, "lon_max": -71}})
    assert field.lon.size < 70 and field.lat.size < 45
    whole = read_grid([path])
    rng = np.random.default_rng(5)
    lat, lon, t = rng.uniform(38, 40, 300), rng.uniform(-74, -71, 300), 1546300800.0 + rng.uniform(0, 80000, 300)
    a, b = whole.velocity(lat, lon, t), field.velocity(lat, lon, t)
    np.testing.assert_array_equal(a.status, b.status)
    np.testing.assert_allclose(a.u, b.u, atol=1e-12)
    assert (a.status == FlowStatus.OK).sum() > 30
