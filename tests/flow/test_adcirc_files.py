"""The real ADCIRC files sample to their stored values, and the ones GENIoS must not use are refused."""
from __future__ import annotations

from datetime import datetime, timezone

import netCDF4
import numpy as np
import pytest
from hypothesis import given, strategies as st

from engine.flow.adcirc import read_adcirc
from engine.flow.base import FlowStatus
from engine.flow.forecast import ForecastError

GUANABARA = "adcirc/guanabara_bay_remo/ADCIRC_BG_20190910_1t.nc"
HOTSTART = "adcirc/shinnecock_inlet/fort.67.nc"
OK, OUTSIDE, NO_DATA, OUT_OF_TIME = FlowStatus.OK, FlowStatus.OUTSIDE, FlowStatus.NO_DATA, FlowStatus.OUT_OF_TIME


def stored(path, *names):
    """Variables straight from the file with plain netCDF4 (its own masking), for comparison."""
    with netCDF4.Dataset(path) as ds:
        return [np.ma.filled(ds[n][:].astype(float), np.nan) for n in names]


def test_guanabara_ugrid_nodes_give_their_stored_values_at_both_times(shared_data):
    path = shared_data / GUANABARA
    field = read_adcirc([path])
    u, v, lon, lat = stored(path, "u", "v", "longitude", "latitude")
    f = field.forecast
    assert (f.issued, f.valid_from_s, f.valid_until_s) == (datetime(2019, 9, 10, tzinfo=timezone.utc),
                                                           1568073600.0, 1568075400.0)
    nodes = np.random.default_rng(1).choice(lon.size, 500, replace=False)
    for k, t in enumerate((1568073600.0, 1568075400.0)):
        s = field.velocity(lat[nodes], lon[nodes], t)
        assert np.all(s.status == OK)
        np.testing.assert_allclose(s.u, u[k, nodes], rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(s.v, v[k, nodes], rtol=1e-12, atol=1e-12)
    assert s.forecast is f


def test_guanabara_inside_triangles_is_the_exact_barycentric_blend_and_linear_in_time(shared_data):
    path = shared_data / GUANABARA
    field = read_adcirc([path])
    u, v, lon, lat = stored(path, "u", "v", "longitude", "latitude")
    with netCDF4.Dataset(path) as ds:
        tri = ds["element"][:] - 1            # the file says start_index 1
    rng = np.random.default_rng(2)
    pick = rng.choice(len(tri), 300, replace=False)
    w = rng.dirichlet([1, 1, 1], 300) * 0.98 + 0.02 / 3     # well inside each triangle
    plon = (w * lon[tri[pick]]).sum(axis=1)
    plat = (w * lat[tri[pick]]).sum(axis=1)
    t0, t1 = 1568073600.0, 1568075400.0
    s = field.velocity(plat, plon, t0 + 0.25 * (t1 - t0))
    assert np.all(s.status == OK)
    want_u = 0.75 * (w * u[0, tri[pick]]).sum(axis=1) + 0.25 * (w * u[1, tri[pick]]).sum(axis=1)
    want_v = 0.75 * (w * v[0, tri[pick]]).sum(axis=1) + 0.25 * (w * v[1, tri[pick]]).sum(axis=1)
    np.testing.assert_allclose(s.u, want_u, atol=1e-9)
    np.testing.assert_allclose(s.v, want_v, atol=1e-9)
    # off the mesh (on land, at sea beyond it), before and after the span: said, never a value
    s = field.velocity([-22.9, -24.0, plat[0], plat[0]], [-43.2, -43.0, plon[0], plon[0]], [t0, t0, t0 - 1, t1 + 1])
    assert list(s.status[1:]) == [OUTSIDE, OUT_OF_TIME, OUT_OF_TIME]
    assert np.isnan(s.u[1:]).all() and np.isnan(s.v[1:]).all()


def test_the_shinnecock_hotstart_is_one_snapshot_with_its_dry_nodes(shared_data):
    path = shared_data / HOTSTART
    field = read_adcirc([path])
    u, v, lon, lat, wet = stored(path, "u-vel", "v-vel", "x", "y", "nodecode")
    t = datetime(2008, 8, 23, tzinfo=timezone.utc).timestamp() + 1_080_000
    assert field.forecast.valid_from_s == field.forecast.valid_until_s == t
    assert field.forecast.source.startswith("ADCIRC hotstart")
    s = field.velocity(lat, lon, t)
    dry = wet[0] == 0
    assert dry.sum() == 29
    assert np.all(s.status[dry] == NO_DATA) and np.isnan(s.u[dry]).all()
    np.testing.assert_array_equal(s.u[~dry], u[0, ~dry])     # exactly the stored doubles
    np.testing.assert_array_equal(s.v[~dry], v[0, ~dry])
    assert np.all(field.velocity(lat[:5], lon[:5], t + 60).status == OUT_OF_TIME)
    # inside triangles: the exact blend where all three nodes are wet, no data where any is dry
    with netCDF4.Dataset(path) as ds:
        tri = ds["element"][:] - 1
    w = np.random.default_rng(6).dirichlet([1, 1, 1], len(tri)) * 0.98 + 0.02 / 3
    s = field.velocity((w * lat[tri]).sum(axis=1), (w * lon[tri]).sum(axis=1), t)
    wet_tri = ~dry[tri].any(axis=1)
    assert np.all(s.status[wet_tri] == OK) and np.all(s.status[~wet_tri] == NO_DATA) and (~wet_tri).sum() > 29
    np.testing.assert_allclose(s.u[wet_tri], (w * u[0, tri]).sum(axis=1)[wet_tri], atol=1e-12)
    np.testing.assert_allclose(s.v[wet_tri], (w * v[0, tri]).sum(axis=1)[wet_tri], atol=1e-12)


def test_cropping_to_the_region_keeps_only_the_triangles_that_reach_it(shared_data):
    path = shared_data / HOTSTART
    region = (40.75, 40.85, -72.6, -72.4)
    whole, crop = read_adcirc([path]), read_adcirc([path], region)
    assert crop.node_count < whole.node_count / 2
    rng = np.random.default_rng(3)
    lat, lon = rng.uniform(40.75, 40.85, 300), rng.uniform(-72.6, -72.4, 300)
    t = whole.forecast.valid_from_s
    a, b = whole.velocity(lat, lon, t), crop.velocity(lat, lon, t)
    np.testing.assert_array_equal(a.status, b.status)
    np.testing.assert_allclose(a.u, b.u, atol=1e-12)
    assert crop.velocity(40.5, -72.8, t).status == OUTSIDE


@pytest.mark.parametrize("name, says", [
    ("example30a_internal_overflow/fort.64.nc", "a Cartesian mesh (ICS=1, x/y in ft), not longitude/latitude"),
    ("shinnecock_inlet/fort.64.nc", "no time records (the time dimension is empty)"),
    ("shinnecock_inlet/fort.63.nc", "no depth-averaged velocity"),
])
def test_files_gliders_must_not_navigate_on_are_refused_in_one_line(shared_data, name, says):
    path = shared_data / "adcirc" / name
    with pytest.raises(ForecastError) as err:
        read_adcirc([path])
    message = str(err.value)
    assert message.startswith(f"{path}: ") and says in message and "\n" not in message


def test_a_zero_based_copy_of_a_real_mesh_reads_the_same(shared_data, tmp_path):
    """start_index 0: the same file written with 0-based elements (a UGRID default) gives the same values."""
    src = shared_data / GUANABARA
    copy = tmp_path / "zero_based.nc"
    with netCDF4.Dataset(src) as a, netCDF4.Dataset(copy, "w") as b:
        for name, dim in a.dimensions.items():
            b.createDimension(name, len(dim))
        for name, var in a.variables.items():
            fill = var.getncattr("_FillValue") if "_FillValue" in var.ncattrs() else None
            out = b.createVariable(name, var.dtype, var.dimensions, fill_value=fill)
            out.setncatts({k: var.getncattr(k) for k in var.ncattrs() if k != "_FillValue"})
            out[:] = var[:]
        b["element"][:] = a["element"][:] - 1
        b["element"].start_index = np.int32(0)
        b.setncatts({k: a.getncattr(k) for k in a.ncattrs()})
    one, zero = read_adcirc([src]), read_adcirc([copy])
    rng = np.random.default_rng(4)
    lat, lon = rng.uniform(-23.0, -22.7, 400), rng.uniform(-43.3, -43.0, 400)
    a, b = one.velocity(lat, lon, 1568074000.0), zero.velocity(lat, lon, 1568074000.0)
    np.testing.assert_array_equal(a.status, b.status)
    np.testing.assert_array_equal(a.u, b.u)
    assert (a.status == OK).sum() > 50


@given(nodes=st.lists(st.integers(0, 499), min_size=1, max_size=300), node_count=st.sampled_from([500, 5000, 10**6]))
def test_the_blend_finds_the_nodes_and_records_a_query_uses_as_np_unique_does(nodes, node_count):
    # by marking the mesh's nodes (many points for the mesh) or by sorting (few): the same answer
    from engine.flow.unstructured import _sorted_unique, _unique_inverse

    corners = np.array(nodes, dtype=np.int64)[: len(nodes) // 3 * 3 or 3].reshape(-1, 3) if len(nodes) >= 3 \
        else np.array([nodes[0]] * 3, dtype=np.int64).reshape(1, 3)
    at, inverse = _unique_inverse(corners, node_count)
    want_at, want_inverse = np.unique(corners, return_inverse=True)
    assert np.array_equal(at, want_at) and np.array_equal(inverse, want_inverse.reshape(corners.shape))
    assert np.array_equal(at[inverse], corners)
    assert np.array_equal(_sorted_unique(corners.ravel(), node_count), want_at)
