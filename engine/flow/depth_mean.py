"""The current a glider feels: a model's velocity profile averaged over the depths it flies.

A 3-D ocean model gives a velocity at each of its levels. The depth average over a
band [top, bottom] (metres below the sea surface) is the mean, over depth, of the
piecewise-linear profile through the level values, held constant above the shallowest
level with a value and below the deepest one, between `top` and the smaller of
`bottom` and the local water depth. A band of zero thickness is the profile's value at
that depth. A column with no valid level, or whose water is shallower than `top`, has
no value (NaN).

Vectorised over columns: `levels` is (K, N) values (NaN: no data at that level, e.g.
below the bottom on a z-level grid), `depths` (K,) or (K, N). The mean is linear in the
level values, so it is computed as weights (K, N) times the values: the integral over
the K-1 segments and the two constant ends, each level's share scattered onto the valid
levels its value is drawn from (a level missing between two valid ones lies on the
straight line between them). On a z-level grid the weights depend only on which levels
are valid, so `BandMean` keeps them from record to record: a record then costs one
weighted sum over its levels. O(K N) array work, no Python loop over columns.
"""
from __future__ import annotations

import numpy as np


def band_mean(depths, levels, top: float, bottom: float, water_depth=None) -> np.ndarray:
    """The mean over [top, min(bottom, water_depth)] of each column's profile (N,); NaN where none."""
    f = np.asarray(levels, dtype=float)
    if f.ndim == 1:
        f = f[:, None]
    valid = np.isfinite(f)
    weights = band_weights(depths, valid, top, bottom, water_depth)
    return _apply(weights, f, valid)


class BandMean:
    """`band_mean` on one grid whose level depths and water depths stay put (z-levels): the weights are
    computed once and kept while the set of valid levels is the same, so a record costs a weighted sum."""

    def __init__(self, depths, top: float, bottom: float, water_depth=None):
        self.depths, self.top, self.bottom, self.water_depth = depths, top, bottom, water_depth
        self._valid: np.ndarray | None = None
        self._weights: np.ndarray | None = None

    def __call__(self, levels, *, overwrite: bool = False) -> np.ndarray:
        """The band mean of each column (N,); `overwrite`: `levels` may be used as scratch (its NaNs zeroed)."""
        f = np.asarray(levels)
        valid = np.isfinite(f)
        if self._valid is None or self._valid.shape != valid.shape or not np.array_equal(self._valid, valid):
            self._weights = band_weights(self.depths, valid, self.top, self.bottom, self.water_depth)
            self._valid = valid
        return _apply(self._weights, f, valid, overwrite)


def _apply(weights, f, valid, overwrite: bool = False) -> np.ndarray:
    # a missing level has weight 0 but NaN x 0 is NaN: its value is zeroed first (in place when allowed)
    f = f if overwrite and f.flags.writeable else f.copy()
    np.copyto(f, 0, where=~valid)
    out = np.einsum("kn,kn->n", weights, f)
    out[~np.isfinite(weights[0])] = np.nan
    return out


def band_weights(depths, valid, top: float, bottom: float, water_depth=None) -> np.ndarray:
    """The (K, N) weights w with band mean = sum_k w[k] f[k] over the valid levels (0 elsewhere); a column
    with no value has NaN weights.

    The integral of the piecewise-linear profile is linear in the level values: each end held constant,
    each segment's overlap with the band times the profile at the overlap's middle. The bridged profile's
    value at a level is itself a blend of at most two valid levels, so the weights scatter onto those."""
    valid = np.asarray(valid, dtype=bool)
    if valid.ndim == 1:
        valid = valid[:, None]
    k, n = valid.shape
    levels = np.asarray(depths, dtype=float)
    if levels.ndim == 1 and water_depth is None and k > 1 and n > 4 * k and np.all(np.diff(levels) > 0):
        # z-levels: a column valid from the top down to its bottom is one of k+1 cases, worked out once
        count = valid.sum(axis=0)
        prefix = np.all(valid == (np.arange(k)[:, None] < count), axis=0)
        table = band_weights(levels, np.arange(k)[:, None] < np.arange(k + 1)[None, :], top, bottom)
        out = np.empty((k, n))
        out[:, prefix] = table[:, count[prefix]]
        if not prefix.all():
            out[:, ~prefix] = band_weights(levels, valid[:, ~prefix], top, bottom)
        return out
    z = np.broadcast_to(np.asarray(depths, dtype=float).reshape(k, -1), (k, n))
    flip = k > 1 and np.nanmean(z[-1] - z[0]) < 0       # ROMS and FVCOM list their levels bottom first
    if flip:
        z, valid = z[::-1], valid[::-1]
    valid = valid & np.isfinite(z)
    a = np.full(n, float(top))
    b = np.full(n, float(bottom))
    if water_depth is not None:
        b = np.minimum(b, np.broadcast_to(np.asarray(water_depth, dtype=float), (n,)))
    thick = b - a
    has = valid.any(axis=0) & np.isfinite(thick) & (thick >= 0)
    zz = np.where(np.isfinite(z), z, 0.0)
    # c[k]: the weight of the bridged profile's value at level k in the band's integral
    c = np.zeros((k, n))
    c[0] = np.clip(np.minimum(b, zz[0]) - a, 0.0, None)                 # above the shallowest level
    c[-1] += np.clip(b - np.maximum(a, zz[-1]), 0.0, None)              # below the deepest
    if k > 1:
        lo, hi = np.maximum(a, zz[:-1]), np.minimum(b, zz[1:])
        length = np.clip(hi - lo, 0.0, None)
        dz = zz[1:] - zz[:-1]
        with np.errstate(invalid="ignore", divide="ignore"):
            w = np.where(dz > 0, (0.5 * (lo + hi) - zz[:-1]) / dz, 0.0)
        c[:-1] += length * (1.0 - w)
        c[1:] += length * w
    with np.errstate(invalid="ignore", divide="ignore"):
        c /= np.where(thick > 0, thick, 1.0)
    point = has & (thick == 0)                                         # a band of zero thickness
    if point.any():
        c[:, point] = _point_weights(zz[:, point], a[point])
    weights = _scatter_to_valid(c, zz, valid)
    weights[:, ~has] = np.nan
    return weights[::-1] if flip else weights


def _point_weights(z, x) -> np.ndarray:
    k, n = z.shape
    c = np.zeros((k, n))
    if k == 1:
        c[0] = 1.0
        return c
    seg = np.clip(np.sum(z[1:-1] <= x, axis=0), 0, k - 2)
    cols = np.arange(n)
    z0, z1 = z[seg, cols], z[seg + 1, cols]
    with np.errstate(invalid="ignore", divide="ignore"):
        w = np.clip(np.where(z1 > z0, (x - z0) / (z1 - z0), 0.0), 0.0, 1.0)
    c[seg, cols] = 1.0 - w
    c[seg + 1, cols] += w
    return c


def _scatter_to_valid(c, z, valid) -> np.ndarray:
    """Weights on the bridged levels -> weights on the valid levels they are drawn from."""
    if valid.all():
        return c
    k, n = c.shape
    idx = np.arange(k)[:, None]
    prev = np.maximum.accumulate(np.where(valid, idx, -1), axis=0)
    nxt = np.minimum.accumulate(np.where(valid, idx, k)[::-1], axis=0)[::-1]
    p, q = np.clip(prev, 0, k - 1), np.clip(nxt, 0, k - 1)
    cols = np.broadcast_to(np.arange(n), (k, n))
    zp, zq = z[p, cols], z[q, cols]
    with np.errstate(invalid="ignore", divide="ignore"):
        w = np.where(zq > zp, (z - zp) / (zq - zp), 0.0)
    # above the shallowest valid level: all on it; below the deepest: all on it; between: the straight line
    wq = np.where(valid, 0.0, np.where(prev < 0, 1.0, np.where(nxt >= k, 0.0, w)))
    wp = np.where(valid, 1.0, 0.0) + np.where(valid, 0.0, 1.0 - wq)
    out = np.bincount((p * n + cols).ravel(), (c * wp).ravel(), minlength=k * n)
    out += np.bincount((q * n + cols).ravel(), (c * wq).ravel(), minlength=k * n)
    return out.reshape(k, n)


def value_at(depths, levels, depth) -> np.ndarray:
    """Each column's profile (levels bridged and held constant at its ends) at `depth` (N,)."""
    f = np.asarray(levels, dtype=float)
    if f.ndim == 1:
        f = f[:, None]
    valid = np.isfinite(f)
    return _apply(band_weights(depths, valid, depth, depth), f, valid)
