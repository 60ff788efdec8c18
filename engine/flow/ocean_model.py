"""3-D ocean models as the current a glider feels: averaged over the depths it flies (engine.flow.depth_mean).

`read_ocean_model(paths, region, depth_m=(TOP, BOTTOM))` reads z-level grids (CMEMS,
HYCOM/GOFS, RTOFS, MOM6, met.no's z-level ROMS: engine.flow.ocean_zlevel), ROMS on
s-levels (engine.flow.ocean_roms) and FVCOM on sigma layers (engine.flow.ocean_fvcom),
told apart by their metadata, and gives a FlowField of the band's depth-averaged
east/north current. It is the same field as a 2-D forecast's, so GliADCIRC, the
planners, the flow comparison and `genios flow sample` use it unchanged:
- a regular lon/lat grid is a GridForecast (bilinear), a curvilinear grid (2-D
  lon/lat: ROMS, polar-stereographic products) a MeshForecast on its cells cut in two
  triangles (barycentric: exact at the grid points), FVCOM a MeshForecast on its own
  triangles holding each element's value (exact anywhere in the element);
- each record is depth-averaged once, when first needed, over the cropped region,
  vectorised over its columns, and kept in the FrameCache: a plan's thousands of
  lookups then cost what they cost on a 2-D forecast;
- several files are forecast cycles joined in time (the newest issued wins).
`field.profile(lat, lon, t)` gives the level values of the nearest column at the
nearest record, for a pilot comparing them with the glider (`genios flow sample --profile`).
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from engine.flow.adcirc import Region
from engine.flow.forecast import Cycle, Forecast, ForecastError, Timeline
from engine.flow.grid import GridForecast, _window
from engine.flow.ncfile import open_cycles, open_nc
from engine.flow.ocean_fvcom import FvcomFile, is_fvcom_file
from engine.flow.ocean_roms import RomsFile, is_roms_file
from engine.flow.ocean_zlevel import ZLevelFile, is_zlevel_file
from engine.flow.unstructured import DEFAULT_MAX_FRAMES, MeshForecast

# Without a glider's dive depths (`genios flow sample` on a file): the Rutgers Glider Guidance System's
# band, 0 to 1000 m, cut by the local water depth.
DEFAULT_BAND_M = (0.0, 1000.0)


def model_kind(ds) -> str | None:
    """"fvcom", "roms" or "zlevel" for a 3-D ocean-model file; None for anything else."""
    if is_fvcom_file(ds):
        return "fvcom"
    if is_roms_file(ds):
        return "roms"
    if is_zlevel_file(ds):
        return "zlevel"
    return None


def _open(path: Path):
    ds = open_nc(path)
    try:
        kind = model_kind(ds)
    finally:
        ds.close()
    if kind is None:
        raise ForecastError(f"{path}: not a 3-D ocean model GENIoS reads (no velocity on z-levels with a "
                            "vertical axis, no ROMS s-coordinate, no FVCOM sigma layers)")
    return {"fvcom": FvcomFile, "roms": RomsFile, "zlevel": ZLevelFile}[kind](path)


@dataclass(frozen=True)
class Profile:
    """One column's level values: depths below the surface (m), east and north (m/s), where and when."""

    lat: float
    lon: float
    time_s: float
    depths_m: np.ndarray
    u: np.ndarray
    v: np.ndarray


def read_ocean_model(paths: Sequence[Path | str], region: Region | None = None, *,
                     depth_m: tuple[float, float] = DEFAULT_BAND_M, max_frames: int = DEFAULT_MAX_FRAMES):
    """The band-averaged current of one or more 3-D model files (cycles on one grid), cropped to `region`."""
    paths = [Path(p) for p in paths]
    if not paths:
        raise ForecastError("no ocean-model files given")
    top, bottom = float(depth_m[0]), float(depth_m[1])
    if not (0 <= top <= bottom):
        raise ForecastError(f"depth band {top:g}..{bottom:g} m: give TOP,BOTTOM with 0 <= TOP <= BOTTOM")
    files = open_cycles(paths, _open, "grid")
    try:
        first = files[0]
        if any(type(f) is not type(first) for f in files):
            raise ForecastError(f"{paths[0]}: the files are not all of one model")
        if first.layout == "grid":
            crop_grid(files, region)
        elif first.layout == "curvilinear":
            crop_curvilinear(files, region)
        else:
            crop_elements(files, region)
    except Exception:
        for f in files:
            f.ds.close()
        raise
    timeline = Timeline([Cycle(str(f.path), f.issued_s, f.times_s) for f in files])

    def read_frame(j: int):
        f = files[int(timeline.cycle[j])]
        return f.frame(int(timeline.index[j]), top, bottom)

    newest = max(files, key=lambda f: f.issued_s)
    more = f" (+{len(files) - 1} older)" if len(files) > 1 else ""
    forecast = Forecast(source=f"{first.kind} {newest.path.name}{more}, mean over {top:g}-{bottom:g} m",
                        issued_s=newest.issued_s, valid_from_s=timeline.start_s, valid_until_s=timeline.end_s,
                        files=tuple(str(f.path) for f in files))

    def on_close():
        for f in files:
            f.ds.close()
    if first.layout == "grid":
        field = GridForecast(first.lon[first.cols], first.lat[first.rows], timeline, read_frame, forecast,
                             max_frames=max_frames, on_close=on_close)
    elif first.layout == "curvilinear":
        lon, lat = first.lon[first.rows, first.cols], first.lat[first.rows, first.cols]
        field = MeshForecast(lon.ravel(), lat.ravel(), cell_triangles(lon, lat), timeline,
                             lambda j: tuple(a.ravel() for a in read_frame(j)), forecast,
                             max_frames=max_frames, on_close=on_close)
    else:
        nodes = first.nodes[first.elements]
        field = MeshForecast(first.node_lon[nodes].ravel(), first.node_lat[nodes].ravel(),
                             np.arange(nodes.size).reshape(-1, 3), timeline,
                             lambda j: tuple(np.repeat(a, 3) for a in read_frame(j)), forecast,
                             max_frames=max_frames, on_close=on_close)
    field.band_m = (top, bottom)
    field.model_kind = first.kind
    field.profile = lambda lat, lon, t: _profile(files, timeline, field, first, lat, lon, t)
    return field


def crop_grid(files, region) -> None:
    first = files[0]
    rows, cols = slice(0, first.lat.size), slice(0, first.lon.size)
    if region is not None:
        lat_min, lat_max, lon_min, lon_max = region
        rows, cols = _window(first.lat, lat_min, lat_max), _window(first.lon, lon_min, lon_max)
        lon, lat = first.lon, first.lat
        if lon[cols.start] > lon_max or lon[cols.stop - 1] < lon_min or lat[rows.start] > lat_max or \
                lat[rows.stop - 1] < lat_min:
            raise ForecastError(f"{first.path}: the grid does not reach the region lat {lat_min:g}..{lat_max:g}, "
                                f"lon {lon_min:g}..{lon_max:g}")
    for f in files:
        f.crop(rows, cols)


def crop_curvilinear(files, region) -> None:
    first = files[0]
    ny, nx = first.lon.shape
    rows, cols = slice(0, ny), slice(0, nx)
    if region is not None:
        lat_min, lat_max, lon_min, lon_max = region
        inside = (first.lat >= lat_min) & (first.lat <= lat_max) & (first.lon >= lon_min) & (first.lon <= lon_max)
        if not inside.any():
            raise ForecastError(f"{first.path}: the grid does not reach the region lat {lat_min:g}..{lat_max:g}, "
                                f"lon {lon_min:g}..{lon_max:g}")
        r, c = np.nonzero(inside)
        rows = slice(max(r.min() - 1, 0), min(r.max() + 2, ny))
        cols = slice(max(c.min() - 1, 0), min(c.max() + 2, nx))
    for f in files:
        f.crop(rows, cols)


def crop_elements(files, region) -> None:
    first = files[0]
    elements = np.arange(first.nodes.shape[0])
    if region is not None:
        lat_min, lat_max, lon_min, lon_max = region
        lon, lat = first.node_lon[first.nodes], first.node_lat[first.nodes]
        keep = ((lat >= lat_min) & (lat <= lat_max) & (lon >= lon_min) & (lon <= lon_max)).any(axis=1)
        if not keep.any():
            raise ForecastError(f"{first.path}: the mesh does not reach the region lat {lat_min:g}..{lat_max:g}, "
                                f"lon {lon_min:g}..{lon_max:g}")
        elements = np.flatnonzero(keep)
    for f in files:
        f.crop(elements)


def cell_triangles(lon: np.ndarray, lat: np.ndarray) -> np.ndarray:
    """Each cell of a curvilinear grid (nodes numbered row by row) as two triangles; cells with a corner
    off the map or across the antimeridian are left out."""
    ny, nx = lon.shape
    idx = np.arange(ny * nx).reshape(ny, nx)
    a, b = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel()
    c, d = idx[1:, :-1].ravel(), idx[1:, 1:].ravel()
    tri = np.concatenate([np.stack([a, b, d], axis=1), np.stack([a, d, c], axis=1)])
    x, y = lon.ravel()[tri], lat.ravel()[tri]
    ok = np.isfinite(x).all(axis=1) & np.isfinite(y).all(axis=1) & (np.ptp(x, axis=1) < 180.0)
    return tri[ok]


def _profile(files, timeline, field, first, lat, lon, t) -> Profile | None:
    """The level values of the column nearest (lat, lon) at the record nearest t; None off the model."""
    j = int(np.argmin(np.abs(timeline.times_s - float(t))))
    f = files[int(timeline.cycle[j])]
    k = int(timeline.index[j])
    lon = float(((lon + 180.0) % 360.0) - 180.0)
    if first.layout == "grid":
        glon, glat = first.lon[first.cols], first.lat[first.rows]
        if not (glon[0] <= lon <= glon[-1] and glat[0] <= lat <= glat[-1]):
            return None
        row, col = int(np.argmin(np.abs(glat - lat))), int(np.argmin(np.abs(glon - lon)))
        depths, u, v = f.profile(k, row, col)
        at = (float(glat[row]), float(glon[col]))
    elif first.layout == "curvilinear":
        if not field.locator.locate(np.array([lon]), np.array([lat])).found[0]:
            return None
        glon, glat = first.lon[first.rows, first.cols], first.lat[first.rows, first.cols]
        d2 = (glat - lat) ** 2 + ((glon - lon) * np.cos(np.radians(lat))) ** 2
        row, col = np.unravel_index(int(np.nanargmin(d2)), d2.shape)
        depths, u, v = f.profile(k, int(row), int(col))
        at = (float(glat[row, col]), float(glon[row, col]))
    else:
        loc = field.locator.locate(np.array([lon]), np.array([lat]))
        if not loc.found[0]:
            return None
        element = int(loc.triangle[0])
        depths, u, v = f.profile(k, element)
        nodes = first.nodes[first.elements[element]]
        at = (float(first.node_lat[nodes].mean()), float(first.node_lon[nodes].mean()))
    order = np.argsort(depths)
    return Profile(at[0], at[1], float(timeline.times_s[j]), np.asarray(depths)[order], np.asarray(u)[order],
                   np.asarray(v)[order])
