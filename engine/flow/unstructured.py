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
            uu, vv = self._blend(self.triangles[loc.triangle[good]], _snap(loc.weights[good]),
                                 j0[good], j1[good], w[good])
            return interpolated_sample(u, v, status, good, uu, vv, shape, self.forecast)
        return FlowSample(u=u.reshape(shape), v=v.reshape(shape), status=status.reshape(shape),
                          forecast=self.forecast)

    def _blend(self, nodes, bw, first, second, tw):
        """Each point's barycentric blend at its two records, blended in time. A node or a record with no
        weight is never read (a dry node across an edge, a record the time does not use): its value may be
        NaN. A trajectory's points span many records and a few triangles: each record is read once, at the
        nodes the points use, into one small table that a single gather reads."""
        weight = ((1.0 - tw)[:, None] * bw, tw[:, None] * bw)     # (point, corner), records 0 and 1
        weight[1][second == first] = 0.0                             # the same record, counted once
        counts = (weight[0] != 0.0, weight[1] != 0.0)
        picks = (first, second)
        records = _sorted_unique(np.concatenate([picks[0][counts[0].any(axis=1)], picks[1][counts[1].any(axis=1)]]),
                                 self.timeline.times_s.size)
        if not records.size:
            return np.zeros(len(nodes)), np.zeros(len(nodes))
        at_nodes, corner_index = _unique_inverse(nodes, self.node_count)
        table = np.stack([self.frames.get(int(r))[at_nodes] for r in records])   # (record, node, u/v)
        flat = table.reshape(-1, 2)
        # a corner counts only where both its node and its record have weight (0 x NaN would be NaN); the
        # six corners summed in one fixed order (record 0's three, then record 1's)
        uv = None
        for r in (0, 1):
            row = np.searchsorted(records, picks[r]).clip(0, records.size - 1)   # unused records: any row
            values = flat[row[:, None] * at_nodes.size + corner_index]            # (point, corner, u/v)
            for c in range(3):
                term = np.where(counts[r][:, c, None], weight[r][:, c, None] * values[:, c], 0.0)
                uv = term if uv is None else uv + term
        return uv[:, 0], uv[:, 1]


def _sorted_unique(values: np.ndarray, bound: int) -> np.ndarray:
    """np.unique of non-negative ints below `bound` (record numbers: a few, close together), without a sort."""
    if not values.size:
        return values
    lo = int(values.min())
    return np.flatnonzero(np.bincount(values - lo)) + lo


def _unique_inverse(nodes: np.ndarray, node_count: int):
    """np.unique(nodes, return_inverse=True), the inverse shaped as nodes: by marking the mesh's nodes when
    the points are many for the mesh (no sort), else by np.unique."""
    if nodes.size * 4 < node_count:
        at_nodes, inverse = np.unique(nodes, return_inverse=True)
        return at_nodes, inverse.reshape(nodes.shape)
    mark = np.zeros(node_count, dtype=bool)
    mark[nodes] = True
    at_nodes = np.flatnonzero(mark)
    position = np.empty(node_count, dtype=np.int64)
    position[at_nodes] = np.arange(at_nodes.size)
    return at_nodes, position[nodes]


def _snap(w: np.ndarray) -> np.ndarray:
    """Weights within rounding of zero are zero (so a dry node across an edge stays unread),
    and the rest sum to exactly one: a node samples to its stored value."""
    near_zero = np.abs(w) <= EDGE_TOL
    snapped = np.nonzero(near_zero.any(axis=1))[0]
    if not snapped.size:   # no point on an edge or node: the weights already sum to one
        return w
    # only those points: a point's value never depends on the others asked with it
    w = w.copy()
    s = np.where(near_zero[snapped], 0.0, w[snapped])
    w[snapped] = s / (s[:, 0] + s[:, 1] + s[:, 2])[:, None]
    return w
