"""Which of the model's own triangles holds a point, and its barycentric weights there.

An ADCIRC mesh is an unstructured triangulation that the model integrated on; the
forecast is linear inside each of its triangles. So a value between nodes is the
barycentric blend of that triangle's three nodes, and finding the triangle must use
the model's triangles: `scipy.spatial.Delaunay` re-triangulates the nodes (its
triangles are not the model's, and it bridges islands and bays), and a KD-tree on
centroids alone misses points near long thin triangles (docs/navigation.md section 4).

`TriangleLocator` is exact by construction: a uniform grid of buckets, each holding
every triangle whose bounding box touches it, so the triangle containing a point is
always among the candidates of the point's bucket, and every candidate is tested with
the same barycentric predicate a brute-force search uses (`contains`). Building it is a
handful of vectorised passes (a 500 000-triangle mesh in well under a second); a batch
of points is located in chunks, all candidates of a chunk tested at once.

Along a trajectory a particle usually stays in its triangle, or steps into a
neighbour: `locate(..., hint=...)` tests the hinted triangle, then its three
neighbours, and only then the buckets (Parcels does the same; it is what makes
particle tracking fast). A wrong hint costs time, never correctness.

Coordinates are longitude and latitude in degrees, taken relative to the mesh's own
origin for precision; barycentric weights are invariant under the affine map from
degrees to the model's CPP metres, so they are the model's weights too.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# A point whose smallest barycentric weight is above -EDGE_TOL is inside: points on a
# shared edge (or a rounding error outside it) count for both neighbours, and both give
# the same value there.
EDGE_TOL = 1e-9
CHUNK = 1 << 16            # points located per vectorised pass (bounds the candidate arrays)
CELLS_PER_TRIANGLE = 1.0   # bucket grid size: about this many cells per triangle


@dataclass(frozen=True)
class Location:
    """Per point: the triangle (-1: on no triangle) and the weights of its three nodes."""

    triangle: np.ndarray   # int64, -1 where the point is on no triangle
    weights: np.ndarray    # (n, 3) float64, NaN rows where triangle is -1

    @property
    def found(self) -> np.ndarray:
        return self.triangle >= 0


class TriangleLocator:
    """Exact point location on a fixed triangulation (nodes in degrees, triangles 0-based)."""

    def __init__(self, lon, lat, triangles):
        lon = np.asarray(lon, dtype=float)
        lat = np.asarray(lat, dtype=float)
        tri = np.asarray(triangles, dtype=np.int64)
        if tri.ndim != 2 or tri.shape[1] != 3:
            raise ValueError("triangles must be an (n, 3) array of node indices")
        if tri.size and (tri.min() < 0 or tri.max() >= lon.size):
            raise ValueError("a triangle names a node the mesh does not have")
        self.triangles = tri
        self.origin = (float(np.mean(lon)) if lon.size else 0.0, float(np.mean(lat)) if lat.size else 0.0)
        x, y = lon - self.origin[0], lat - self.origin[1]
        ax, ay = x[tri[:, 0]], y[tri[:, 0]]
        e1x, e1y = x[tri[:, 1]] - ax, y[tri[:, 1]] - ay
        e2x, e2y = x[tri[:, 2]] - ax, y[tri[:, 2]] - ay
        det = e1x * e2y - e1y * e2x
        # A zero-area triangle holds no point: give it coefficients that never pass the test.
        flat = det == 0
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = np.where(flat, np.nan, 1.0 / det)
        # weights of nodes 1 and 2: l1 = (dx*e2y - dy*e2x)/det, l2 = (dy*e1x - dx*e1y)/det
        self._coef = np.ascontiguousarray(np.stack([ax, ay, e2y * inv, -e2x * inv, -e1y * inv, e1x * inv], axis=1))
        self.neighbours = _neighbours(tri)
        self._build_buckets(x, y, tri)

    # --- building ----------------------------------------------------------------------

    def _build_buckets(self, x, y, tri) -> None:
        n_tri = len(tri)
        if n_tri == 0:
            self._x0 = self._y0 = 0.0
            self._cw = self._ch = 1.0
            self._nx = self._ny = 1
            self._x1 = self._y1 = -1.0
            self._start = np.zeros(2, dtype=np.int64)
            self._cell_tris = np.zeros(0, dtype=np.int64)
            return
        tx, ty = x[tri], y[tri]
        xmin, xmax = tx.min(axis=1), tx.max(axis=1)
        ymin, ymax = ty.min(axis=1), ty.max(axis=1)
        # A point "inside" within EDGE_TOL may lie just outside the box, by at most
        # EDGE_TOL x the triangle's size: pad each box by that, so its bucket still holds it.
        pad = 2.0 * EDGE_TOL * ((xmax - xmin) + (ymax - ymin)) + 1e-300
        xmin, xmax, ymin, ymax = xmin - pad, xmax + pad, ymin - pad, ymax + pad
        x0, x1, y0, y1 = xmin.min(), xmax.max(), ymin.min(), ymax.max()
        width, height = max(x1 - x0, 1e-12), max(y1 - y0, 1e-12)
        cells = max(1.0, CELLS_PER_TRIANGLE * n_tri)
        cw = max(np.sqrt(width * height / cells), 1e-12)
        nx = int(min(max(1, np.ceil(width / cw)), 1 << 15))
        ny = int(min(max(1, np.ceil(height / cw)), 1 << 15))
        self._x0, self._y0, self._cw, self._ch, self._nx, self._ny = x0, y0, width / nx, height / ny, nx, ny
        self._x1, self._y1 = x1, y1   # the exact far edges (x0 + nx·cw may round below them)
        ix0, ix1 = self._col(xmin), self._col(xmax)
        iy0, iy1 = self._row(ymin), self._row(ymax)
        # int32 throughout: the cell numbers fit (nx, ny <= 2**15), and it halves the memory traffic
        wide = (ix1 - ix0 + 1).astype(np.int32)
        count = wide * (iy1 - iy0 + 1).astype(np.int32)
        owner = np.repeat(np.arange(n_tri, dtype=np.int32), count)
        first_cell = (iy0 * nx + ix0).astype(np.int32)
        k = np.arange(owner.size, dtype=np.int32) - np.repeat((np.cumsum(count) - count).astype(np.int32), count)
        w = wide[owner]
        row_k = k // w
        cell = first_cell[owner] + row_k * nx + (k - row_k * w)
        order = np.argsort(cell)
        self._cell_tris = owner[order].astype(np.int64)
        self._start = np.concatenate([[0], np.cumsum(np.bincount(cell, minlength=nx * ny))]).astype(np.int64)

    def _col(self, x):
        return np.clip(np.floor((x - self._x0) / self._cw), 0, self._nx - 1).astype(np.int64)

    def _row(self, y):
        return np.clip(np.floor((y - self._y0) / self._ch), 0, self._ny - 1).astype(np.int64)

    # --- the predicate -----------------------------------------------------------------

    def _bary(self, triangles, x, y):
        """Weights (l1, l2) of nodes 1 and 2 (node 0's is 1 - l1 - l2), and whether each point is inside."""
        c = self._coef[triangles]
        dx, dy = x - c[:, 0], y - c[:, 1]
        l1 = dx * c[:, 2] + dy * c[:, 3]
        l2 = dx * c[:, 4] + dy * c[:, 5]
        # NaN (a flat triangle) is never inside
        inside = (l1 >= -EDGE_TOL) & (l2 >= -EDGE_TOL) & ((1.0 - l1) - l2 >= -EDGE_TOL)
        return l1, l2, inside

    def weights(self, triangles, x, y) -> np.ndarray:
        """(n, 3) barycentric weights of points (x, y relative to origin) in the given triangles."""
        l1, l2, _ = self._bary(np.asarray(triangles), x, y)
        return np.stack([(1.0 - l1) - l2, l1, l2], axis=-1)

    def contains(self, triangles, lon, lat) -> np.ndarray:
        """Whether each point lies in the given triangle: THE definition of "inside"."""
        x, y = np.asarray(lon, float) - self.origin[0], np.asarray(lat, float) - self.origin[1]
        return self._bary(np.asarray(triangles), x, y)[2]

    # --- location ----------------------------------------------------------------------

    def locate(self, lon, lat, hint=None) -> Location:
        """The triangle holding each point (and its weights); `hint`: each point's last triangle."""
        x = np.asarray(lon, dtype=float).ravel() - self.origin[0]
        y = np.asarray(lat, dtype=float).ravel() - self.origin[1]
        n = x.size
        tri = np.full(n, -1, dtype=np.int64)
        w = np.full((n, 3), np.nan)
        todo = np.arange(n)
        if hint is not None and len(self.triangles):
            hint = np.asarray(hint, dtype=np.int64).ravel()
            if hint.size == n:
                todo = self._try_hint(x, y, hint, tri, w)
        for s in range(0, todo.size, CHUNK):
            self._locate_cold(x, y, todo[s:s + CHUNK], tri, w)
        return Location(tri, w)

    @staticmethod
    def _keep(at, triangles, l1, l2, tri, w) -> None:
        tri[at] = triangles
        w[at, 0] = (1.0 - l1) - l2
        w[at, 1] = l1
        w[at, 2] = l2

    def _try_hint(self, x, y, hint, tri, w) -> np.ndarray:
        """Points found in their hinted triangle or one of its neighbours; returns the rest."""
        if hint.min() >= 0:   # every particle has a triangle: the usual step along a track
            l1, l2, hit = self._bary(hint, x, y)
            if hit.all():
                tri[:] = hint
                w[:, 0], w[:, 1], w[:, 2] = (1.0 - l1) - l2, l1, l2
                return np.zeros(0, dtype=np.int64)
        cand = np.nonzero(hint >= 0)[0]
        if cand.size:
            h = hint[cand]
            l1, l2, hit = self._bary(h, x[cand], y[cand])
            self._keep(cand[hit], h[hit], l1[hit], l2[hit], tri, w)
            rest = cand[~hit]
            for j in range(3):
                if not rest.size:
                    break
                nb = self.neighbours[hint[rest], j]
                ok = nb >= 0
                probe, nbp = rest[ok], nb[ok]
                if probe.size:
                    l1, l2, hit = self._bary(nbp, x[probe], y[probe])
                    self._keep(probe[hit], nbp[hit], l1[hit], l2[hit], tri, w)
                rest = rest[tri[rest] < 0]
        return np.nonzero(tri < 0)[0]

    def _locate_cold(self, x, y, idx, tri, w) -> None:
        if not idx.size or not len(self.triangles):
            return
        px, py = x[idx], y[idx]
        inbox = (px >= self._x0) & (px <= self._x1) & (py >= self._y0) & (py <= self._y1)
        cell = np.where(inbox, self._row(py) * self._nx + self._col(px), 0)
        first = self._start[cell]
        count = np.where(inbox, self._start[cell + 1] - first, 0)
        total = int(count.sum())
        if total == 0:
            return
        point = np.repeat(np.arange(idx.size), count)
        k = np.arange(total, dtype=np.int64) - np.repeat(np.cumsum(count) - count, count)
        cand = self._cell_tris[np.repeat(first, count) + k]
        l1, l2, inside = self._bary(cand, px[point], py[point])
        hit = np.nonzero(inside)[0]
        if not hit.size:
            return
        # the first containing candidate of each point (candidates are grouped by point)
        p = point[hit]
        keep = np.concatenate([[True], p[1:] != p[:-1]])
        chosen = hit[keep]
        self._keep(idx[point[chosen]], cand[chosen], l1[chosen], l2[chosen], tri, w)


def brute_force_contains(locator: TriangleLocator, lon: float, lat: float) -> np.ndarray:
    """Every triangle holding one point, by testing them all: the reference for tests."""
    every = np.arange(len(locator.triangles))
    return every[locator.contains(every, np.full(every.size, lon), np.full(every.size, lat))]


def _neighbours(tri: np.ndarray) -> np.ndarray:
    """(n, 3): the triangle across the edge opposite each node (-1 on the mesh boundary)."""
    n = len(tri)
    out = np.full((n, 3), -1, dtype=np.int64)
    if n == 0:
        return out
    # edge opposite node j joins the other two nodes; key each edge by its sorted node pair
    a = tri[:, [1, 2, 0]].T.ravel()      # slot-major: entry e is slot e // n of triangle e % n
    b = tri[:, [2, 0, 1]].T.ravel()
    key = np.minimum(a, b) * (int(tri.max()) + 1) + np.maximum(a, b)
    order = np.argsort(key)
    key_s = key[order]
    i = np.nonzero(key_s[1:] == key_s[:-1])[0]
    # an edge shared by exactly two triangles: each is the other's neighbour
    first, second = order[i], order[i + 1]
    slot_first, owner_first = np.divmod(first, n)
    slot_second, owner_second = np.divmod(second, n)
    out[owner_first, slot_first] = owner_second
    out[owner_second, slot_second] = owner_first
    return out
