"""Fetching a 3-D model from a real OPeNDAP server on 127.0.0.1 into the watched forecast folder."""
from __future__ import annotations

import logging
import threading
from datetime import datetime, timezone

import numpy as np
import pytest
import xarray as xr

from engine.flow.base import FlowStatus
from engine.flow.fetch import FetchError, ForecastFetcher, fetch_cycle
from engine.flow.folder import NoForecast
from engine.flow.ocean_model import read_ocean_model
from engine.flow.spec import flow_from_spec
from tests.flow.opendap_server import black_hole, opendap_server

CMEMS = "ocean3d/cmt_dataset_french_coast.nc"
BAY = (45.5, 47.8, -5.0, -1.5)            # Bay of Biscay, inside the clip
NOW = datetime(2025, 2, 8, 6, tzinfo=timezone.utc).timestamp()


def served(path):
    return xr.open_dataset(path, mask_and_scale=False, decode_times=False)


def test_a_fetched_cycle_is_the_server_s_model_over_the_region_and_days(shared_data, tmp_path):
    path = shared_data / CMEMS
    with opendap_server({"cmems": served(path)}) as url:
        written = fetch_cycle(url("cmems"), tmp_path, BAY, NOW, 2.0, prefix="cmems")
    assert written.name == "cmems-20250206T0000Z.nc"          # named by its issue time (its first record)
    assert sorted(p.name for p in tmp_path.iterdir()) == [written.name]   # no .part left behind
    local = read_ocean_model([written], depth_m=(0.0, 50.0))
    whole = read_ocean_model([path], depth_m=(0.0, 50.0))
    day = 86400.0
    assert local.forecast.valid_from_s == datetime(2025, 2, 8, tzinfo=timezone.utc).timestamp()
    assert local.forecast.valid_until_s == local.forecast.valid_from_s + 2 * day
    rng = np.random.default_rng(3)
    lon, lat = np.meshgrid(whole.lon[(whole.lon > -4.9) & (whole.lon < -1.6)],
                           whole.lat[(whole.lat > 45.6) & (whole.lat < 47.7)])
    lat, lon = lat.ravel() + 0.01, lon.ravel() + 0.02          # between grid points, the whole box
    t = local.forecast.valid_from_s + rng.uniform(0, 2 * day, lat.size)
    a, b = local.velocity(lat, lon, t), whole.velocity(lat, lon, t)
    np.testing.assert_array_equal(a.status, b.status)
    assert (a.status == FlowStatus.OK).sum() > 50                  # the clip is mostly masked
    np.testing.assert_array_equal(a.u, b.u)                      # bit for bit what the server holds
    np.testing.assert_array_equal(a.v, b.v)


@pytest.mark.parametrize("spoil, words", [
    (lambda ds: ds.assign(uo=ds.uo.where(ds.uo > 1e30, np.float32(0.0)),
                          vo=ds.vo.where(ds.vo > 1e30, np.float32(0.0))), "exactly zero"),
    (lambda ds: ds.assign(uo=ds.uo.where(ds.uo > 1e30, np.float32(40.0))), "outside its own valid range"),
    (lambda ds: ds.assign(uo=ds.uo.where(ds.uo > 1e30, np.float32(40.0)).assign_attrs(valid_min=-50.0,
                                                                                        valid_max=50.0)),
     "faster than any ocean"),
])
def test_a_server_answering_garbage_is_refused_and_nothing_is_written(shared_data, tmp_path, spoil, words):
    with opendap_server({"bad": spoil(served(shared_data / CMEMS))}) as url:
        with pytest.raises(FetchError) as exc:
            fetch_cycle(url("bad"), tmp_path, BAY, NOW, 2.0)
    assert words in str(exc.value) and "\n" not in str(exc.value)
    assert list(tmp_path.iterdir()) == []


def test_a_region_the_model_does_not_reach_and_days_it_does_not_hold(shared_data, tmp_path):
    with opendap_server({"cmems": served(shared_data / CMEMS)}) as url:
        with pytest.raises(FetchError, match="does not reach the region"):
            fetch_cycle(url("cmems"), tmp_path, (10.0, 11.0, -30.0, -29.0), NOW, 2.0)
        with pytest.raises(FetchError, match="no records between"):
            fetch_cycle(url("cmems"), tmp_path, BAY, NOW + 60 * 86400.0, 2.0)


def test_a_failed_fetch_keeps_the_last_good_cycle_and_is_logged_once_each_way(shared_data, tmp_path, caplog):
    source = {"cmems": served(shared_data / CMEMS)}
    url = {}
    with opendap_server(source) as address:
        url["now"] = address("cmems")
        fetcher = ForecastFetcher(lambda: fetch_cycle(url["now"], tmp_path, BAY, NOW, 2.0), refresh_s=3600)
        assert fetcher.fetch_now()
    good = fetcher.last_good
    caplog.set_level(logging.INFO, logger="genios.flow.fetch")
    for _ in range(3):                                            # the server is gone
        assert not fetcher.fetch_now()
    assert [r.levelname for r in caplog.records] == ["WARNING"]
    assert "still planning on the last good cycle" in caplog.records[0].getMessage()
    assert sorted(tmp_path.iterdir()) == [good]
    with opendap_server(source) as address:
        url["now"] = address("cmems")
        assert fetcher.fetch_now()
    assert [r.levelname for r in caplog.records] == ["WARNING", "INFO"]


def test_a_black_holed_server_delays_no_plan(shared_data, tmp_path):
    """The configured flow's first look starts the fetch in the background and answers at once (no forecast
    yet, then whatever cycle is in the folder) while the fetch hangs on a server that never answers."""
    with black_hole() as url:
        flow = flow_from_spec({"type": "ocean_model", "folder": str(tmp_path), "depth_m": [0, 30],
                               "region": {"lat_min": BAY[0], "lat_max": BAY[1], "lon_min": BAY[2],
                                          "lon_max": BAY[3]},
                               "source": {"opendap": url}, "refresh_h": 1})
        done = threading.Event()
        result = {}

        def look():
            result["field"] = flow.current()
            done.set()
        threading.Thread(target=look, daemon=True).start()
        assert done.wait(60), "the engine's look at the forecast waited on the fetch"
        assert isinstance(result["field"], NoForecast)
        assert flow.fetcher.alive and flow.fetcher.fetches == 1 and flow.fetcher.failing is None  # still hanging
        # a cycle dropped in meanwhile is planned on, the fetch still hanging
        import shutil

        shutil.copy(shared_data / CMEMS, tmp_path / "cmems-20250206T0000Z.nc")
        assert "cmems-20250206T0000Z.nc" in flow.current().forecast.source
        assert flow.fetcher.alive and flow.fetcher.failing is None            # the fetch: still hanging
        flow.fetcher.stop()


def test_a_fetch_with_no_answer_is_given_up(shared_data, tmp_path):
    from engine.flow.fetch import fetch_in_child

    with black_hole() as url:
        with pytest.raises(FetchError, match="no answer within 3 s"):
            fetch_in_child(url, tmp_path, BAY, NOW, 2.0, timeout_s=3.0)
    assert list(tmp_path.iterdir()) == []


def test_the_child_fetch_writes_the_cycle(shared_data, tmp_path):
    from engine.flow.fetch import fetch_in_child

    with opendap_server({"cmems": served(shared_data / CMEMS)}) as url:
        written = fetch_in_child(url("cmems"), tmp_path, BAY, NOW, 2.0, prefix="cmems")
        with pytest.raises(FetchError, match="does not reach the region"):
            fetch_in_child(url("cmems"), tmp_path, (10.0, 11.0, -30.0, -29.0), NOW, 2.0)
    assert written == tmp_path / "cmems-20250206T0000Z.nc" and written.is_file()


def test_fetching_needs_a_folder_and_a_region(tmp_path):
    from engine.errors import ConfigError

    with pytest.raises(ConfigError) as exc:
        flow_from_spec({"type": "ocean_model", "folder": str(tmp_path), "source": {"opendap": "http://x/y"}})
    assert "region: missing" in str(exc.value)
    with pytest.raises(ConfigError) as exc:
        flow_from_spec({"type": "ocean_model", "folder": str(tmp_path), "source": {}})
    assert "give either opendap" in str(exc.value)


NORDIC = "ocean3d/opendrift_Nordic_subset.nc"
LOFOTEN = (67.2, 67.5, 13.5, 14.6)        # inside the Nordic-4km subset: the box cuts its grid on all four sides
NORDIC_NOW = datetime(2016, 2, 2, 12, tzinfo=timezone.utc).timestamp()


def nordic(path):
    from tests.flow.opendap_server import servable

    return servable(xr.open_dataset(path, mask_and_scale=False, decode_times=False))


def staggered(path, out):
    """The Nordic subset as ROMS itself writes a C-grid: one u column, one v row, one psi row and column
    fewer than rho (met.no's cut kept the face beyond the last rho point), the values untouched."""
    ds = xr.open_dataset(path, mask_and_scale=False, decode_times=False)
    ds = ds.isel(xi_u=slice(0, -1), eta_v=slice(0, -1), eta_psi=slice(0, -1), xi_psi=slice(0, -1))
    for var in ds.variables.values():
        if var.dtype.kind in "iu" and "_FillValue" in var.attrs:   # 1e37 in an int16: it marks nothing
            del var.attrs["_FillValue"]
        var.encoding.pop("_FillValue", None)
    ds.to_netcdf(out)
    return out


@pytest.mark.parametrize("grid", ["as met.no cut it", "staggered as ROMS writes it"])
def test_a_fetched_roms_cycle_depth_averages_as_the_server_s_file_over_the_region(shared_data, tmp_path, grid):
    """met.no's Nordic-4km ROMS (35 s-levels, rotated grid, all packed int16) fetched over a box that cuts its
    grid: the rho, u, v and psi points cut alike, so at every rho point in the box the fetched cycle's depth
    averages (u and v averaged onto it from the faces either side, turned by `angle`) are the served file's."""
    import netCDF4

    path = shared_data / NORDIC
    if grid.startswith("staggered"):
        path = staggered(path, tmp_path / "staggered.nc")
    folder = tmp_path / "forecasts"
    folder.mkdir()
    with opendap_server({"nordic": nordic(path)}) as url:
        written = fetch_cycle(url("nordic"), folder, LOFOTEN, NORDIC_NOW, 2.0, prefix="nordic")
    assert written.name == "nordic-20160202T1200Z.nc"
    with netCDF4.Dataset(written) as ds, netCDF4.Dataset(path) as whole:
        assert ds["u"].dtype == np.int16 and ds["u"].scale_factor == whole["u"].scale_factor   # still packed
        for dim in ("eta_rho", "xi_rho"):
            assert ds.dimensions[dim].size < whole.dimensions[dim].size                        # a real cut
        for rho, face in (("xi_rho", "xi_u"), ("eta_rho", "eta_v"), ("xi_rho", "xi_psi")):    # stagger kept
            assert (ds.dimensions[rho].size - ds.dimensions[face].size
                    == whole.dimensions[rho].size - whole.dimensions[face].size)
        for name in ("Vtransform", "Vstretching", "theta_s", "theta_b", "hc", "Cs_r", "Cs_w", "s_w", "angle",
                     "zeta", "mask_u", "mask_v", "mask_rho"):
            assert name in ds.variables, name
        assert "temp" not in ds.variables                                   # not flown: not fetched
        lon, lat = whole["lon_rho"][:], whole["lat_rho"][:]
    inside = (lat >= LOFOTEN[0]) & (lat <= LOFOTEN[1]) & (lon >= LOFOTEN[2]) & (lon <= LOFOTEN[3])
    for band in ((0.0, 30.0), (0.0, 1000.0)):
        local, original = read_ocean_model([written], depth_m=band), read_ocean_model([path], depth_m=band)
        assert (local.forecast.valid_from_s, local.forecast.valid_until_s) == \
            (original.forecast.valid_from_s, original.forecast.valid_until_s)
        for t in original.forecast.valid_from_s + 86400.0 * np.array([0.0, 0.5, 1.0, 2.0]):
            times = np.full(inside.sum(), t)
            a, b = local.velocity(lat[inside], lon[inside], times), original.velocity(lat[inside], lon[inside], times)
            np.testing.assert_array_equal(a.status, b.status)
            assert (a.status == FlowStatus.OK).sum() > 60
            np.testing.assert_allclose(a.u, b.u, rtol=0, atol=1e-12)      # float precision
            np.testing.assert_allclose(a.v, b.v, rtol=0, atol=1e-12)
            assert np.nanmax(np.hypot(a.u, a.v)) > 0.05


def test_a_roms_region_all_on_land_is_refused_and_nothing_is_written(shared_data, tmp_path):
    """met.no's u on land is whatever the model left there (land is only in mask_u): all faces land, no u."""
    ds = nordic(shared_data / NORDIC)
    land = ds.assign(mask_u=ds.mask_u.where(False, np.int16(32767)))       # decodes to 0: land
    with opendap_server({"land": land}) as url:
        with pytest.raises(FetchError) as exc:
            fetch_cycle(url("land"), tmp_path, LOFOTEN, NORDIC_NOW, 2.0)
    assert "every u value in the region is missing" in str(exc.value) and "\n" not in str(exc.value)
    assert list(tmp_path.iterdir()) == []


def test_a_fill_wider_than_its_int16_masks_nothing_in_the_fetched_cycle(shared_data, tmp_path):
    """met.no's int16 u declares _FillValue 1e37 (it marks nothing); libnetcdf's DAP client casts it into an
    int16, a different one at each open (-18753, -7105...), which would mask a real u of that raw value. The
    fetch reads the declared fill from the server's DAS: a u at sea of such a raw value is kept."""
    import netCDF4

    from tests.flow.opendap_server import servable

    path = shared_data / NORDIC
    raw = xr.open_dataset(path, mask_and_scale=False, decode_times=False)
    with opendap_server({"probe": servable(raw)}) as url:
        with netCDF4.Dataset(url("probe")) as remote:
            wrapped = int(remote["u"].getncattr("_FillValue"))        # what the client made of 1e37 this time
    u = raw.u.values.copy()
    u[:, :, 10, 15] = wrapped                               # a face at sea (mask_u 1) inside the box
    assert raw.mask_u.values[10, 15] * raw.mask_u.scale_factor + raw.mask_u.add_offset > 0.5
    mine = raw.assign(u=raw.u.copy(data=u))
    local_copy = tmp_path / "with_that_u.nc"
    no_fills = mine.copy()
    for var in no_fills.variables.values():
        if var.dtype.kind in "iu":
            var.attrs.pop("_FillValue", None)
    no_fills.to_netcdf(local_copy)
    folder = tmp_path / "forecasts"
    folder.mkdir()
    with opendap_server({"as_met_no_serves_it": servable(mine)}) as url:
        written = fetch_cycle(url("as_met_no_serves_it"), folder, LOFOTEN, NORDIC_NOW, 2.0, prefix="nordic")
    with netCDF4.Dataset(written) as ds:
        assert "_FillValue" not in ds["u"].ncattrs()
    local, original = read_ocean_model([written], depth_m=(0, 30)), read_ocean_model([local_copy], depth_m=(0, 30))
    lat, lon = raw.lat_rho.values * raw.lat_rho.scale_factor + raw.lat_rho.add_offset, \
        raw.lon_rho.values * raw.lon_rho.scale_factor + raw.lon_rho.add_offset
    inside = (lat >= LOFOTEN[0]) & (lat <= LOFOTEN[1]) & (lon >= LOFOTEN[2]) & (lon <= LOFOTEN[3])
    t = np.full(inside.sum(), original.forecast.valid_from_s + 3600.0)
    a, b = local.velocity(lat[inside], lon[inside], t), original.velocity(lat[inside], lon[inside], t)
    np.testing.assert_array_equal(a.status, b.status)
    np.testing.assert_allclose(a.u, b.u, rtol=0, atol=1e-12)


FVCOM = "ocean3d/gridded_tri_grid_example-FVCOM.nc"
RICHARDSON = (37.862, 37.885, -122.51, -122.48)     # part of NOAA SFBOFS's mesh in the file
FVCOM_NOW = datetime(2024, 5, 23, 3, tzinfo=timezone.utc).timestamp()


def test_a_fetched_fvcom_cycle_is_the_served_mesh_s_elements_in_the_region(shared_data, tmp_path):
    """NOAA SFBOFS FVCOM (unstructured, 20 sigma layers): the elements with a node in the box and their nodes,
    `nv` renumbered; each element's depth average (FVCOM's u/v hold over the element) is the served file's.
    The test server cannot serve the text `Times`, so the fetched records' times are the float32 `time`
    (days since 2013): within a float32 step (21 s) of the file's own Times."""
    import netCDF4

    from engine.flow.ocean_fvcom import FvcomFile
    from tests.flow.opendap_server import servable

    as_served = servable(served(shared_data / FVCOM))
    path = tmp_path / "as_served.nc"
    as_served.to_netcdf(path)
    folder = tmp_path / "forecasts"
    folder.mkdir()
    with opendap_server({"fvcom": as_served}) as url:
        written = fetch_cycle(url("fvcom"), folder, RICHARDSON, FVCOM_NOW, 2.0, prefix="sfbofs")
    assert written.name == "sfbofs-20240523T0000Z.nc"
    fetched, own = FvcomFile(written), FvcomFile(shared_data / FVCOM)
    assert np.abs(fetched.times_s - own.times_s).max() < 21.1
    fetched.ds.close()
    own.ds.close()
    with netCDF4.Dataset(written) as ds, netCDF4.Dataset(path) as whole:
        assert 0 < ds.dimensions["nele"].size < whole.dimensions["nele"].size
        assert 0 < ds.dimensions["node"].size < whole.dimensions["node"].size
        nv, lon, lat = ds["nv"][:], ds["lon"][:], ds["lat"][:]
        assert nv.min() == 1 and nv.max() == ds.dimensions["node"].size        # renumbered, still 1-based
        # the renumbered triangles are the server's own: the same corners as the element they replace
        wnv, wlon, wlat = whole["nv"][:], whole["lon"][:], whole["lat"][:]
        wlonc, wlatc, lonc, latc = whole["lonc"][:], whole["latc"][:], ds["lonc"][:], ds["latc"][:]
        nbe, wnbe = ds["nbe"][:], whole["nbe"][:]
        for e in range(nv.shape[1]):
            w = np.flatnonzero((wlonc == lonc[e]) & (wlatc == latc[e]))
            assert w.size == 1
            np.testing.assert_array_equal(lon[nv[:, e] - 1], wlon[wnv[:, w[0]] - 1])
            np.testing.assert_array_equal(lat[nv[:, e] - 1], wlat[wnv[:, w[0]] - 1])
            for j in range(3):          # a neighbour kept is the same element; one cut off is 0 (none)
                if nbe[j, e]:
                    assert (lonc[nbe[j, e] - 1], latc[nbe[j, e] - 1]) == \
                        (wlonc[wnbe[j, w[0]] - 1], wlatc[wnbe[j, w[0]] - 1])
        for name in ("siglay", "siglev", "h", "zeta", "wet_cells", "nbe"):
            assert name in ds.variables, name
        clon, clat = lonc.astype(float) - 360.0, latc.astype(float)
    for band in ((0.0, 10.0), (0.0, 1000.0)):
        local, original = read_ocean_model([written], depth_m=band), read_ocean_model([path], depth_m=band)
        assert (local.forecast.valid_from_s, local.forecast.valid_until_s) == \
            (original.forecast.valid_from_s, original.forecast.valid_until_s)
        for t in original.forecast.valid_from_s + 3600.0 * np.array([0.0, 2.5, 9.0]):
            times = np.full(clon.size, t)
            a, b = local.velocity(clat, clon, times), original.velocity(clat, clon, times)
            np.testing.assert_array_equal(a.status, b.status)
            assert (a.status == FlowStatus.OK).sum() > 20
            np.testing.assert_array_equal(a.u, b.u)
            np.testing.assert_array_equal(a.v, b.v)
            assert np.nanmax(np.hypot(a.u, a.v)) > 0.05


def test_a_model_the_fetcher_cannot_subset_is_refused_in_one_line(shared_data, tmp_path):
    """A surface-only product (the CMEMS clip's top level alone) has no depths to average over."""
    surface = served(shared_data / CMEMS).isel(depth=0)
    with opendap_server({"surface": surface}) as url:
        with pytest.raises(FetchError) as exc:
            fetch_cycle(url("surface"), tmp_path, BAY, NOW, 2.0)
    assert "no 3-D velocity" in str(exc.value) and "\n" not in str(exc.value) and url("surface") in str(exc.value)
    assert list(tmp_path.iterdir()) == []
