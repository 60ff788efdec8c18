"""3-D models on fixed depth levels: CMEMS uo/vo, HYCOM/GOFS water_u/water_v, RTOFS u/v on Depth,
MOM6 uo/vo on z_l, met.no ROMS interpolated to z-levels.

The velocities are found by standard_name: eastward/northward_sea_water_velocity are
east and north; sea_water_x/y_velocity (x_/y_sea_water_velocity) are grid-relative,
turned to east/north by the file's `angle` or, without one, by the grid's own
direction (a 1-D lon/lat grid's x is east). Without standard names, uo/vo, water_u/
water_v or u/v are taken as east/north. The vertical axis is the dimension whose
coordinate says it is one (axis Z, positive, standard_name depth/height); its
`positive` says which way it points. The longitudes/latitudes are 1-D axes or 2-D
coordinates (curvilinear grids); 0-360 longitudes are taken to -180..180. The water
depth is the file's sea_floor_depth (`h`) where it has one, else the deepest valid
level ends the column.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from engine.flow.depth_mean import BandMean
from engine.flow.forecast import ForecastError
from engine.flow.ncfile import in_mps, issue_time, open_nc, speed_to_mps, text, variable_by
from engine.flow.ocean_axes import (
    EAST, GRID_X, GRID_Y, NORTH, decoded, grid_angle, horizontal, is_vertical, record_times, rotate,
    stored_angle, time_dimension, vertical_depths, water_depth,
)


def velocity_pair(ds, path: Path):
    """(u, v, grid_relative) or None: the file's 3-D velocity variables, by standard_name first."""
    u = variable_by(ds, standard_names=EAST)
    v = variable_by(ds, standard_names=NORTH)
    if u is not None and v is not None:
        return u, v, False
    u = variable_by(ds, standard_names=GRID_X)
    v = variable_by(ds, standard_names=GRID_Y)
    if u is not None and v is not None:
        return u, v, True
    for east, north in (("uo", "vo"), ("water_u", "water_v"), ("u", "v")):
        if east in ds.variables and north in ds.variables:
            return ds.variables[east], ds.variables[north], False
    return None


def is_zlevel_file(ds) -> bool:
    """Velocities on more than one depth level (one level, HF radar's surface z, is a 2-D grid)."""
    pair = velocity_pair(ds, Path(ds.filepath()))
    if pair is None or pair[0].ndim != 4 or text(pair[0], "standard_name").startswith("surface_"):
        return False
    dim = pair[0].dimensions[1]
    return len(ds.dimensions[dim]) > 1 and is_vertical(ds, dim) and text(ds.variables[dim], "standard_name") not in (
        "ocean_s_coordinate_g1", "ocean_s_coordinate_g2", "ocean_s_coordinate")


class ZLevelFile:
    """One file: its grid, records and the depth-averaged (east, north) current of a record."""

    kind = "z-level model"

    def __init__(self, path: Path):
        self.path = path = Path(path)
        self.ds = ds = open_nc(path)
        try:
            pair = velocity_pair(ds, path)
            if pair is None:
                raise ForecastError(f"{path}: no 3-D velocity variables (eastward/northward_sea_water_velocity, "
                                    "sea_water_x/y_velocity, uo/vo, water_u/water_v, u/v)")
            self.u, self.v, grid_relative = pair
            if self.u.dimensions != self.v.dimensions or self.u.ndim != 4:
                raise ForecastError(f"{path}: {self.u.name} and {self.v.name} are not both on (time, depth, y, x)")
            self.time_dim = time_dimension(ds, self.u, path)
            dims = [d for d in self.u.dimensions if d != self.time_dim]
            if self.u.dimensions[0] != self.time_dim or not is_vertical(ds, dims[0]):
                raise ForecastError(f"{path}: {self.u.name}{self.u.dimensions}: expected (time, depth, y, x)")
            self.z_dim, self.y_dim, self.x_dim = dims
            self.depths = vertical_depths(ds.variables[self.z_dim], path)
            self.lon, self.lat, self.layout = horizontal(ds, self.u, self.y_dim, self.x_dim, path)
            self.angle = None
            if grid_relative and self.layout == "curvilinear":
                self.angle = stored_angle(ds, (self.y_dim, self.x_dim), path)
                if self.angle is None:
                    self.angle = grid_angle(self.lon, self.lat)
            self.water_depth = water_depth(ds, (self.y_dim, self.x_dim))
            self.times_s = record_times(ds, self.time_dim, path)
            if self.times_s.size == 0:
                raise ForecastError(f"{path}: no time records")
            self.issued_s = issue_time(ds, self.times_s)
            self.scale = speed_to_mps(self.u, path), speed_to_mps(self.v, path)
            self.flip_x = self.flip_y = False
            if self.layout == "grid":
                for name, a in (("longitude", self.lon), ("latitude", self.lat)):
                    if a.size > 1 and not (np.all(np.diff(a) > 0) or np.all(np.diff(a) < 0)):
                        raise ForecastError(f"{path}: the {name} axis is not monotonic (a grid across the "
                                            "antimeridian is not read yet)")
                self.flip_x = self.lon.size > 1 and self.lon[0] > self.lon[-1]
                self.flip_y = self.lat.size > 1 and self.lat[0] > self.lat[-1]
                self.lon = self.lon[::-1] if self.flip_x else self.lon
                self.lat = self.lat[::-1] if self.flip_y else self.lat
                if self.water_depth is not None:
                    self.water_depth = self._oriented(self.water_depth)
            self.rows, self.cols = slice(None), slice(None)
            self._means = None    # the band's weights, kept while the valid levels stay the same
        except Exception:
            ds.close()
            raise

    def _oriented(self, a):
        return a[..., ::-1 if self.flip_y else 1, ::-1 if self.flip_x else 1]

    def crop(self, rows: slice, cols: slice) -> None:
        """Read only these rows and columns (of the oriented grid) from now on."""
        self.rows, self.cols = rows, cols
        self._means = None

    def _file_index(self, sel: slice, size: int, flipped: bool) -> slice:
        start, stop, _ = sel.indices(size)
        return slice(size - stop, size - start) if flipped else slice(start, stop)

    def levels(self, k: int):
        """The record's level values (K, rows, cols) of u and v in m/s, oriented and cropped."""
        ny, nx = self.u.shape[2], self.u.shape[3]
        if self.layout == "grid":
            rows, cols = self._file_index(self.rows, ny, self.flip_y), self._file_index(self.cols, nx, self.flip_x)
        else:
            rows, cols = self.rows, self.cols
        out = []
        for var, scale in ((self.u, self.scale[0]), (self.v, self.scale[1])):
            a = in_mps(decoded(var, (k, slice(None), rows, cols)), scale)
            out.append(self._oriented(a) if self.layout == "grid" else a)
        return out

    def frame(self, k: int, top: float, bottom: float):
        """The depth-averaged east and north current of record k, (rows, cols) each."""
        u, v = self.levels(k)
        shape = u.shape[1:]
        if self._means is None or self._means[0] != (top, bottom):
            h = None if self.water_depth is None else self.water_depth[self.rows, self.cols].ravel()
            self._means = (top, bottom), BandMean(self.depths, top, bottom, h), BandMean(self.depths, top, bottom, h)
        # the record's level values were read for this mean alone: it may zero their gaps in place
        ub = self._means[1](u.reshape(u.shape[0], -1), overwrite=True).reshape(shape)
        vb = self._means[2](v.reshape(v.shape[0], -1), overwrite=True).reshape(shape)
        if self.angle is not None:
            ub, vb = rotate(ub, vb, self.angle[self.rows, self.cols])
        return ub, vb

    def profile(self, k: int, row: int, col: int):
        """(depths, east, north) of one column's levels at record k (grid indices of the cropped grid)."""
        u, v = self.levels(k)
        pu, pv = u[:, row, col], v[:, row, col]
        if self.angle is not None:
            pu, pv = rotate(pu, pv, self.angle[self.rows, self.cols][row, col])
        return self.depths, pu, pv

