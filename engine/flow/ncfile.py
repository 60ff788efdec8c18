"""Reading netCDF forecast files: opening, CF decoding, time axes and velocity units.

The readers use netCDF4 directly, without its automatic masking: real ADCIRC files
trip the conveniences. xarray refuses the native Shinnecock files outright (their
scalar variables `max_nvdll`, `max_nvell` share names with dimensions), and CF
masking would hide real values (the MARACOOS 2019 file's `time` has `_FillValue` 0,
which is also its first hour). So coordinates are read raw, and data variables are
decoded here: `_FillValue`, `missing_value`, ADCIRC's `dry_Value` and the valid range
become NaN, then `scale_factor` and `add_offset` apply.

Every refusal is a `ForecastError`: one line naming the file and what is wrong.
HDF5 is not thread-safe, so every read holds `NC_LOCK`.
"""
from __future__ import annotations

import re
import threading
from datetime import datetime, timedelta, timezone
from pathlib import Path

import netCDF4
import numpy as np

from engine.flow.forecast import Cycle, Forecast, ForecastError, Timeline

NC_LOCK = threading.RLock()

_UNIT_SECONDS = {"s": 1.0, "sec": 1.0, "secs": 1.0, "second": 1.0, "seconds": 1.0,
                 "min": 60.0, "mins": 60.0, "minute": 60.0, "minutes": 60.0,
                 "h": 3600.0, "hr": 3600.0, "hrs": 3600.0, "hour": 3600.0, "hours": 3600.0,
                 "d": 86400.0, "day": 86400.0, "days": 86400.0}
_DATE = re.compile(r"^(\d{1,4})-(\d{1,2})-(\d{1,2})(?:[ T](\d{1,2}):(\d{1,2})(?::(\d{1,2}(?:\.\d*)?))?)?"
                   r"\s*(Z|UTC|GMT|[+-]\d{1,2}(?::?\d{2})?)?$", re.IGNORECASE)
# Velocity units as CF files write them, and the factor to m/s.
_SPEED_UNITS = {"m s-1": 1.0, "m/s": 1.0, "m s**-1": 1.0, "meter second-1": 1.0, "meters/second": 1.0,
                "meters per second": 1.0, "m.s-1": 1.0, "ms-1": 1.0,
                "meters s-1": 1.0, "meter s-1": 1.0, "metres s-1": 1.0, "metre second-1": 1.0,
                "cm s-1": 0.01, "cm/s": 0.01, "cm s**-1": 0.01, "centimeters/second": 0.01, "cm.s-1": 0.01,
                "ft s-1": 0.3048, "ft/s": 0.3048, "knots": 1852.0 / 3600.0, "kt": 1852.0 / 3600.0}
_CALENDARS = {"standard", "gregorian", "proleptic_gregorian", ""}


def open_nc(path: Path) -> netCDF4.Dataset:
    """The file opened read-only, raw (no automatic masking or scaling)."""
    path = Path(path)
    if not path.is_file():
        raise ForecastError(f"{path}: no such file")
    try:
        with NC_LOCK:
            ds = netCDF4.Dataset(str(path), "r")
            ds.set_auto_maskandscale(False)
    except OSError as exc:
        raise ForecastError(f"{path}: not a readable netCDF file ({exc.strerror or exc})") from None
    return ds


def open_remote(url: str) -> netCDF4.Dataset:
    """An OPeNDAP dataset opened raw through libnetcdf's DAP client; OSError when it cannot be."""
    with NC_LOCK:
        ds = netCDF4.Dataset(url, "r")
        ds.set_auto_maskandscale(False)
    return ds


def create_nc(path: Path) -> netCDF4.Dataset:
    """A new netCDF-4 file for writing (a fetched forecast cycle)."""
    return netCDF4.Dataset(str(path), "w")


def open_cycles(paths, open_one, what: str) -> list:
    """Every file opened with `open_one` (objects with `.path`, `.ds`, `.lon`, `.lat`); each later
    one must be on the first's `what` (mesh or grid). All are closed again if any fails."""
    files = []
    try:
        for p in paths:
            f = open_one(p)
            files.append(f)
            if not (np.array_equal(f.lon, files[0].lon) and np.array_equal(f.lat, files[0].lat)):
                raise ForecastError(f"{p}: its {what} differs from {files[0].path}'s: forecast cycles must "
                                    f"share a {what}")
    except Exception:
        for f in files:
            f.ds.close()
        raise
    return files


def read_cycles(paths, open_one, what: str, kind: str, *, label=None):
    """The forecast readers' skeleton: the files of one forecast (cycles on one `what`, mesh or grid) opened,
    their timeline, and the Forecast record naming the newest (`label(timeline)` overrides `kind` there)."""
    paths = [Path(p) for p in paths]
    if not paths:
        raise ForecastError(f"no {kind} files given")
    files = open_cycles(paths, open_one, what)
    timeline = Timeline([Cycle(str(f.path), f.issued_s, f.times_s) for f in files])
    newest = max(files, key=lambda f: f.issued_s)
    older = f" (+{len(files) - 1} older cycles)" if len(files) > 1 else ""
    forecast = Forecast(source=f"{label(timeline) if label else kind} {newest.path.name}{older}",
                        issued_s=newest.issued_s, valid_from_s=timeline.start_s, valid_until_s=timeline.end_s,
                        files=tuple(str(f.path) for f in files))
    return files, timeline, forecast


def attr(obj, name: str, default=None):
    """An attribute of a variable or dataset, strings stripped; `default` when absent."""
    if name not in obj.ncattrs():
        return default
    value = obj.getncattr(name)
    return value.strip() if isinstance(value, str) else value


def text(obj, name: str) -> str:
    value = attr(obj, name, "")
    return value if isinstance(value, str) else str(value)


def read_raw(var, index=slice(None)) -> np.ndarray:
    with NC_LOCK:
        return np.asarray(var[index])


def holdable(value, dtype) -> np.ndarray:
    """A fill (or missing) value's values a variable of `dtype` can hold, in that type: a fill an integer
    type cannot hold marks nothing (met.no's int16 with _FillValue 1e37)."""
    values = np.atleast_1d(np.asarray(value, dtype=float))
    if np.dtype(dtype).kind in "iu":
        info = np.iinfo(dtype)
        values = values[(values >= info.min) & (values <= info.max)]
    return values.astype(dtype)


def decode(var, raw: np.ndarray, *, owned: bool = False) -> np.ndarray:
    """CF decoding of a data variable's raw values: missing values NaN, then scale and offset. `owned`: raw is
    a fresh array nobody else holds (a record just read), decoded in place when its type allows."""
    scale, offset = attr(var, "scale_factor"), attr(var, "add_offset")
    as_is = raw.dtype == np.float32 and scale is None and offset is None
    missing = ~np.isfinite(raw) if raw.dtype.kind == "f" else np.zeros(raw.shape, dtype=bool)
    for name in ("_FillValue", "missing_value", "dry_Value"):
        value = attr(var, name)
        if value is not None:
            for fill in holdable(value, raw.dtype):
                missing |= raw == fill
    lo, hi = attr(var, "valid_min"), attr(var, "valid_max")
    valid_range = attr(var, "valid_range")
    if valid_range is not None and np.size(valid_range) == 2:
        lo, hi = np.asarray(valid_range).ravel()
    with np.errstate(invalid="ignore"):
        if lo is not None:
            missing |= raw < lo
        if hi is not None:
            missing |= raw > hi
    if as_is:
        out = raw if owned and raw.flags.writeable else raw.copy()
    else:
        out = raw.astype(float)
        if scale is not None:
            out *= float(scale)
        if offset is not None:
            out += float(offset)
    out = np.asarray(out)   # a scalar (met.no's packed parameters) stays an array
    np.copyto(out, np.nan, where=missing)
    return out


def in_mps(values: np.ndarray, to_mps: float) -> np.ndarray:
    """Values in m/s; a conversion is done in double precision (float32 x 0.01 would round)."""
    return values if to_mps == 1.0 else values.astype(float) * to_mps


def parse_date(value: str) -> datetime | None:
    """A CF reference date ("2008-08-23 00:00:00 UTC", "1970-01-01T00:00:00+00:00"); None if not one."""
    m = _DATE.match(value.strip())
    if not m:
        return None
    year, month, day, hour, minute, second, zone = m.groups()
    try:
        seconds = float(second or 0)
        t = datetime(int(year), int(month), int(day), int(hour or 0), int(minute or 0), tzinfo=timezone.utc)
    except ValueError:
        return None
    t += timedelta(seconds=seconds)
    if zone and zone.upper() not in ("Z", "UTC", "GMT"):
        sign = -1 if zone[0] == "-" else 1
        digits = zone[1:].replace(":", "")
        hours, minutes = (int(digits[:-2]), int(digits[-2:])) if len(digits) > 2 else (int(digits), 0)
        t -= sign * timedelta(hours=hours, minutes=minutes)
    return t


def time_axis(ds, name: str, path: Path) -> np.ndarray:
    """The records' times as POSIX seconds: raw values (a coordinate has no missing values),
    in the units the variable states, or after the `base_date` ADCIRC writes beside them."""
    var = ds.variables[name]
    units = text(var, "units")
    calendar = text(var, "calendar").lower()
    if calendar not in _CALENDARS:
        raise ForecastError(f"{path}: time calendar {calendar!r} is not the standard (Gregorian) calendar")
    m = re.match(r"^\s*(\w+)\s+since\s+(.*)$", units, re.IGNORECASE)
    step = _UNIT_SECONDS.get(m.group(1).lower()) if m else None
    if step is None:
        raise ForecastError(f"{path}: time units {units!r} are not '<unit> since <date>'")
    base = parse_date(m.group(2))
    if base is None:
        base = parse_date(text(var, "base_date")) or parse_date(text(ds, "base_date"))
    if base is None:
        raise ForecastError(f"{path}: time units {units!r} name no date (and no usable base_date): "
                            "cannot tell when the forecast is valid")
    raw = read_raw(var).astype(float).ravel()
    if not np.all(np.isfinite(raw)):
        raise ForecastError(f"{path}: time has values that are not numbers")
    times = base.timestamp() + raw * step
    if times.size > 1 and not np.all(np.diff(times) > 0):
        raise ForecastError(f"{path}: time records are not in increasing order")
    return times


def speed_to_mps(var, path: Path) -> float:
    """The factor that turns a velocity variable's values into m/s, from its units."""
    units = " ".join(text(var, "units").lower().split())
    if units not in _SPEED_UNITS:
        raise ForecastError(f"{path}: {var.name} has units {text(var, 'units')!r}, not a speed GENIoS knows "
                            "(m s-1, m/s, cm s-1, cm/s, knots)")
    return _SPEED_UNITS[units]


def issue_time(ds, times: np.ndarray) -> float:
    """When the forecast was issued: the file says so (`forecast_reference_time`,
    `_CoordinateModelRunDate`), else its first record (a nowcast, a hotstart snapshot)."""
    for name, var in ds.variables.items():
        if text(var, "standard_name") == "forecast_reference_time" and var.size == 1:
            try:
                return float(time_axis(ds, name, Path(ds.filepath()))[0])
            except ForecastError:
                break
    for key in ("forecast_reference_time", "_CoordinateModelRunDate", "model_run_date"):
        t = parse_date(text(ds, key)) if key in ds.ncattrs() else None
        if t is not None:
            return t.timestamp()
    return float(times[0])


def variable_by(ds, *, standard_names=(), names=(), dims=None):
    """The first variable with one of `standard_names` (then one named one of `names`), and
    `dims` if given; None when there is none."""
    def fits(var):
        return dims is None or tuple(var.dimensions) == tuple(dims)
    for sn in standard_names:
        for var in ds.variables.values():
            if text(var, "standard_name").lower() == sn and fits(var):
                return var
    for name in names:
        var = ds.variables.get(name)
        if var is not None and fits(var):
            return var
    return None
