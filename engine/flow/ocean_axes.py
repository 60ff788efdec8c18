"""What a 3-D ocean-model file's metadata says: its time, vertical and horizontal axes, grid rotation.

Everything is read from CF attributes (standard_name, units, positive, axis,
formula_terms, coordinates), names only as a last resort; what is not understood is
refused in one line (a ForecastError naming the file and the variable).
"""
from __future__ import annotations

import re
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from engine.flow.forecast import ForecastError
from engine.flow.ncfile import decode, read_raw, text, time_axis

LENGTH_UNITS = {"m": 1.0, "meter": 1.0, "meters": 1.0, "metre": 1.0, "metres": 1.0, "cm": 0.01, "km": 1000.0}
DOWN_NAMES = ("depth", "depth_below_sea_surface")
UP_NAMES = ("altitude", "height", "height_above_mean_sea_level", "height_above_reference_ellipsoid")
S_COORDINATES = ("ocean_s_coordinate_g1", "ocean_s_coordinate_g2", "ocean_s_coordinate")
SIGMA_COORDINATES = ("ocean_sigma_coordinate", "ocean_sigma/general_coordinate")
WATER_DEPTH = ("sea_floor_depth_below_sea_level", "sea_floor_depth_below_geoid", "sea_floor_depth",
               "model_sea_floor_depth_below_sea_level", "sea_floor_depth_below_mean_sea_level")
EAST = ("eastward_sea_water_velocity", "eastward_water_velocity")
NORTH = ("northward_sea_water_velocity", "northward_water_velocity")
GRID_X = ("sea_water_x_velocity", "x_sea_water_velocity", "sea_water_x_velocity_at_u_location")
GRID_Y = ("sea_water_y_velocity", "y_sea_water_velocity", "sea_water_y_velocity_at_v_location")


def decoded(var, index=slice(None)) -> np.ndarray:
    """A variable's values, CF-decoded (fills NaN, scale and offset applied), in the array just read."""
    return decode(var, read_raw(var, index), owned=True)


def packed_scalar(ds, name: str, path: Path) -> float:
    """A scalar parameter (met.no packs even these as int16 with an add_offset)."""
    var = ds.variables.get(name)
    if var is None:
        raise ForecastError(f"{path}: no {name} (needed for the s-level depths)")
    value = np.asarray(decoded(var), dtype=float).ravel()
    if value.size != 1 or not np.isfinite(value[0]):
        raise ForecastError(f"{path}: {name} is not one number")
    return float(value[0])


def is_time(var) -> bool:
    return text(var, "standard_name") == "time" or text(var, "axis").upper() == "T" or \
        bool(re.match(r"^\s*\w+\s+since\s+", text(var, "units"), re.IGNORECASE))


def time_dimension(ds, var, path: Path) -> str:
    for d in var.dimensions:
        if d in ds.variables and is_time(ds.variables[d]):
            return d
    for d in var.dimensions:   # ROMS: ocean_time has units "seconds since ..." (is_time) ; else a dim named time
        if d.lower() in ("time", "ocean_time", "mt"):
            return d
    raise ForecastError(f"{path}: {var.name} has no time dimension (no coordinate with units '<unit> since <date>')")


def record_times(ds, dim: str, path: Path) -> np.ndarray:
    """The records' times; FVCOM's float32 days are read from its `Times` strings, to the second."""
    var = ds.variables.get(dim)
    times_var = ds.variables.get("Times")
    if times_var is not None and times_var.dimensions and times_var.dimensions[0] == dim and times_var.ndim == 2:
        try:
            rows = read_raw(times_var)
            stamps = [b"".join(r).decode().strip() if rows.dtype.kind == "S" else str(r) for r in rows]
            times = np.array([datetime.fromisoformat(s.replace("Z", "")).replace(tzinfo=timezone.utc).timestamp()
                              for s in stamps])
            if times.size < 2 or np.all(np.diff(times) > 0):
                return times
        except (ValueError, UnicodeDecodeError):
            pass
    if var is None:
        raise ForecastError(f"{path}: no time coordinate {dim}")
    return time_axis(ds, dim, path)


def vertical_depths(var, path: Path) -> np.ndarray:
    """A z-level axis as depths below the surface (m, positive down), from its units and `positive`."""
    units = text(var, "units").lower()
    if units not in LENGTH_UNITS:
        raise ForecastError(f"{path}: the vertical axis {var.name} has units {text(var, 'units')!r}, not a length "
                            "(m)")
    sn = text(var, "standard_name").lower()
    positive = text(var, "positive").lower()
    if positive not in ("up", "down", ""):
        raise ForecastError(f"{path}: {var.name} has positive={positive!r}: neither up nor down")
    if not positive:
        positive = "down" if sn in DOWN_NAMES else "up" if sn in UP_NAMES else ""
    if not positive:
        raise ForecastError(f"{path}: cannot tell which way the vertical axis {var.name} points (no positive "
                            "attribute, no standard_name depth or height)")
    z = read_raw(var).astype(float).ravel() * LENGTH_UNITS[units]
    if not np.all(np.isfinite(z)):
        raise ForecastError(f"{path}: the vertical axis {var.name} has values that are not numbers")
    return z if positive == "down" else -z


def is_vertical(ds, dim: str) -> bool:
    var = ds.variables.get(dim)
    if var is None:
        return False
    sn = text(var, "standard_name").lower()
    return (text(var, "axis").upper() == "Z" or text(var, "positive").lower() in ("up", "down")
            or sn in DOWN_NAMES + UP_NAMES + S_COORDINATES + SIGMA_COORDINATES)


def is_lon(var) -> bool:
    return text(var, "standard_name") == "longitude" or text(var, "units").lower() in (
        "degrees_east", "degree_east", "degrees_e", "degree_e")


def is_lat(var) -> bool:
    return text(var, "standard_name") == "latitude" or text(var, "units").lower() in (
        "degrees_north", "degree_north", "degrees_n", "degree_n")


def horizontal(ds, var, ydim: str, xdim: str, path: Path):
    """(lon, lat, kind): 1-D axes ("grid") or 2-D arrays on (ydim, xdim) ("curvilinear"), lon in -180..180."""
    vy, vx = ds.variables.get(ydim), ds.variables.get(xdim)
    if vx is not None and vy is not None and vx.ndim == 1 and vy.ndim == 1 and is_lon(vx) and is_lat(vy):
        return _wrap(decoded(vx)), decoded(vy).astype(float), "grid"
    named = text(var, "coordinates").split()
    candidates = [ds.variables[n] for n in named if n in ds.variables] + list(ds.variables.values())
    lon = next((c for c in candidates if c.dimensions == (ydim, xdim) and is_lon(c)), None)
    lat = next((c for c in candidates if c.dimensions == (ydim, xdim) and is_lat(c)), None)
    if lon is None or lat is None:
        raise ForecastError(f"{path}: {var.name} is on ({ydim}, {xdim}), but no longitude/latitude is given there "
                            "(no 1-D axes, no 2-D coordinates with standard_name longitude/latitude)")
    return _wrap(decoded(lon)), decoded(lat).astype(float), "curvilinear"


def _wrap(lon) -> np.ndarray:
    lon = np.asarray(lon, dtype=float)
    return np.where(lon > 180.0, lon - 360.0, lon)


def grid_angle(lon: np.ndarray, lat: np.ndarray) -> np.ndarray:
    """The angle (radians, counterclockwise) from east to the grid's x axis (increasing column), from the
    grid itself: what a model that stores grid-relative u/v but no angle (met.no's z-level ROMS) implies."""
    dlon = np.gradient(np.unwrap(np.radians(lon), axis=1), axis=1)
    dlat = np.gradient(np.radians(lat), axis=1)
    return np.arctan2(dlat, dlon * np.cos(np.radians(lat)))


def rotate(u, v, angle):
    """Grid-relative (u along x, v along y) -> east, north, the x axis `angle` radians from east."""
    c, s = np.cos(angle), np.sin(angle)
    return u * c - v * s, u * s + v * c


def stored_angle(ds, dims, path: Path):
    """A ROMS-style `angle` (x axis from east) on `dims`, in radians; None when the file has none."""
    for var in ds.variables.values():
        if var.dimensions != tuple(dims):
            continue
        long_name = text(var, "long_name").lower()
        if var.name == "angle" or ("angle" in long_name and "east" in long_name):
            units = text(var, "units").lower()
            a = decoded(var).astype(float)
            if units.startswith("deg"):
                return np.radians(a)
            if units not in ("radians", "radian", "rad", ""):
                raise ForecastError(f"{path}: {var.name} has units {units!r}, not radians or degrees")
            return a
    return None


def water_depth(ds, dims) -> np.ndarray | None:
    """The sea floor's depth on `dims` (m), when the file gives it (`h`, standard_name sea_floor_depth...)."""
    for var in ds.variables.values():
        if var.dimensions == tuple(dims) and text(var, "standard_name").lower() in WATER_DEPTH:
            return decoded(var).astype(float) * LENGTH_UNITS.get(text(var, "units").lower(), 1.0)
    return None
