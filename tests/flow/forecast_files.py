"""Small real ADCIRC-format forecast files for tests, written by the demo-ocean writer."""
from __future__ import annotations

from datetime import datetime
from pathlib import Path

import numpy as np
from scipy.spatial import Delaunay

from engine.flow.analytic import Uniform
from engine.flow.demo_ocean import Mesh, write_fort64


def box_mesh(lat0: float, lon0: float, half_deg: float = 0.6, n: int = 25) -> Mesh:
    """A jittered triangular mesh over a square around (lat0, lon0)."""
    rng = np.random.default_rng(11)
    g = np.linspace(-half_deg, half_deg, n)
    lon, lat = np.meshgrid(lon0 + g, lat0 + g)
    lon, lat = lon.ravel(), lat.ravel()
    inner = (np.abs(lon - lon0) < half_deg) & (np.abs(lat - lat0) < half_deg)
    lon[inner] += rng.uniform(-0.3, 0.3, inner.sum()) * (g[1] - g[0])
    lat[inner] += rng.uniform(-0.3, 0.3, inner.sum()) * (g[1] - g[0])
    tri = Delaunay(np.column_stack([lon, lat])).simplices
    return Mesh(lon, lat, tri.astype(np.int64), np.zeros(lon.size))


def write_cycle(path: Path, mesh: Mesh, start: datetime, hours: float, u: float, v: float,
                step_s: float = 1800.0) -> Path:
    write_fort64(path, mesh, Uniform(u, v), start, hours, step_s=step_s)
    return path


def overwrite(path: Path, *, velocity=None, attributes: dict | None = None, drop=()) -> Path:
    """Edit a written forecast file in place, as a broken model run would have written it: every
    u-vel/v-vel value set to `velocity` (raw: no fill masking), global `attributes` set, and the
    velocities' attributes named in `drop` removed (an unmarked fill value)."""
    import netCDF4

    with netCDF4.Dataset(str(path), "a") as ds:
        for name in ("u-vel", "v-vel"):
            var = ds.variables[name]
            var.set_auto_maskandscale(False)
            if velocity is not None:
                var[:] = np.full(var.shape, velocity)
            for attr in drop:
                if attr in var.ncattrs():
                    var.delncattr(attr)
        for key, value in (attributes or {}).items():
            ds.setncattr(key, value)
    return path
