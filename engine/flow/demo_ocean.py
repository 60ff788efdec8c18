"""A demo ocean: an ADCIRC-format fort.64.nc for the shelf off Gray's Reef, written from a known flow.

No real ADCIRC run of this shelf is to be had, so this writes what one would look
like: a native fort.64.nc (`x`, `y` in degrees, 1-based `element`, `adcirc_mesh`
with `cf_role = mesh_topology`, `depth`, `u-vel`/`v-vel` by (time, node) in m s-1,
`time` in seconds since `base_date`, the fort.15 parameters ADCIRC copies into the
global attributes, ICS=2), on an unstructured triangular mesh over 30.5-32.2 N,
81.4-79.4 W, fine at the coast and coarser offshore, as coastal meshes are.

The currents are sampled at the nodes from a flow field: by default the true ocean
of config/sim-grays-reef-mooring.yaml (its M2 ellipse and along-shelf residual), so
a mission flown on this file is comparable with one flown on the analytic field.
The field is linear in space inside a triangle only where the flow is; the M2 tide
is resolved by 30-minute records (linear interpolation in time errs by at most
~2 mm/s on a 0.2 m/s tide).

Mesh: rows of nodes parallel to a wavy coast (a straight NNE line with sounds and
headlands every 40 km), the row spacing and the spacing along each row growing
linearly offshore (`coast_spacing_km`, `growth`), jittered, triangulated by scipy's
Delaunay (to MAKE a mesh; point location never uses it), then the triangles on land
and the slivers along the box edge dropped. The result is not convex (the coast),
as real meshes are not.
"""
from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from engine.flow.base import FlowField
from engine.geo import LocalFrame
from engine.utc import utc_iso

BOX = (30.5, 32.2, -81.4, -79.4)          # lat_min, lat_max, lon_min, lon_max
COAST_POINT = (31.40, -81.28)             # Sapelo Sound, near Gray's Reef's meridian
COAST_TOWARD_DEG = 22.0                   # the Georgia coast runs NNE
SOUND_AMPLITUDE_KM, SOUND_WAVELENGTH_KM = 3.0, 40.0
FILL_VALUE = -99999.0
MAX_NODES = 3_000_000


@dataclass(frozen=True)
class Mesh:
    lon: np.ndarray
    lat: np.ndarray
    triangles: np.ndarray    # 0-based
    offshore_km: np.ndarray  # each node's distance from the coast


def _coast_km(s_km):
    """The coast's offshore offset (km) at along-coast position s (km): sounds and headlands."""
    return SOUND_AMPLITUDE_KM * np.sin(2.0 * np.pi * np.asarray(s_km) / SOUND_WAVELENGTH_KM)


def shelf_mesh(coast_spacing_km: float = 1.0, growth: float = 0.05, seed: int = 30) -> Mesh:
    """The triangular mesh: node spacing coast_spacing_km at the coast, + growth x distance offshore."""
    from scipy.spatial import Delaunay

    if not coast_spacing_km > 0 or not growth >= 0:
        raise ValueError("coast_spacing_km must be positive and growth not negative")
    rng = np.random.default_rng(seed)
    frame = LocalFrame(*COAST_POINT)
    b = math.radians(COAST_TOWARD_DEG)
    along = np.array([math.sin(b), math.cos(b)])      # east, north unit vector along the coast
    off = np.array([along[1], -along[0]])             # 90 degrees clockwise: offshore (ESE)
    lat_min, lat_max, lon_min, lon_max = BOX
    corners = np.array([frame.to_xy(la, lo) for la in (lat_min, lat_max) for lo in (lon_min, lon_max)]) / 1000.0
    s_lo, s_hi = (corners @ along).min() - 10, (corners @ along).max() + 10
    n_hi = (corners @ off).max() + 10
    rows, n = [], 0.0
    estimate = 0.0
    while n <= n_hi:
        h = coast_spacing_km + growth * n
        s = np.arange(s_lo, s_hi, h) + rng.uniform(0, h, 1)
        jitter = rng.uniform(-0.25, 0.25, (s.size, 2)) * h
        rows.append(np.column_stack([s + jitter[:, 0], n + _coast_km(s) + jitter[:, 1] * (n > 0)]))
        estimate += s.size
        if estimate > 4 * MAX_NODES:
            raise ValueError(f"coast_spacing_km {coast_spacing_km:g} with growth {growth:g} makes too many nodes")
        n += h
    sn = np.concatenate(rows)
    xy_km = sn[:, :1] * along + sn[:, 1:] * off
    lat, lon = frame.to_latlon(xy_km[:, 0] * 1000.0, xy_km[:, 1] * 1000.0)
    inside = (lat >= lat_min) & (lat <= lat_max) & (lon >= lon_min) & (lon <= lon_max)
    lon, lat, sn = lon[inside], lat[inside], sn[inside]
    tri = Delaunay(np.column_stack([lon, lat])).simplices
    # drop triangles on land (centroid landward of the coast) and the slivers Delaunay spans along the box
    cs, cn = sn[tri, 0].mean(axis=1), sn[tri, 1].mean(axis=1)
    wet = cn >= _coast_km(cs) - 0.05 * coast_spacing_km
    ex, ey = frame.to_xy(lat[tri], lon[tri])
    area = 0.5 * np.abs((ex[:, 1] - ex[:, 0]) * (ey[:, 2] - ey[:, 0]) - (ex[:, 2] - ex[:, 0]) * (ey[:, 1] - ey[:, 0]))
    longest = np.max([np.hypot(ex[:, i] - ex[:, j], ey[:, i] - ey[:, j]) for i, j in ((0, 1), (1, 2), (2, 0))], axis=0)
    sliver = area < 0.05 * longest ** 2
    tri = tri[wet & ~sliver]
    used, renumbered = np.unique(tri, return_inverse=True)
    return Mesh(lon=lon[used], lat=lat[used], triangles=renumbered.reshape(tri.shape).astype(np.int64),
                offshore_km=sn[used, 1] - _coast_km(sn[used, 0]))


def write_fort64(path: Path, mesh: Mesh, flow: FlowField, start: datetime, hours: float,
                 step_s: float = 1800.0) -> dict:
    """Write `flow` sampled at the mesh nodes every `step_s` for `hours` from `start` (ADCIRC fort.64.nc)."""
    import xarray as xr    # here, not at the top: every config naming the demo ocean imports this module, and
                           # only one that finds no file from the same settings writes it (xarray and pandas are
                           # a large share of a `genios` command's start-up)
    if start.tzinfo is None:
        raise ValueError("start must be timezone-aware UTC")
    if not hours > 0 or not step_s > 0:
        raise ValueError("hours and step_s must be positive")
    times = np.arange(0.0, hours * 3600.0 + 0.5 * step_s, step_s)
    t0 = start.timestamp()
    u = np.empty((times.size, mesh.lon.size))
    v = np.empty_like(u)
    for k, t in enumerate(times):
        s = flow.velocity(mesh.lat, mesh.lon, t0 + t)
        bad = s.status != 0
        u[k] = np.where(bad, FILL_VALUE, s.u)
        v[k] = np.where(bad, FILL_VALUE, s.v)
    base = start.astimezone(timezone.utc).strftime("%Y-%m-%d %H:%M:%S UTC")
    depth = np.minimum(5.0 + 0.35 * np.maximum(mesh.offshore_km, 0.0), 1000.0)
    node_attrs = dict(coordinates="time y x", location="node", mesh="adcirc_mesh")
    vel = dict(units="m s-1", _FillValue=FILL_VALUE, dry_Value=FILL_VALUE, **node_attrs)
    ds = xr.Dataset(
        {
            "time": ("time", times, dict(long_name="model time", standard_name="time",
                                         units=f"seconds since {base}", base_date=base)),
            "x": ("node", mesh.lon, dict(long_name="longitude", standard_name="longitude", units="degrees_east",
                                         positive="east")),
            "y": ("node", mesh.lat, dict(long_name="latitude", standard_name="latitude", units="degrees_north",
                                         positive="north")),
            "element": (("nele", "nvertex"), (mesh.triangles + 1).astype(np.int32),
                        dict(long_name="element", cf_role="face_node_connectivity", start_index=np.int32(1),
                             units="nondimensional")),
            "adcirc_mesh": ("mesh", np.zeros(1, dtype=np.int32),
                            dict(long_name="mesh_topology", cf_role="mesh_topology",
                                 topology_dimension=np.int32(2), node_coordinates="x y",
                                 face_node_connectivity="element")),
            "depth": ("node", depth, dict(long_name="distance below geoid", standard_name="depth below geoid",
                                          units="m", **node_attrs)),
            "u-vel": (("time", "node"), u, dict(long_name="water column vertically averaged east/west velocity",
                                                standard_name="eastward_water_velocity", positive="east", **vel)),
            "v-vel": (("time", "node"), v, dict(long_name="water column vertically averaged north/south velocity",
                                                standard_name="northward_water_velocity", positive="north", **vel)),
        },
        attrs=dict(model="ADCIRC", version="GENIoS demo ocean", grid_type="Triangular",
                   description="Gray's Reef shelf demo ocean", agrid="GENIoS Gray's Reef shelf demo mesh",
                   title="GENIoS demo ocean: the Georgia shelf off Gray's Reef",
                   institution="GENIoS", source="engine.flow.demo_ocean (sampled from a known flow, not a model run)",
                   history=f"written {datetime.now(timezone.utc):%Y-%m-%dT%H:%M:%SZ}",
                   Conventions="UGRID-0.9.0", ics="2", dt=str(step_s), rnday=f"{hours / 24:g}",
                   slam0=str(COAST_POINT[1]), sfea0=str(COAST_POINT[0]), base_date=base),
    )
    encoding = {name: {"_FillValue": None} for name in ("time", "x", "y", "element", "adcirc_mesh", "depth")}
    encoding["u-vel"] = encoding["v-vel"] = {"dtype": "float64", "_FillValue": FILL_VALUE}
    # xarray takes _FillValue from the encoding, not the attributes
    for name in ("u-vel", "v-vel"):
        del ds[name].attrs["_FillValue"]
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f"{path.name}.{os.getpid()}.part")   # two writers at once never share one
    ds.to_netcdf(tmp, engine="netcdf4", format="NETCDF4", encoding=encoding, unlimited_dims=["time"])
    tmp.replace(path)   # a watcher never sees half a file
    return {"file": str(path), "nodes": int(mesh.lon.size), "triangles": int(len(mesh.triangles)),
            "records": int(times.size), "step_s": step_s, "start": utc_iso(start),
            "bytes": path.stat().st_size}


def ensure_demo_file(path: Path, key: dict, flow: FlowField, start: datetime, hours: float, step_s: float,
                     coast_spacing_km: float) -> bool:
    """Write the demo ocean at `path` unless it is there already, written from the same `key`; True if written.

    The key (the settings it was written from) is kept beside the file (`<file>.key`),
    so a changed setting writes it again and an unchanged one costs nothing: the same
    settings write the same values (the mesh's jitter is seeded), so a fresh clone
    gets the file the README's figures were measured on.
    """
    path = Path(path)
    stamp = path.with_name(path.name + ".key")
    wanted = json.dumps(key, sort_keys=True, default=str)
    if path.is_file() and stamp.is_file() and stamp.read_text() == wanted:
        return False
    write_fort64(path, shelf_mesh(coast_spacing_km=coast_spacing_km), flow, start, hours, step_s=step_s)
    tmp = stamp.with_name(f"{stamp.name}.{os.getpid()}.part")
    tmp.write_text(wanted)
    tmp.replace(stamp)
    return True
