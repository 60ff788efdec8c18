"""Fetch a 3-D model's region and next days from an OPeNDAP (or ERDDAP griddap) server into the forecast folder.

`fetch_cycle(url, folder, region, now_s, days)` subsets the model on the server to the
deployment's box and the records from 12 h before now to `days` ahead, and writes it as
one local netCDF per cycle named by its issue time (`<prefix>-YYYYmmddTHHMMZ.nc`), with
the server's own metadata. z-level grids are cut to the box; ROMS's C-grid with its rho,
u, v and psi points from the same first index (each staggered grid as many points fewer as
the server's), so the reader's face-to-rho averaging and rotation by `angle` hold at the
box's edges; FVCOM to the elements with a node in the box and their nodes, `nv`/`nbe`
renumbered; anything else is refused in one line. It is written under a hidden `.part`
name and renamed into place once whole, so the watched folder (engine.flow.folder) never
reads a half-written file, and planning never waits on the network: the engine reads the
local files only.

What comes back is checked before it is kept (libnetcdf's DAP client is known to get
subset reads silently wrong from some servers, and pydap 3.5 cannot serve a CMEMS file
at all: its DAS quotes break the client's parser): every array has the shape asked
for, the subset's coordinates are the server's own axis values at those indices, a
velocity value read again in a request of its own is the one in the subset, the values
are inside the declared valid range (else within MAX_CURRENT_MPS), and not all zero. A
server answering garbage is refused (FetchError, one line), nothing is written.

`ForecastFetcher` runs fetch_cycle every `refresh_h` in a background thread, each
fetch in a child process (`fetch_in_child`, killed after FETCH_TIMEOUT_S): a
black-holed server delays no surfacing, the cycle never calls it, and the netCDF lock
a hanging DAP read holds is never the engine's. A failed fetch
keeps the last good cycle in the folder; the failure is logged once, and once again
when fetching works again. The gate refuses a forecast grown older than
max_forecast_age_h, as for any forecast file, and the `engine` alert calls the pilot
then, saying since when the fetch fails and why (`fetch_state` goes into the cycle's
heartbeat, engine.alerts.conditions reads it).
"""
from __future__ import annotations

import logging
import os
import re
import threading
import time
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from engine.flow.base import MAX_CURRENT_MPS
from engine.flow.folder import ForecastFolder
from engine.flow.forecast import ForecastError
from engine.flow.grid import _window
from engine.flow.ncfile import NC_LOCK, attr, create_nc, decode, holdable, issue_time, open_remote, speed_to_mps
from engine.flow.ocean_axes import horizontal, is_lat, is_lon, is_vertical, record_times, time_dimension
from engine.flow.ocean_model import model_kind
from engine.flow.ocean_fvcom import FvcomFile
from engine.flow.ocean_roms import RomsFile, bathymetry, land_mask
from engine.flow.ocean_zlevel import velocity_pair
from engine.utc import from_epoch_s, utc_iso

log = logging.getLogger("genios.flow.fetch")
BEFORE_NOW_S = 12 * 3600.0      # records kept from before now: a plan starts from the last fix, hours old
FETCH_TIMEOUT_S = 900.0         # a fetch taking longer is given up (a black-holed server)


class FetchError(ForecastError):
    """A fetch that failed or came back wrong: one line naming the server and why."""


def erddap_url(server: str, dataset_id: str) -> str:
    """ERDDAP serves each griddap dataset over OPeNDAP at this address."""
    return f"{server.rstrip('/')}/griddap/{dataset_id}"


def fetch_cycle(url: str, folder: Path, region, now_s: float, days: float, *, prefix: str = "ocean") -> Path:
    """The model's subset over `region` (lat_min, lat_max, lon_min, lon_max) for now-12 h .. now+days, as a
    local file in `folder`; FetchError (nothing written) when the server fails or answers garbage."""
    folder = Path(folder)
    try:
        remote = open_remote(url)
    except OSError as exc:
        raise FetchError(f"{url}: cannot open it over OPeNDAP ({exc.strerror or exc})") from None
    try:
        return _fetch(remote, url, folder, region, now_s, days, prefix)
    except (RuntimeError, OSError, IndexError) as exc:   # libnetcdf's DAP errors, a connection cut mid-read
        raise FetchError(f"{url}: the server failed during the fetch ({exc})") from None
    finally:
        with NC_LOCK:
            remote.close()


@dataclass
class Subset:
    """What one model's region is on the server: the velocity pair, the index window per dimension, the
    horizontal coordinates read whole apart (for the check: (values, is_lon/is_lat, dimensions, where the
    window's are)), the water masks of the u and v points, and for a mesh the nodes and elements picked
    out of the window (relative to its start)."""

    u: object
    v: object
    time_dim: str
    index: dict
    coords: tuple
    water: tuple = (None, None)
    pick: dict = field(default_factory=dict)
    wide_fills: frozenset = frozenset()     # integer variables whose declared fill their type cannot hold


def _fetch(remote, url: str, folder: Path, region, now_s: float, days: float, prefix: str) -> Path:
    where = Path(url)
    kind = model_kind(remote)
    if kind == "roms":
        sub = _roms_subset(remote, url, region)
    elif kind == "fvcom":
        sub = _fvcom_subset(remote, url, region)
    else:
        sub = _zlevel_subset(remote, url, region)
    times = record_times(remote, sub.time_dim, where)
    wanted = np.flatnonzero((times >= now_s - BEFORE_NOW_S) & (times <= now_s + days * 86400.0))
    if wanted.size == 0:
        raise FetchError(f"{url}: no records between 12 h before now and {days:g} days ahead (the server's run "
                         f"spans {_iso(times[0])} to {_iso(times[-1])})")
    recs = slice(int(wanted[0]), int(wanted[-1]) + 1)
    index = {**sub.index, sub.time_dim: recs}
    issued = issue_time(remote, times)
    # what is copied: every variable on these dimensions only (coordinates, u, v, h, zeta, angle, masks, the
    # s-coordinate's parameters), but no 3-D field other than the velocities (temperature, salinity: not flown)
    z_dim = sub.u.dimensions[1]
    keep = [var for var in remote.variables.values() if set(var.dimensions) <= set(index)
            and var.dtype != str and var.dtype.kind != "S"
            and not (z_dim in var.dimensions and sub.time_dim in var.dimensions
                     and var.name not in (sub.u.name, sub.v.name))]
    sub.wide_fills = wide_fills(remote, url, keep)
    data = {}
    for var in keep:
        sel = tuple(index[d] for d in var.dimensions)
        with NC_LOCK:
            data[var.name] = np.asarray(var[sel]) if var.dimensions else np.asarray(var[...])
        want = tuple(len(range(*s.indices(len(remote.dimensions[d])))) for s, d in zip(sel, var.dimensions))
        if data[var.name].shape != want:
            raise FetchError(f"{url}: {var.name} came back as {data[var.name].shape}, not the {want} asked for: "
                             "refusing it")
    _check(url, sub, keep, data, index)
    _pick(sub, keep, data)
    name = f"{prefix}-{datetime.fromtimestamp(issued, tz=timezone.utc):%Y%m%dT%H%MZ}.nc"
    final = folder / name
    part = folder / f".{name}.part"
    try:
        _write(part, remote, keep, data, issued, url, sub.wide_fills)
        os.replace(part, final)
    finally:
        if part.exists():
            part.unlink()
    return final


def _no_region(url: str, region) -> FetchError:
    lat_min, lat_max, lon_min, lon_max = region
    return FetchError(f"{url}: the model does not reach the region lat {lat_min:g}..{lat_max:g}, "
                      f"lon {lon_min:g}..{lon_max:g}")


def _curvilinear_window(lon, lat, region, pad: int):
    """The index box of a 2-D lon/lat grid's points inside `region`, `pad` points more each side."""
    lat_min, lat_max, lon_min, lon_max = region
    inside = (lat >= lat_min) & (lat <= lat_max) & (lon >= lon_min) & (lon <= lon_max)
    if not inside.any():
        return slice(0, 0), slice(0, 0)
    r, c = np.nonzero(inside)
    return (slice(max(r.min() - pad, 0), min(r.max() + 1 + pad, lat.shape[0])),
            slice(max(c.min() - pad, 0), min(c.max() + 1 + pad, lat.shape[1])))


def _zlevel_subset(remote, url: str, region) -> Subset:
    where = Path(url)
    pair = velocity_pair(remote, where)
    if pair is None or pair[0].ndim != 4 or not is_vertical(remote, pair[0].dimensions[1]):
        raise FetchError(f"{url}: no 3-D velocity on z-levels or ROMS s-levels (fetching reads CMEMS, HYCOM, "
                         "RTOFS, MOM6 and ROMS)")
    u, v, _ = pair
    time_dim = time_dimension(remote, u, where)
    z_dim, y_dim, x_dim = u.dimensions[1:]
    lon, lat, layout = horizontal(remote, u, y_dim, x_dim, where)
    lat_min, lat_max, lon_min, lon_max = region
    if layout == "grid":
        rows, cols = _axis_window(lat, lat_min, lat_max), _axis_window(lon, lon_min, lon_max)
    else:
        rows, cols = _curvilinear_window(lon, lat, region, 1)
    if rows.stop <= rows.start or cols.stop <= cols.start:
        raise _no_region(url, region)
    index = {y_dim: rows, x_dim: cols, z_dim: slice(None)}
    if layout == "grid":
        coords = ((lon, is_lon, (x_dim,), cols), (lat, is_lat, (y_dim,), rows))
    else:
        coords = ((lon, is_lon, (y_dim, x_dim), (rows, cols)), (lat, is_lat, (y_dim, x_dim), (rows, cols)))
    return Subset(u, v, time_dim, index, coords)


def _roms_subset(remote, url: str, region) -> Subset:
    """ROMS's C-grid cut consistently: the rho points' box (two more each side: the reader averages u and v
    onto rho points from the faces either side, so a cut's outermost rho points have none), u, v and psi
    from the same first index with as many points fewer as their grid has (u: one column fewer), so each
    face stays between the same two rho points; the vertical and every other dimension whole."""
    where = Path(url)
    u, v = RomsFile.velocities(remote, where)
    h = bathymetry(remote, where)
    rho_y, rho_x = h.dimensions
    lon, lat, layout = horizontal(remote, h, rho_y, rho_x, where)
    if layout == "grid":
        lon, lat = np.meshgrid(lon, lat)
    rows, cols = _curvilinear_window(lon, lat, region, 2)
    if rows.stop - rows.start < 3 or cols.stop - cols.start < 3:
        raise _no_region(url, region)
    index = {d: slice(None) for d in remote.dimensions}
    y_dims = {u.dimensions[2], v.dimensions[2]} | {d for d in remote.dimensions if d.startswith("eta_")}
    x_dims = {u.dimensions[3], v.dimensions[3]} | {d for d in remote.dimensions if d.startswith("xi_")}
    for dims, rho, window in ((y_dims, rho_y, rows), (x_dims, rho_x, cols)):
        for d in dims | {rho}:
            size, extra = len(remote.dimensions[d]), len(remote.dimensions[d]) - len(remote.dimensions[rho])
            index[d] = slice(window.start, min(window.stop + extra, size))
    index[u.dimensions[1]] = index[v.dimensions[1]] = slice(None)
    water = land_mask(remote, u.dimensions[2:]), land_mask(remote, v.dimensions[2:])
    time_dim = time_dimension(remote, u, where)
    coords = ((lon, is_lon, (rho_y, rho_x), (rows, cols)), (lat, is_lat, (rho_y, rho_x), (rows, cols)))
    return Subset(u, v, time_dim, index, coords, water)


def _fvcom_subset(remote, url: str, region) -> Subset:
    """FVCOM's elements with a node in the region (the reader's own crop) and their nodes. DAP reads index
    ranges, so the range spanning them is read and they are picked out of it; `nv` (and `nbe`) renumbered."""
    where = Path(url)
    mesh = FvcomFile.mesh(remote, where)
    lat_min, lat_max, lon_min, lon_max = region
    lon, lat = mesh.node_lon[mesh.nodes], mesh.node_lat[mesh.nodes]
    elements = np.flatnonzero(((lat >= lat_min) & (lat <= lat_max) & (lon >= lon_min) & (lon <= lon_max)).any(1))
    if elements.size == 0:
        raise _no_region(url, region)
    nodes = np.unique(mesh.nodes[elements])
    index = {d: slice(None) for d in remote.dimensions}
    node_dim, elem_dim = mesh.node_dim, mesh.elem_dim
    index[node_dim] = node_window = slice(int(nodes[0]), int(nodes[-1]) + 1)
    index[elem_dim] = slice(int(elements[0]), int(elements[-1]) + 1)
    coords = ((mesh.node_lon, is_lon, (node_dim,), node_window), (mesh.node_lat, is_lat, (node_dim,), node_window))
    pick = {node_dim: nodes - nodes[0], elem_dim: elements - elements[0], "nodes": nodes, "elements": elements,
            "base": mesh.base}
    return Subset(mesh.u, mesh.v, mesh.time_dim, index, coords, pick=pick)


def _pick(sub: Subset, keep, data) -> None:
    """A mesh's region out of the index range read: its nodes and elements, `nv` naming them by their new
    numbers (as 1- or 0-based as the server's), `nbe` too (0, FVCOM's 'no neighbour', for one cut off)."""
    if not sub.pick:
        return
    base = sub.pick["base"]
    for var in keep:
        for axis, dim in enumerate(var.dimensions):
            if dim in sub.pick:
                data[var.name] = np.take(data[var.name], sub.pick[dim], axis=axis)
    for name, numbers in (("nv", sub.pick["nodes"]), ("nbe", sub.pick["elements"])):
        if name in data:
            new = np.zeros(int(numbers.max()) + 2, dtype=np.int64)     # global (0-based) -> new (0 = none)
            new[numbers] = np.arange(numbers.size) + 1
            old = data[name].astype(np.int64) - base
            renumbered = np.where((old >= 0) & (old < new.size - 1), new[np.clip(old, 0, new.size - 1)], 0)
            if name == "nv":
                renumbered = renumbered - 1 + base
            data[name] = renumbered.astype(data[name].dtype)


def _axis_window(axis: np.ndarray, lo: float, hi: float) -> slice:
    flipped = axis.size > 1 and axis[0] > axis[-1]
    a = axis[::-1] if flipped else axis
    if a[-1] < lo or a[0] > hi:
        return slice(0, 0)
    w = _window(a, lo, hi)
    return slice(axis.size - w.stop, axis.size - w.start) if flipped else w


def _fills(var, dtype, wide=frozenset()) -> list:
    """The variable's fill values its type can hold (a fill it cannot hold marks nothing: met.no's int16 with
    _FillValue 1e37; `wide`: the variables whose fill the server declares so, see wide_fills)."""
    fill = attr(var, "_FillValue")
    if fill is None or var.name in wide:
        return []
    return list(holdable(fill, dtype))


def wide_fills(remote, url: str, keep) -> frozenset:
    """The variables whose _FillValue the server's DAS declares wider than their integer type (met.no's int16
    u/v with Float32 1e37). libnetcdf's DAP client casts such a fill into the type, a different value at
    each open (-18753, -7105...), which would then mask real values; the DAS says what the server meant."""
    names = [var.name for var in keep if var.dtype.kind in "iu" and "_FillValue" in var.ncattrs()]
    if not names or not url.startswith(("http://", "https://")):
        return frozenset()
    import urllib.parse
    import urllib.request

    try:   # only those variables' attributes (a server ignoring the projection answers them all: as good)
        das_url = f"{url.split('?')[0]}.das?{urllib.parse.quote(','.join(names), safe=',')}"
        with urllib.request.urlopen(das_url, timeout=120) as answer:
            das = answer.read().decode("utf-8", "replace")
    except (OSError, ValueError) as exc:
        raise FetchError(f"{url}: cannot read its attributes (.das): {exc}") from None
    wide = set()
    # each variable's block (no braces inside: so not the outer "Attributes {" one)
    for name, body in re.findall(r"^\s*([^\s{}]+) \{\n([^{}]*?)^\s*\}", das, re.MULTILINE):
        var = remote.variables.get(name)
        m = re.search(r"^\s*\w+ _FillValue ([^;]+);", body, re.MULTILINE)
        if var is None or m is None or var.dtype.kind not in "iu":
            continue
        try:
            declared = float(m.group(1))
        except ValueError:
            continue
        info = np.iinfo(var.dtype)
        if not info.min <= declared <= info.max:
            wide.add(name)
    return frozenset(wide)


def _check(url, sub: Subset, keep, data, index) -> None:
    """The subset is what the server holds: its coordinates are the server's own (read whole, apart) at the
    indices asked for, a velocity value read again in a request of its own agrees, values in range and
    not all zero."""
    for axis, is_axis, dims, sel in sub.coords:
        for var in keep:
            if var.dimensions != dims or not is_axis(var):
                continue
            got = np.asarray(decode(var, data[var.name]), dtype=float)
            got = np.where(got > 180, got - 360, got) if is_axis is is_lon else got
            if not np.allclose(got, axis[sel], atol=1e-6, equal_nan=True):
                raise FetchError(f"{url}: the subset's {var.name} is not the server's own at the indices asked "
                                 "for: a DAP subsetting error; refusing it")
    for var, water in zip((sub.u, sub.v), sub.water):
        a = data[var.name]
        if a.size == 0:
            raise FetchError(f"{url}: {var.name} came back empty")
        ranges = [range(*index[d].indices(var.shape[i])) for i, d in enumerate(var.dimensions)]
        mid = tuple(len(r) // 2 for r in ranges)
        probe = tuple(r[m] for r, m in zip(ranges, mid))
        with NC_LOCK:
            again = np.asarray(var[probe])
        if not (again == a[mid] or (np.isnan(again) and np.isnan(a[mid]))):
            raise FetchError(f"{url}: {var.name} at {probe} is {again!r} read alone but {a[mid]!r} in the subset: "
                             "a DAP subsetting error; refusing it")
        present = np.isfinite(a) if a.dtype.kind == "f" else np.ones(a.shape, bool)
        for fill in _fills(var, a.dtype, sub.wide_fills):
            present &= a != fill
        if water is not None:           # land faces (ROMS mask_u/mask_v 0) hold whatever the model left there
            present &= water[tuple(index[d] for d in var.dimensions[2:])]
        lo, hi = attr(var, "valid_min"), attr(var, "valid_max")
        with np.errstate(invalid="ignore"):
            outside = present & (((a < lo) if lo is not None else False) | ((a > hi) if hi is not None else False))
        if np.any(outside):
            raise FetchError(f"{url}: {outside.sum()} {var.name} values lie outside its own valid range "
                             f"{lo}..{hi}: refusing it")
        values = decode(var, a) * speed_to_mps(var, Path(url))
        finite = values[present & np.isfinite(values)]
        if finite.size == 0:
            raise FetchError(f"{url}: every {var.name} value in the region is missing (land, or a wrong subset)")
        limit = MAX_CURRENT_MPS
        if np.any(np.abs(finite) > limit):
            raise FetchError(f"{url}: {var.name} reaches {np.abs(finite).max():.3g} m/s, faster than any ocean "
                             f"({limit:g} m/s): refusing it")
        if not np.any(finite != 0):
            raise FetchError(f"{url}: every {var.name} value is exactly zero: a server answering with nothing, "
                             "refusing it")


def _write(part: Path, remote, keep, data, issued: float, url: str, wide=frozenset()) -> None:
    with create_nc(part) as out:
        out.setncatts({k: remote.getncattr(k) for k in remote.ncattrs()})
        out.forecast_reference_time = datetime.fromtimestamp(issued, tz=timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
        out.genios_fetched_from = url
        for dim in {d for var in keep for d in var.dimensions}:
            out.createDimension(dim, data_dim_size(keep, data, dim))
        for var in keep:
            attrs = {k: var.getncattr(k) for k in var.ncattrs()}
            fill = attrs.pop("_FillValue", None)
            fills = _fills(var, var.dtype, wide) if fill is not None else []
            new = out.createVariable(var.name, var.dtype, var.dimensions, fill_value=fills[0] if fills else None)
            new.set_auto_maskandscale(False)
            new.setncatts(attrs)
            new[...] = data[var.name]


def data_dim_size(keep, data, dim: str) -> int:
    for var in keep:
        if dim in var.dimensions:
            return data[var.name].shape[var.dimensions.index(dim)]
    raise KeyError(dim)


def _iso(t: float) -> str:
    return datetime.fromtimestamp(float(t), tz=timezone.utc).strftime("%Y-%m-%dT%H:%MZ")


class ForecastFetcher:
    """fetch_cycle every `refresh_s` in a daemon thread; failures logged once each way, last good cycle kept."""

    def __init__(self, fetch_once, refresh_s: float, *, retry_s: float | None = None, clock=time.time):
        self._fetch_once = fetch_once
        self._clock = clock
        self.failing_since_s: float | None = None     # when the fetches in a row that fail began
        self.refresh_s = float(refresh_s)
        self.retry_s = float(retry_s) if retry_s is not None else min(self.refresh_s, 900.0)
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self.failing: str | None = None
        self.last_good: Path | None = None
        self.fetches = 0

    def start(self) -> "ForecastFetcher":
        if self._thread is None:
            self._thread = threading.Thread(target=self._run, name="genios-forecast-fetch", daemon=True)
            self._thread.start()
        return self

    def stop(self) -> None:
        self._stop.set()

    @property
    def alive(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def fetch_now(self) -> bool:
        """One fetch; True when a cycle was written."""
        self.fetches += 1
        try:
            path = self._fetch_once()
        except (ForecastError, OSError) as exc:
            if self.failing is None:
                log.warning("forecast fetch failed (still planning on the last good cycle%s): %s",
                            f" {self.last_good.name}" if self.last_good else "", exc)
                self.failing_since_s = float(self._clock())
            self.failing = str(exc)
            return False
        if self.failing is not None:
            log.info("forecast fetch works again: %s", path.name)
        self.failing, self.failing_since_s, self.last_good = None, None, path
        return True

    def _run(self) -> None:
        while not self._stop.is_set():
            ok = self.fetch_now()
            self._stop.wait(self.refresh_s if ok else self.retry_s)


def fetch_in_child(url: str, folder: Path, region, now: float, days: float, *, prefix: str = "ocean",
                   timeout_s: float = FETCH_TIMEOUT_S) -> Path:
    """fetch_cycle in a process of its own: a server that never answers is given up after `timeout_s` (the
    process killed), and the engine's reads of local forecast files never wait on the netCDF lock it holds."""
    import subprocess
    import sys

    args = [sys.executable, "-m", "engine.flow.fetch", url, str(folder), *(repr(float(x)) for x in region),
            repr(float(now)), repr(float(days)), prefix]
    try:
        run = subprocess.run(args, capture_output=True, text=True, timeout=timeout_s, stdin=subprocess.DEVNULL)
    except subprocess.TimeoutExpired:
        for part in Path(folder).glob(".*.part"):
            part.unlink(missing_ok=True)
        raise FetchError(f"{url}: no answer within {timeout_s:g} s: given up") from None
    if run.returncode != 0:
        lines = [line for line in run.stderr.splitlines() if line.strip()]
        raise FetchError(lines[-1] if lines else f"{url}: the fetch failed (exit {run.returncode})")
    return Path(run.stdout.strip().splitlines()[-1])


class FetchedForecastFolder(ForecastFolder):
    """A watched forecast folder kept fresh by a ForecastFetcher, started at the first look (so checking a
    configuration fetches nothing)."""

    def __init__(self, folder: Path, pattern: str, read, *, max_cycles: int, url: str, region, days: float,
                 refresh_s: float, clock=time.time, timeout_s: float = FETCH_TIMEOUT_S):
        super().__init__(folder, pattern, read, max_cycles=max_cycles)
        self.url = url
        self.clock = clock     # what "now" is for the days fetched: the engine's clock (a simulation's is virtual)
        self.fetcher = ForecastFetcher(
            lambda: fetch_in_child(url, self.folder, region, self.clock(), days, timeout_s=timeout_s), refresh_s,
            clock=lambda: self.clock())

    def current(self):
        self.fetcher.start()
        return super().current()

    def fetch_state(self) -> dict:
        """For the heartbeat: where from, whether the fetches fail (since when, why), the last cycle fetched."""
        f = self.fetcher
        since = f.failing_since_s
        return {"from": self.url, "failing": f.failing, "last_good": f.last_good.name if f.last_good else None,
                "failing_since": None if since is None else utc_iso(from_epoch_s(since)), "fetches": f.fetches}


def main(argv=None) -> int:
    """python -m engine.flow.fetch URL FOLDER LAT_MIN LAT_MAX LON_MIN LON_MAX NOW_S DAYS [PREFIX]"""
    import sys

    args = sys.argv[1:] if argv is None else argv
    url, folder, *numbers = args[:8]
    prefix = args[8] if len(args) > 8 else "ocean"
    lat_min, lat_max, lon_min, lon_max, now, days = (float(x) for x in numbers)
    try:
        print(fetch_cycle(url, Path(folder), (lat_min, lat_max, lon_min, lon_max), now, days, prefix=prefix))
    except ForecastError as exc:
        print(str(exc), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
