"""The current a glider feels: a model's velocity profile averaged over the depths it flies.

A 3-D ocean model gives a velocity at each of its levels. The depth average over a
band [top, bottom] (metres below the sea surface) is the mean, over depth, of the
piecewise-linear profile through the level values, held constant above the shallowest
level with a value and below the deepest one, between `top` and the smaller of
`bottom` and the local water depth. A band of zero thickness is the profile's value at
that depth. A column with no valid level, or whose water is shallower than `top`, has
no value (NaN).

Vectorised over columns: `levels` is (K, N) values (NaN: no data at that level, e.g.
below the bottom on a z-level grid), `depths` (K,) or (K, N). Levels missing between
two valid ones are bridged by the straight line between them, which is exactly what
the piecewise-linear profile through the valid levels does, so after that fill the
integral is a sum over the K-1 segments plus the constant ends: O(K N) array work,
no Python loop over columns.
"""
from __future__ import annotations

import numpy as np


def band_mean(depths, levels, top: float, bottom: float, water_depth=None) -> np.ndarray:
    """The mean over [top, min(bottom, water_depth)] of each column's profile (N,); NaN where none."""
    f = np.asarray(levels, dtype=float)
    if f.ndim == 1:
        f = f[:, None]
    k, n = f.shape
    z = np.broadcast_to(np.asarray(depths, dtype=float).reshape(k, -1), (k, n))
    if k > 1 and np.nanmean(z[-1] - z[0]) < 0:      # ROMS and FVCOM list their levels bottom first
        z, f = z[::-1], f[::-1]
    f = _bridged(z, f)
    a = np.full(n, float(top))
    b = np.full(n, float(bottom))
    if water_depth is not None:
        b = np.minimum(b, np.broadcast_to(np.asarray(water_depth, dtype=float), (n,)))
    thick = b - a
    out = np.full(n, np.nan)
    has = np.isfinite(f[0]) & np.isfinite(thick) & (thick >= 0)
    if not has.any():
        return out
    z, f, a, b = z[:, has], f[:, has], a[has], b[has]
    total = np.clip(np.minimum(b, z[0]) - a, 0.0, None) * f[0]            # above the shallowest level
    total += np.clip(b - np.maximum(a, z[-1]), 0.0, None) * f[-1]         # below the deepest
    if k > 1:
        lo = np.maximum(a, z[:-1])
        hi = np.minimum(b, z[1:])
        length = np.clip(hi - lo, 0.0, None)
        total += np.sum(length * _on_segments(z, f, 0.5 * (lo + hi)), axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = total / (b - a)
    point = b == a                                                        # a band of zero thickness
    if point.any():
        mean[point] = value_at(z[:, point], f[:, point], a[point])
    out[has] = mean
    return out


def value_at(depths, levels, depth) -> np.ndarray:
    """Each column's profile (levels bridged and held constant at its ends) at `depth` (N,)."""
    f = np.asarray(levels, dtype=float)
    z = np.broadcast_to(np.asarray(depths, dtype=float).reshape(f.shape[0], -1), f.shape)
    if f.shape[0] > 1 and np.nanmean(z[-1] - z[0]) < 0:
        z, f = z[::-1], f[::-1]
    f = _bridged(z, f)
    x = np.broadcast_to(np.asarray(depth, dtype=float), (f.shape[1],))
    if f.shape[0] == 1:
        return f[0].copy()
    # the segment holding x (the first or last one beyond the ends, where the clip holds the end value)
    seg = np.clip(np.sum(z[1:-1] <= x, axis=0), 0, f.shape[0] - 2)
    cols = np.arange(f.shape[1])
    z0, z1, f0, f1 = z[seg, cols], z[seg + 1, cols], f[seg, cols], f[seg + 1, cols]
    with np.errstate(invalid="ignore", divide="ignore"):
        w = np.clip(np.where(z1 > z0, (x - z0) / (z1 - z0), 0.0), 0.0, 1.0)
    return f0 + w * (f1 - f0)


def _on_segments(z, f, x) -> np.ndarray:
    """The linear profile of segment k (between levels k and k+1) at x[k] ((K-1, N))."""
    dz = z[1:] - z[:-1]
    with np.errstate(invalid="ignore", divide="ignore"):
        w = np.where(dz > 0, (x - z[:-1]) / dz, 0.0)
    return f[:-1] + w * (f[1:] - f[:-1])


def _bridged(z, f) -> np.ndarray:
    """Levels with no value filled from the profile through the valid ones: the straight line between the
    valid levels either side, the shallowest valid value above it, the deepest below it."""
    valid = np.isfinite(f) & np.isfinite(z)
    if valid.all():
        return f
    k = f.shape[0]
    idx = np.arange(k)[:, None]
    prev = np.maximum.accumulate(np.where(valid, idx, -1), axis=0)
    nxt = np.minimum.accumulate(np.where(valid, idx, k)[::-1], axis=0)[::-1]
    cols = np.broadcast_to(np.arange(f.shape[1]), f.shape)
    p, q = np.clip(prev, 0, k - 1), np.clip(nxt, 0, k - 1)
    fp, fq, zp, zq = f[p, cols], f[q, cols], z[p, cols], z[q, cols]
    with np.errstate(invalid="ignore", divide="ignore"):
        w = np.where(zq > zp, (z - zp) / (zq - zp), 0.0)
    between = fp + w * (fq - fp)
    out = np.where(valid, f, np.where(prev < 0, fq, np.where(nxt >= k, fp, between)))
    none = ~valid.any(axis=0)
    out[:, none] = np.nan
    return out
