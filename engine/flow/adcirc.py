"""ADCIRC depth-averaged currents from netCDF: native fort.64.nc, hotstarts, UGRID post-processed files.

What is read, and how it is found (docs/navigation.md section 4):

- The mesh, from its metadata, not from names: the variable with `cf_role =
  mesh_topology` names the node coordinates and the `face_node_connectivity`
  (ADCIRC's `x y` / `element`, REMO's `longitude latitude` / `element`). The
  connectivity's `start_index` says 1- or 0-based (ADCIRC writes 1); without it,
  a maximum equal to the node count means 1-based.
- Geographic meshes only: a Cartesian one (ICS=1 in the fort.15 parameters ADCIRC
  copies into the file, or x/y in ft or m) is refused, and says so.
- The velocities: the (time, node) variables whose standard_name says east/north
  (`eastward_water_velocity`, `barotropic_eastward_sea_water_velocity`, ...), else
  ADCIRC's own `u-vel`/`v-vel`; units from their attributes. `_FillValue` and
  `dry_Value` (-99999) are dry nodes, and so is `nodecode = 0` in a hotstart.
- The time: seconds since `base_date` (or whatever CF units the file states). A
  hotstart (fort.67/68.nc) holds one record; a header with no records (the time
  dimension is empty) is refused.

The mesh is cropped to the deployment region before anything is indexed: the
triangles whose bounding box meets the region, and their nodes. Records are read
lazily, one (time, node) row at a time, through the field's FrameCache.

Several files (forecast cycles on the same mesh) join on one time axis, the newest
issued winning where they overlap (engine.flow.forecast.Timeline).
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from engine.flow.forecast import ForecastError, Timeline
from engine.flow.ncfile import (
    attr, decode, in_mps, issue_time, open_nc, read_cycles, read_raw, speed_to_mps, text, time_axis, variable_by,
)
from engine.flow.unstructured import DEFAULT_MAX_FRAMES, MeshForecast

EAST = ("eastward_water_velocity", "barotropic_eastward_sea_water_velocity", "eastward_sea_water_velocity",
        "sea_water_x_velocity_depth_averaged", "u_velocity", "x_water_velocity_depth_averaged")
NORTH = ("northward_water_velocity", "barotropic_northward_sea_water_velocity", "northward_sea_water_velocity",
         "sea_water_y_velocity_depth_averaged", "v_velocity", "y_water_velocity_depth_averaged")

Region = tuple[float, float, float, float]   # lat_min, lat_max, lon_min, lon_max


def is_mesh_file(ds) -> bool:
    """Whether an open file holds an unstructured mesh (UGRID metadata or ADCIRC's element table)."""
    return _mesh_variable(ds) is not None or _connectivity(ds, None) is not None


@dataclass
class _MeshFile:
    path: Path
    ds: object
    lon: np.ndarray          # every node, degrees east in [-180, 180]
    lat: np.ndarray
    triangles: np.ndarray    # 0-based
    times_s: np.ndarray
    issued_s: float
    u_var: object
    v_var: object
    u_scale: float
    v_scale: float
    wet_var: object          # hotstart nodecode (1 wet, 0 dry), or None


def _mesh_variable(ds):
    for var in ds.variables.values():
        if text(var, "cf_role") == "mesh_topology" and int(attr(var, "topology_dimension", 2) or 2) == 2:
            return var
    return None


def _connectivity(ds, mesh):
    if mesh is not None and text(mesh, "face_node_connectivity") in ds.variables:
        return ds.variables[text(mesh, "face_node_connectivity")]
    for var in ds.variables.values():
        if "face_node_connectivity" in (text(var, "cf_role"), text(var, "standard_name")) and var.ndim == 2:
            return var
    return None


def _node_coordinates(ds, mesh, node_dim: str, path: Path):
    names = text(mesh, "node_coordinates").split() if mesh is not None else []
    found = [ds.variables[n] for n in names if n in ds.variables]
    if len(found) < 2:
        found = [v for v in ds.variables.values() if tuple(v.dimensions) == (node_dim,)
                 and text(v, "standard_name") in ("longitude", "latitude", "x_coordinate", "y_coordinate")]
    lon = next((v for v in found if _is_lon(v)), None)
    lat = next((v for v in found if _is_lat(v)), None)
    ics = text(ds, "ics")
    cartesian = ics == "1" or any(text(v, "standard_name") in ("x_coordinate", "y_coordinate")
                                  or text(v, "units").lower() in ("ft", "feet", "m", "meters", "metres", "km")
                                  for v in found)
    if cartesian:
        units = {text(v, "units") for v in found} - {""}
        how = f"ICS={ics}" if ics else "Cartesian coordinates"
        raise ForecastError(f"{path}: a Cartesian mesh ({how}, x/y in {', '.join(sorted(units)) or 'unknown units'}), "
                            "not longitude/latitude: GENIoS navigates on geographic meshes only (ADCIRC ICS=2)")
    if lon is None or lat is None:
        raise ForecastError(f"{path}: the mesh's node coordinates are not longitude and latitude "
                            f"(found {', '.join(v.name for v in found) or 'none'})")
    lon_deg = read_raw(lon).astype(float)
    lat_deg = read_raw(lat).astype(float)
    if not (np.all(np.abs(lat_deg) <= 90) and np.all(np.abs(lon_deg) <= 360)):
        raise ForecastError(f"{path}: node coordinates outside longitude/latitude ranges: not a geographic mesh")
    return np.where(lon_deg > 180.0, lon_deg - 360.0, lon_deg), lat_deg


def _is_lon(var) -> bool:
    return text(var, "standard_name") == "longitude" or text(var, "units").lower() in (
        "degrees_east", "degree_east", "degrees_e", "degree_e")


def _is_lat(var) -> bool:
    return text(var, "standard_name") == "latitude" or text(var, "units").lower() in (
        "degrees_north", "degree_north", "degrees_n", "degree_n")


def _triangles(conn, n_nodes: int, path: Path) -> np.ndarray:
    raw = read_raw(conn)
    if raw.ndim != 2 or 3 not in raw.shape:
        raise ForecastError(f"{path}: {conn.name} is not a table of triangles (shape {raw.shape})")
    tri = raw if raw.shape[1] == 3 else raw.T
    tri = tri.astype(np.int64)
    start = attr(conn, "start_index")
    if start is None:
        start = 1 if tri.size and tri.max() == n_nodes else 0
    tri = tri - int(start)
    if tri.size and (tri.min() < 0 or tri.max() >= n_nodes):
        raise ForecastError(f"{path}: {conn.name} names nodes outside 1..{n_nodes} (start_index {start})")
    return tri


def _open_mesh_file(path: Path) -> _MeshFile:
    ds = open_nc(path)
    try:
        mesh = _mesh_variable(ds)
        conn = _connectivity(ds, mesh)
        if conn is None:
            raise ForecastError(f"{path}: no triangle mesh (no mesh_topology / face_node_connectivity): "
                                "not an ADCIRC file")
        time_name = next((n for n, v in ds.variables.items() if text(v, "standard_name") == "time"
                          or n == "time"), None)
        if time_name is None:
            raise ForecastError(f"{path}: no time variable")
        time_dim = ds.variables[time_name].dimensions[0] if ds.variables[time_name].dimensions else None
        u = variable_by(ds, standard_names=EAST, names=("u-vel", "u", "uvel"))
        v = variable_by(ds, standard_names=NORTH, names=("v-vel", "v", "vvel"))
        if u is None or v is None or u.ndim != 2 or u.dimensions[0] != time_dim or v.dimensions != u.dimensions:
            raise ForecastError(f"{path}: no depth-averaged velocity on the nodes (u-vel/v-vel, or eastward/"
                                "northward velocity by (time, node)): is this a fort.63 elevation file?")
        node_dim = u.dimensions[1]
        lon, lat = _node_coordinates(ds, mesh, node_dim, path)
        triangles = _triangles(conn, lon.size, path)
        times = time_axis(ds, time_name, path) if len(ds.dimensions[time_dim]) else np.zeros(0)
        if times.size == 0:
            raise ForecastError(f"{path}: no time records (the time dimension is empty): "
                                "an output header without data, nothing to navigate on")
        wet = ds.variables.get("nodecode")
        wet = wet if wet is not None and tuple(wet.dimensions) == (time_dim, node_dim) else None
        return _MeshFile(path, ds, lon, lat, triangles, times, issue_time(ds, times), u, v,
                         speed_to_mps(u, path), speed_to_mps(v, path), wet)
    except Exception:
        ds.close()
        raise


def crop(lon, lat, triangles, region: Region | None):
    """(kept node indices, triangles renumbered to them): the triangles whose box meets the region."""
    if region is None:
        return np.arange(lon.size), triangles
    lat_min, lat_max, lon_min, lon_max = region
    tlon, tlat = lon[triangles], lat[triangles]
    meets = ((tlon.max(axis=1) >= lon_min) & (tlon.min(axis=1) <= lon_max)
             & (tlat.max(axis=1) >= lat_min) & (tlat.min(axis=1) <= lat_max))
    kept_tri = triangles[meets]
    keep, renumbered = np.unique(kept_tri, return_inverse=True)
    return keep, renumbered.reshape(kept_tri.shape)


def read_adcirc(paths: Sequence[Path | str], region: Region | None = None, *,
                max_frames: int = DEFAULT_MAX_FRAMES) -> MeshForecast:
    """The forecast in one or more ADCIRC files (forecast cycles on one mesh), cropped to `region`."""
    files, timeline, forecast = read_cycles(
        paths, _open_mesh_file, "mesh", "ADCIRC",
        label=lambda timeline: "ADCIRC hotstart" if timeline.times_s.size == 1 else "ADCIRC")
    first = files[0]
    keep, triangles = crop(first.lon, first.lat, first.triangles, region)
    if keep.size == 0:
        lat_min, lat_max, lon_min, lon_max = region
        raise ForecastError(f"{first.path}: no part of the mesh lies in the region lat {lat_min:g}..{lat_max:g}, "
                            f"lon {lon_min:g}..{lon_max:g}")
    lo, hi = int(keep.min()), int(keep.max()) + 1
    rows = keep - lo

    def read_frame(j: int):
        f = files[int(timeline.cycle[j])]
        k = int(timeline.index[j])
        u = in_mps(decode(f.u_var, read_raw(f.u_var, (k, slice(lo, hi))))[rows], f.u_scale)
        v = in_mps(decode(f.v_var, read_raw(f.v_var, (k, slice(lo, hi))))[rows], f.v_scale)
        if f.wet_var is not None:
            dry = read_raw(f.wet_var, (k, slice(lo, hi)))[rows] == 0
            u[dry] = np.nan
            v[dry] = np.nan
        return u, v

    # the files stay open for lazy reads; the field's close() releases them
    return MeshForecast(first.lon[keep], first.lat[keep], triangles, timeline, read_frame, forecast,
                        max_frames=max_frames, on_close=lambda: [f.ds.close() for f in files])
