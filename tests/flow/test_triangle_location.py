"""Triangle location is always right: checked point by point against testing every triangle."""
from __future__ import annotations

import numpy as np
import pytest

from engine.flow.adcirc import read_adcirc
from engine.flow.demo_ocean import shelf_mesh
from engine.flow.mesh import TriangleLocator, brute_force_contains

GUANABARA = "adcirc/guanabara_bay_remo/ADCIRC_BG_20190910_1t.nc"


def hard_points(lon, lat, tri, rng, n_random=400):
    """Random points over the mesh's box (and beyond), every kind of point on an edge, and nodes."""
    pick = rng.choice(len(tri), 150)
    a, b, c = tri[pick, 0], tri[pick, 1], tri[pick, 2]
    mids = (np.r_[(lon[a] + lon[b]) / 2, lon[b]], np.r_[(lat[a] + lat[b]) / 2, lat[b]])
    nodes = rng.choice(lon.size, 150)
    pad = 0.05 * (lon.max() - lon.min())
    rx = rng.uniform(lon.min() - pad, lon.max() + pad, n_random)
    ry = rng.uniform(lat.min() - pad, lat.max() + pad, n_random)
    # the extreme nodes sit on the bucket grid's far edges
    ext = np.array([lon.argmin(), lon.argmax(), lat.argmin(), lat.argmax()])
    return (np.concatenate([rx, mids[0], lon[nodes], lon[ext], lon[c] + 1e-13]),
            np.concatenate([ry, mids[1], lat[nodes], lat[ext], lat[c]]))


def every_triangle_holding(locator, qx, qy):
    """Per point, the set of triangles that hold it, by testing every triangle (in chunks of points)."""
    n_tri = len(locator.triangles)
    out = []
    for s in range(0, qx.size, 64):
        x, y = qx[s:s + 64], qy[s:s + 64]
        inside = locator.contains(np.tile(np.arange(n_tri), x.size), np.repeat(x, n_tri), np.repeat(y, n_tri))
        out += [np.nonzero(row)[0] for row in inside.reshape(x.size, n_tri)]
    return out


def check_against_brute_force(locator, qx, qy, *results):
    holding = every_triangle_holding(locator, qx, qy)
    assert all(np.array_equal(holding[i], brute_force_contains(locator, qx[i], qy[i])) for i in range(0, qx.size, 97))
    for found in results:
        for i in range(qx.size):
            every = holding[i]
            if every.size == 0:
                assert found[i] == -1, f"point {i} ({qx[i]}, {qy[i]}) is on no triangle, got {found[i]}"
            else:
                assert found[i] in every, f"point {i} ({qx[i]}, {qy[i]}) is in {every}, got {found[i]}"


@pytest.mark.slow
def test_the_real_guanabara_mesh_with_its_islands(shared_data):
    field = read_adcirc([shared_data / GUANABARA])
    loc = field.locator
    rng = np.random.default_rng(7)
    qx, qy = hard_points(field.node_lon, field.node_lat, field.triangles, rng)
    cold = loc.locate(qx, qy)
    assert 0.2 < (cold.triangle < 0).mean() < 0.9     # the bay's islands and shores: many points on land
    # a hint, right or wrong, never changes the answer
    wrong = rng.integers(-1, len(field.triangles), qx.size)
    check_against_brute_force(loc, qx, qy, cold.triangle, loc.locate(qx, qy, hint=cold.triangle).triangle,
                              loc.locate(qx, qy, hint=wrong).triangle)


def test_a_graded_non_convex_mesh_and_a_particle_walking_across_it():
    mesh = shelf_mesh(coast_spacing_km=2.0, growth=0.08)
    loc = TriangleLocator(mesh.lon, mesh.lat, mesh.triangles)
    rng = np.random.default_rng(3)
    qx, qy = hard_points(mesh.lon, mesh.lat, mesh.triangles, rng)
    check_against_brute_force(loc, qx, qy, loc.locate(qx, qy).triangle)
    # particles stepping 200 m at a time: each step hinted with the last triangle
    px = rng.uniform(-80.9, -80.2, 50)
    py = rng.uniform(30.8, 31.8, 50)
    hint, xs, ys, found = None, [], [], []
    for _ in range(30):
        px, py = px + 0.002, py + 0.001
        step = loc.locate(px, py, hint=hint)
        xs.append(px), ys.append(py), found.append(step.triangle)
        hint = step.triangle
    check_against_brute_force(loc, np.concatenate(xs), np.concatenate(ys), np.concatenate(found))


def test_weights_reproduce_the_point_and_flat_triangles_hold_nothing():
    lon = np.array([0.0, 1.0, 0.0, 2.0, 3.0, 1.0])
    lat = np.array([0.0, 0.0, 1.0, 2.0, 3.0, 1.0])
    tri = np.array([[0, 1, 2], [5, 3, 4]])          # the second has zero area (on the line y = x)
    loc = TriangleLocator(lon, lat, tri)
    got = loc.locate([0.25, 2.5, 5.0], [0.25, 2.5, 5.0])
    assert list(got.triangle) == [0, -1, -1]
    w = got.weights[0]
    assert w == pytest.approx([0.5, 0.25, 0.25])
    assert w @ lon[tri[0]] == pytest.approx(0.25) and w @ lat[tri[0]] == pytest.approx(0.25)
