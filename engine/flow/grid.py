"""Currents on a regular longitude/latitude grid: HF-radar totals and gridded model output.

CF conventions: the velocity variables are found by standard_name
(`surface_eastward_sea_water_velocity`, `eastward_sea_water_velocity`, ...; else `u`
/ `v`), their units (m/s or cm/s: the two MARACOOS files differ) read from the
attributes, their `_FillValue` and valid range (masked cells: no radar coverage,
land) are no data. Axes are the 1-D coordinate variables with standard_name (or
units) of longitude and latitude; a depth axis of one level (HF radar's z) is
dropped, and more than one is refused (a depth-averaged current is what gliders
fly in; averaging levels is not this reader's job).

`GridForecast` interpolates bilinearly in space and linearly in time. A corner with
zero weight is not read, so a point on a grid point samples to that cell's stored
value even beside a masked cell; a masked corner with any weight is NO_DATA.
"""
from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from engine.flow.adcirc import Region
from engine.flow.analytic import broadcast_points
from engine.flow.base import FlowSample, FlowStatus
from engine.flow.forecast import Forecast, ForecastError, FrameCache, Timeline, interpolated_sample, statuses
from engine.flow.ncfile import (
    decode, in_mps, issue_time, open_nc, read_cycles, read_raw, speed_to_mps, text, time_axis, variable_by,
)
from engine.flow.unstructured import DEFAULT_MAX_FRAMES
from engine.geo import wrap_lon_deg

EAST = ("surface_eastward_sea_water_velocity", "eastward_sea_water_velocity",
        "barotropic_eastward_sea_water_velocity", "sea_water_x_velocity", "eastward_water_velocity")
NORTH = ("surface_northward_sea_water_velocity", "northward_sea_water_velocity",
         "barotropic_northward_sea_water_velocity", "sea_water_y_velocity", "northward_water_velocity")


class GridForecast:
    """FlowField on a regular lon/lat grid (axes increasing) with records on a Timeline."""

    def __init__(self, lon, lat, timeline: Timeline, read_frame, forecast: Forecast, *,
                 max_frames: int = DEFAULT_MAX_FRAMES, on_close=None):
        self.lon = np.asarray(lon, dtype=float)
        self.lat = np.asarray(lat, dtype=float)
        self._steps = even_step(self.lon), even_step(self.lat)
        self.timeline = timeline
        self.frames = FrameCache(read_frame, max_frames)
        self.forecast = forecast
        self._on_close = on_close

    def close(self) -> None:
        if self._on_close is not None:
            on_close, self._on_close = self._on_close, None
            on_close()

    def velocity(self, lat, lon, t) -> FlowSample:
        lat, lon, t = broadcast_points(lat, lon, t)
        shape = lat.shape
        lat, lon, t = lat.ravel(), wrap_lon_deg(lon.ravel()), t.ravel()
        n = lat.size
        i, fx, in_x = _axis_position(self.lon, lon, self._steps[0])
        k, fy, in_y = _axis_position(self.lat, lat, self._steps[1])
        inside = in_x & in_y
        status, j0, j1, w = statuses(self.timeline, t, inside)
        u = np.full(n, np.nan)
        v = np.full(n, np.nan)
        good = np.nonzero(status == FlowStatus.OK)[0]
        if good.size:
            # corners (k, i), (k, i+1), (k+1, i), (k+1, i+1) and their weights
            gi, gk, gx, gy = i[good], k[good], fx[good], fy[good]
            corners = [(gk, gi, (1 - gx) * (1 - gy)), (gk, gi + 1, gx * (1 - gy)),
                       (gk + 1, gi, (1 - gx) * gy), (gk + 1, gi + 1, gx * gy)]
            uu = np.zeros(good.size)
            vv = np.zeros(good.size)
            flats = None
            for tj, tw in ((j0[good], 1.0 - w[good]), (j1[good], w[good])):
                if tj[0] == tj[-1] and np.all(tj == tj[0]):   # one record for all (a step along tracks)
                    if flats is None:     # the corners' places in a record, the same for both records
                        ny, nx = self.lat.size - 1, self.lon.size - 1
                        flats = [(np.minimum(rows, ny) * self.lon.size + np.minimum(cols, nx), cw)
                                 for rows, cols, cw in corners]
                    self._add_record(int(tj[0]), tw, flats, uu, vv)
                    continue
                for frame in np.unique(tj):
                    sel = (tj == frame) & (tw > 0)
                    if not sel.any():
                        continue
                    fu, fv = self.frames.get(int(frame))
                    for rows, cols, cw in corners:
                        use = sel & (cw > 0)
                        r = np.minimum(rows[use], self.lat.size - 1)
                        c = np.minimum(cols[use], self.lon.size - 1)
                        uu[use] += tw[use] * cw[use] * fu[r, c]
                        vv[use] += tw[use] * cw[use] * fv[r, c]
            return interpolated_sample(u, v, status, good, uu, vv, shape, self.forecast)
        return FlowSample(u=u.reshape(shape), v=v.reshape(shape), status=status.reshape(shape),
                          forecast=self.forecast)


    def _add_record(self, frame: int, tw, flats, uu, vv) -> None:
        """uu, vv += tw x the record's bilinear blend, every point on this record (`flats`: each corner's index
        in the flattened record and its weight): a corner with zero weight adds nothing, even where its value
        is NaN (masked)."""
        if not np.any(tw > 0):
            return
        fu, fv = self.frames.get(frame)
        fu, fv = fu.ravel(), fv.ravel()
        for flat, cw in flats:
            weight = tw * cw
            unused = weight <= 0
            for values, total in ((fu, uu), (fv, vv)):
                term = values.take(flat)
                term *= weight
                term[unused] = 0.0
                total += term


def _axis_position(axis: np.ndarray, x: np.ndarray, step: float | None = None):
    """(cell index, fraction in [0, 1], inside) of values on an increasing axis (`step`: even_step(axis))."""
    if axis.size == 1:
        inside = x == axis[0]
        return np.zeros(x.shape, dtype=np.int64), np.zeros(x.shape), inside
    inside = (x >= axis[0]) & (x <= axis[-1])
    i = _cell(axis, x, step)
    f = np.clip((x - axis[i]) / (axis[i + 1] - axis[i]), 0.0, 1.0)
    # past the last point's cell the fraction is exactly 1 (or 0 on the point itself)
    return i, np.where(inside, f, 0.0), inside


def even_step(axis: np.ndarray) -> float | None:
    """The spacing of an evenly spaced increasing axis (model and radar grids); None for any other."""
    n = axis.size
    if n < 3:
        return None
    step = float(axis[-1] - axis[0]) / (n - 1)
    # within a quarter step of the straight line: division then lands within one point of the cell
    off = np.abs(axis - (axis[0] + step * np.arange(n)))
    return step if step > 0 and np.all(np.diff(axis) > 0) and off.max() < 0.25 * step else None


def _cell(axis: np.ndarray, x: np.ndarray, step: float | None) -> np.ndarray:
    """The last grid point at or before each x, kept within the cells: searchsorted(right) - 1 clipped to
    0..n-2. On an evenly spaced axis it is worked out by division and corrected by one point either way where
    rounding put it off, at a third of a binary search's cost on random points."""
    n = axis.size
    if step is None:
        return np.clip(np.searchsorted(axis, x, side="right") - 1, 0, n - 2)
    guess = (x - axis[0]) / step
    i = np.fmin(np.fmax(guess, 0.0, out=guess), n - 2, out=guess).astype(np.int64)   # fmax: NaN -> 0
    i -= (axis.take(i) > x) & (i > 0)
    i += (axis.take(i + 1) <= x) & (i < n - 2)
    return i


def is_grid_file(ds) -> bool:
    return _axes(ds) is not None


def _axes(ds):
    def axis(kind, units):
        for name, var in ds.variables.items():
            if var.ndim == 1 and var.dimensions[0] == name and (
                    text(var, "standard_name") == kind or text(var, "units").lower() in units):
                return var
        return None
    lon = axis("longitude", ("degrees_east", "degree_east", "degrees_e"))
    lat = axis("latitude", ("degrees_north", "degree_north", "degrees_n"))
    return (lon, lat) if lon is not None and lat is not None else None


class _GridFile:
    def __init__(self, path: Path):
        self.path = path
        self.ds = ds = open_nc(path)
        try:
            axes = _axes(ds)
            if axes is None:
                raise ForecastError(f"{path}: no longitude/latitude axes: not a regular grid")
            lon_var, lat_var = axes
            self.u = variable_by(ds, standard_names=EAST, names=("u", "water_u", "uo"))
            self.v = variable_by(ds, standard_names=NORTH, names=("v", "water_v", "vo"))
            if self.u is None or self.v is None or self.u.dimensions != self.v.dimensions:
                raise ForecastError(f"{path}: no eastward/northward velocity variables on the grid")
            dims = self.u.dimensions
            if lon_var.name not in dims or lat_var.name not in dims:
                raise ForecastError(f"{path}: {self.u.name} is not on the {lon_var.name}/{lat_var.name} grid")
            time_name = next((d for d in dims if d in ds.variables and text(ds.variables[d], "standard_name")
                              == "time" or d == "time"), None)
            if time_name is None:
                raise ForecastError(f"{path}: {self.u.name} has no time dimension")
            for d in dims:
                if d not in (time_name, lon_var.name, lat_var.name) and len(ds.dimensions[d]) != 1:
                    raise ForecastError(f"{path}: {self.u.name} has {len(ds.dimensions[d])} levels of {d}: "
                                        "a grid is one level (surface or depth-averaged); a 3-D model is flow type "
                                        "ocean_model, averaged over the glider's depths")
            if len(ds.dimensions[time_name]) == 0:
                raise ForecastError(f"{path}: no time records (the time dimension is empty)")
            self.dims = dims
            self.time_name, self.lon_name, self.lat_name = time_name, lon_var.name, lat_var.name
            lon = read_raw(lon_var).astype(float)
            self.lon = np.where(lon > 180.0, lon - 360.0, lon)
            self.lat = read_raw(lat_var).astype(float)
            for name, a in (("longitude", self.lon), ("latitude", self.lat)):
                if a.size > 1 and not (np.all(np.diff(a) > 0) or np.all(np.diff(a) < 0)):
                    raise ForecastError(f"{path}: the {name} axis is not monotonic")
            self.times_s = time_axis(ds, time_name, path)
            self.issued_s = issue_time(ds, self.times_s)
            self.u_scale, self.v_scale = speed_to_mps(self.u, path), speed_to_mps(self.v, path)
        except Exception:
            ds.close()
            raise

    def frame(self, k: int, lat_sel: slice, lon_sel: slice, flip_lat: bool, flip_lon: bool):
        index = tuple(k if d == self.time_name else lat_sel if d == self.lat_name else lon_sel if d == self.lon_name
                      else 0 for d in self.dims)
        kept = [d for d in self.dims if d in (self.lat_name, self.lon_name)]
        out = []
        for var, scale in ((self.u, self.u_scale), (self.v, self.v_scale)):
            a = in_mps(decode(var, read_raw(var, index)), scale)
            if kept[0] == self.lon_name:
                a = a.T
            if flip_lat:
                a = a[::-1, :]
            if flip_lon:
                a = a[:, ::-1]
            out.append(np.ascontiguousarray(a))
        return out[0], out[1]


def _window(axis: np.ndarray, lo: float, hi: float) -> slice:
    """The index range of an increasing axis covering [lo, hi], one point beyond either end."""
    a = int(np.clip(np.searchsorted(axis, lo, side="right") - 1, 0, axis.size - 1))
    b = int(np.clip(np.searchsorted(axis, hi, side="left") + 1, 1, axis.size))
    return slice(a, max(b, a + 1))


def read_grid(paths: Sequence[Path | str], region: Region | None = None, *,
              max_frames: int = DEFAULT_MAX_FRAMES) -> GridForecast:
    """The currents of one or more grid files (cycles on one grid), cropped to `region`."""
    files, timeline, forecast = read_cycles(paths, _GridFile, "grid", "grid")
    first = files[0]
    flip_lon, flip_lat = first.lon.size > 1 and first.lon[0] > first.lon[-1], \
        first.lat.size > 1 and first.lat[0] > first.lat[-1]
    lon = first.lon[::-1] if flip_lon else first.lon
    lat = first.lat[::-1] if flip_lat else first.lat
    lon_sel, lat_sel = slice(0, lon.size), slice(0, lat.size)
    if region is not None:
        lat_min, lat_max, lon_min, lon_max = region
        lon_sel, lat_sel = _window(lon, lon_min, lon_max), _window(lat, lat_min, lat_max)
        if lon[lon_sel.start] > lon_max or lon[lon_sel.stop - 1] < lon_min or \
                lat[lat_sel.start] > lat_max or lat[lat_sel.stop - 1] < lat_min:
            raise ForecastError(f"{first.path}: the grid does not reach the region lat {lat_min:g}..{lat_max:g}, "
                                f"lon {lon_min:g}..{lon_max:g}")
    # file index ranges of the window (the file's own axis order)
    def file_slice(sel: slice, size: int, flipped: bool) -> slice:
        return slice(size - sel.stop, size - sel.start) if flipped else sel
    f_lat = file_slice(lat_sel, lat.size, flip_lat)
    f_lon = file_slice(lon_sel, lon.size, flip_lon)

    def read_frame(j: int):
        f = files[int(timeline.cycle[j])]
        return f.frame(int(timeline.index[j]), f_lat, f_lon, flip_lat, flip_lon)

    return GridForecast(lon[lon_sel], lat[lat_sel], timeline, read_frame, forecast, max_frames=max_frames,
                        on_close=lambda: [f.ds.close() for f in files])
