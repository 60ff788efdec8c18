"""A forecast on the model's own triangles: barycentric in space, linear in time.

`MeshForecast` is the FlowField of an unstructured-mesh model (ADCIRC): the
triangle holding each point comes from `TriangleLocator` (exact; each particle's last
triangle is tried first), the value is the barycentric blend of the triangle's three
nodes, at the two records around the time, blended linearly. It never makes a value
up: off the mesh the status is OUTSIDE; before or after the forecast's span it is
OUT_OF_TIME; a dry node (NaN) with any weight in the blend, or a hole between
forecast cycles, is NO_DATA. A node with zero weight (a point on the opposite edge,
or a record the time does not use) is never read, so a wet node next to a dry one
samples to its own value.

The records come from a `read_frame(j)` callback (the file readers give one) through
a FrameCache, so only the records a query needs are read.
"""
from __future__ import annotations

import threading

import numpy as np

from engine.flow.analytic import broadcast_points
from engine.flow.base import FlowSample, FlowStatus
from engine.flow.forecast import Forecast, FrameCache, Timeline, interpolated_sample, statuses
from engine.flow.mesh import EDGE_TOL, TriangleLocator
from engine.geo import wrap_lon_deg

DEFAULT_MAX_FRAMES = 64   # records kept in memory (a 250 000-node mesh: 2 MB per record)


class MeshForecast:
    """FlowField over a triangle mesh (nodes in degrees) with records on a Timeline."""

    def __init__(self, lon, lat, triangles, timeline: Timeline, read_frame, forecast: Forecast, *,
                 max_frames: int = DEFAULT_MAX_FRAMES, on_close=None):
        self.node_lon = np.asarray(lon, dtype=float)
        self.node_lat = np.asarray(lat, dtype=float)
        self.locator = TriangleLocator(self.node_lon, self.node_lat, triangles)
        self.triangles = self.locator.triangles
        self.timeline = timeline
        # each record as one (node, 2) array of (u, v): one gather fetches both components
        self.frames = FrameCache(lambda j: np.column_stack(read_frame(j)), max_frames)
        self.forecast = forecast
        # each particle's last triangle: the hint for the next call with as many points
        self._hint: tuple[int, np.ndarray] | None = None
        self._hint_lock = threading.Lock()
        self._on_close = on_close

    def close(self) -> None:
        """Release the files the records are read from (a field replaced by a newer cycle)."""
        if self._on_close is not None:
            on_close, self._on_close = self._on_close, None
            on_close()

    @property
    def node_count(self) -> int:
        return self.node_lon.size

    def velocity(self, lat, lon, t) -> FlowSample:
        lat, lon, t = broadcast_points(lat, lon, t)
        shape = lat.shape
        lat, lon, t = lat.ravel(), wrap_lon_deg(lon.ravel()), t.ravel()
        n = lat.size
        with self._hint_lock:
            hint = self._hint
        loc = self.locator.locate(lon, lat, hint=hint[1] if hint is not None and hint[0] == n else None)
        with self._hint_lock:
            self._hint = (n, loc.triangle)
        found = loc.found
        status, j0, j1, w = statuses(self.timeline, t, found)
        u = np.full(n, np.nan)
        v = np.full(n, np.nan)
        good = np.nonzero(status == FlowStatus.OK)[0]
        if good.size:
            nodes = self.triangles[loc.triangle[good]]
            bw = _snap(loc.weights[good])
            tw, first, second = w[good], j0[good], j1[good]
            if first.min() == first.max():   # one pair of records (a step of a trajectory)
                uu, vv = self._blend_in_time(int(first[0]), int(second[0]), nodes, bw, tw)
            else:   # points grouped by their pair of records: each group reads its records once
                order = np.argsort(first, kind="stable")
                cuts = np.flatnonzero(np.diff(first[order])) + 1
                uu, vv = np.empty(good.size), np.empty(good.size)
                for sel in np.split(order, cuts):
                    uu[sel], vv[sel] = self._blend_in_time(int(first[sel[0]]), int(second[sel[0]]), nodes[sel],
                                                           bw[sel], tw[sel])
            return interpolated_sample(u, v, status, good, uu, vv, shape, self.forecast)
        return FlowSample(u=u.reshape(shape), v=v.reshape(shape), status=status.reshape(shape),
                          forecast=self.forecast)

    def _blend_in_time(self, j0: int, j1: int, nodes, bw, tw):
        uv = np.zeros((len(nodes), 2))
        records = [(j0, 1.0 - tw)] + ([(j1, tw)] if j1 != j0 else [])
        for j, weight in records:
            used = weight > 0.0
            if not used.any():
                continue
            blend = _at_nodes(self.frames.get(j), nodes, bw)
            if used.all():
                uv += weight[:, None] * blend
            else:
                uv += np.where(used[:, None], weight[:, None] * blend, 0.0)
        return uv[:, 0], uv[:, 1]


def _snap(w: np.ndarray) -> np.ndarray:
    """Weights within rounding of zero are zero (so a dry node across an edge stays unread),
    and the rest sum to exactly one: a node samples to its stored value."""
    near_zero = np.abs(w) <= EDGE_TOL
    if not near_zero.any():   # no point on an edge or node: the weights already sum to one
        return w
    w = np.where(near_zero, 0.0, w)
    return w / (w[:, 0] + w[:, 1] + w[:, 2])[:, None]


def _at_nodes(uv: np.ndarray, nodes: np.ndarray, bw: np.ndarray) -> np.ndarray:
    """Barycentric blend of node values (n, 2); a node with zero weight does not count (NaN or not)."""
    a, b, c = uv[nodes[:, 0]], uv[nodes[:, 1]], uv[nodes[:, 2]]
    out = bw[:, 0, None] * a + bw[:, 1, None] * b + bw[:, 2, None] * c
    odd = np.flatnonzero(np.isnan(out).any(axis=1))
    if odd.size:   # a dry node: it counts only where it has weight
        for col in range(2):
            vals = np.stack([a[odd, col], b[odd, col], c[odd, col]], axis=1).astype(float)
            out[odd, col] = np.where(bw[odd] != 0.0, bw[odd] * vals, 0.0).sum(axis=1)
    return out
