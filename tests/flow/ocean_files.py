"""Small 3-D ocean-model netCDF files for tests, written with netCDF4 in each model's own conventions."""
from __future__ import annotations

from pathlib import Path

import netCDF4
import numpy as np

T0 = 1_700_000_000.0      # 2023-11-14 22:13:20 Z
HOURS_UNITS = "hours since 2023-11-14 00:00:00"
T0_HOURS = (T0 - 1_699_920_000.0) / 3600.0


def linear_ocean(depth, lon, lat, t_s, east=True):
    """A current linear in depth, longitude, latitude and time: every interpolation GENIoS does is exact on it
    (bilinear has no lon*lat term here, barycentric is linear), and its band mean is its value at mid-band."""
    a = 0.10 if east else -0.05
    return a + 0.001 * depth + 0.02 * (lon - 10.0) - 0.03 * (lat - 60.0) + 1e-6 * (t_s - T0)


def write_zlevel(path: Path, *, u_name="water_u", v_name="water_v", standard=("eastward_sea_water_velocity",
                 "northward_sea_water_velocity"), z_name="depth", z_attrs=None, depths=(0, 10, 20, 50, 100),
                 lon=np.linspace(9.5, 10.5, 6), lat=np.linspace(59.5, 60.5, 5), hours=(0, 3, 6), lon_360=False,
                 lat_decreasing=False, packed=False, curvilinear=False, units="m/s", bottom_fill=None,
                 grid_relative_angle=None, store_angle=False, issued=None, value=linear_ocean) -> Path:
    lon = np.asarray(lon, float)
    lat = np.asarray(lat, float)[::-1] if lat_decreasing else np.asarray(lat, float)
    depths = np.asarray(depths, float)
    with netCDF4.Dataset(path, "w") as ds:
        ds.Conventions = "CF-1.8"
        ds.createDimension("time", len(hours))
        ds.createDimension(z_name, depths.size)
        ydim, xdim = ("Y", "X") if curvilinear else ("lat", "lon")
        ds.createDimension(ydim, lat.size)
        ds.createDimension(xdim, lon.size)
        t = ds.createVariable("time", "f8", ("time",))
        t.units, t.standard_name = HOURS_UNITS, "time"
        t[:] = T0_HOURS + np.asarray(hours, float)
        if issued is not None:
            ds.forecast_reference_time = issued
        z = ds.createVariable(z_name, "f4", (z_name,))
        attrs = {"units": "m", "positive": "down", "standard_name": "depth"} if z_attrs is None else z_attrs
        for k, val in attrs.items():
            z.setncattr(k, val)
        sign = -1.0 if attrs.get("positive") == "up" else 1.0
        z[:] = sign * depths
        LON, LAT = np.meshgrid(lon, lat)
        if grid_relative_angle is not None:          # a grid turned by the angle about its centre
            a = grid_relative_angle
            x, y = np.meshgrid(np.arange(lon.size) - lon.size / 2, np.arange(lat.size) - lat.size / 2)
            step = 0.05
            LAT = 60.0 + step * (x * np.sin(a) + y * np.cos(a))
            LON = 10.0 + step * (x * np.cos(a) - y * np.sin(a)) / np.cos(np.radians(LAT))
        stored_lon = np.where(LON < 0, LON + 360, LON) if lon_360 else LON
        if curvilinear:
            vlon = ds.createVariable("Longitude", "f8", (ydim, xdim))
            vlat = ds.createVariable("Latitude", "f8", (ydim, xdim))
            vlon.standard_name, vlon.units = "longitude", "degrees_east"
            vlat.standard_name, vlat.units = "latitude", "degrees_north"
            vlon[:], vlat[:] = stored_lon, LAT
        else:
            vlon = ds.createVariable("lon", "f8", ("lon",))
            vlat = ds.createVariable("lat", "f8", ("lat",))
            vlon.standard_name, vlon.units = "longitude", "degrees_east"
            vlat.standard_name, vlat.units = "latitude", "degrees_north"
            vlon[:], vlat[:] = stored_lon[0], LAT[:, 0]
        if store_angle:
            va = ds.createVariable("angle", "f8", (ydim, xdim))
            va.long_name, va.units = "angle between XI-axis and EAST", "radians"
            va[:] = np.full(LON.shape, grid_relative_angle)
        dims = ("time", z_name, ydim, xdim)
        for name, sn, east in ((u_name, standard[0] if standard else None, True),
                               (v_name, standard[1] if standard else None, False)):
            if packed:
                var = ds.createVariable(name, "i2", dims, fill_value=np.int16(-32767))
                var.scale_factor, var.add_offset = 1e-5, 0.0
            else:
                var = ds.createVariable(name, "f4", dims, fill_value=np.float32(9.96921e36))
            var.set_auto_maskandscale(True)
            var.units = units
            if sn:
                var.standard_name = sn
            if curvilinear:
                var.coordinates = "Longitude Latitude"
            tt = T0 + np.asarray(hours, float)[:, None, None, None] * 3600.0
            if grid_relative_angle is not None:
                data = np.full((len(hours), depths.size) + LON.shape, 0.2 if east else 0.0)
            else:
                data = value(depths[None, :, None, None], LON[None, None], LAT[None, None], tt, east=east)
            data = np.ma.masked_array(data, mask=np.zeros(data.shape, bool))
            if bottom_fill is not None:               # levels below a 30 m bottom in the first column
                data.mask[:, depths > bottom_fill, 0, 0] = True
            var[:] = data
    return path


# ---------------------------------------------------------------------------- ROMS


def vstretching4(s, theta_s, theta_b):
    """ROMS Vstretching 4 (Shchepetkin 2010), from the ROMS wiki's formula."""
    c = (1 - np.cosh(theta_s * s)) / (np.cosh(theta_s) - 1)
    return (np.exp(theta_b * c) - 1) / (1 - np.exp(-theta_b))


def roms_depths(s, c, hc, h, zeta):
    """Vtransform 2: z = zeta + (zeta + h) (hc s + h C) / (hc + h); depth below the surface = zeta - z."""
    z = zeta + (zeta + h) * (hc * s + h * c) / (hc + h)
    return zeta - z


def write_roms(path: Path, *, with_cs=True, n=8, ny=7, nx=9, angle=0.5, h=None, profile=None) -> Path:
    """A ROMS C-grid file (xi_u = xi_rho - 1, eta_v = eta_rho - 1) on a grid turned by `angle`, Vtransform 2,
    Vstretching 4; u/v along xi/eta. `profile(depth)`: u along xi at each level (default 0.3 everywhere)."""
    theta_s, theta_b, hc = 5.0, 0.4, 20.0
    s = (np.arange(n) - n + 0.5) / n
    cs = vstretching4(s, theta_s, theta_b)
    h = np.linspace(30, 120, nx)[None, :].repeat(ny, 0) if h is None else h
    zeta = 0.3
    x, y = np.meshgrid(np.arange(nx) - nx / 2, np.arange(ny) - ny / 2)
    step = 0.04
    lat = 67.0 + step * (x * np.sin(angle) + y * np.cos(angle))
    lon = 14.0 + step * (x * np.cos(angle) - y * np.sin(angle)) / np.cos(np.radians(lat))
    mask = np.ones((ny, nx))
    mask[0, 0] = 0
    with netCDF4.Dataset(path, "w") as ds:
        for d, size in (("ocean_time", 2), ("s_rho", n), ("eta_rho", ny), ("xi_rho", nx), ("eta_u", ny),
                        ("xi_u", nx - 1), ("eta_v", ny - 1), ("xi_v", nx)):
            ds.createDimension(d, size)
        t = ds.createVariable("ocean_time", "f8", ("ocean_time",))
        t.units = "seconds since 1970-01-01 00:00:00"
        t[:] = [T0, T0 + 86400]
        sr = ds.createVariable("s_rho", "f8", ("s_rho",))
        sr.standard_name, sr.positive = "ocean_s_coordinate_g2", "up"
        sr.formula_terms = "s: s_rho C: Cs_r eta: zeta depth: h depth_c: hc"
        sr[:] = s
        if with_cs:
            c = ds.createVariable("Cs_r", "f8", ("s_rho",))
            c[:] = cs
        for name, val, kind in (("hc", hc, "f8"), ("theta_s", theta_s, "f8"), ("theta_b", theta_b, "f8"),
                                ("Vtransform", 2, "i4"), ("Vstretching", 4, "i4")):
            ds.createVariable(name, kind, ())[...] = val
        for name, data, sn in (("lon_rho", lon, "longitude"), ("lat_rho", lat, "latitude")):
            var = ds.createVariable(name, "f8", ("eta_rho", "xi_rho"))
            var.standard_name, var.units = sn, "degree_east" if sn == "longitude" else "degree_north"
            var[:] = data
        hv = ds.createVariable("h", "f8", ("eta_rho", "xi_rho"))
        hv.units = "meter"
        hv[:] = h
        ds.createVariable("angle", "f8", ("eta_rho", "xi_rho"))[:] = np.full((ny, nx), angle)
        ds["angle"].long_name, ds["angle"].units = "angle between XI-axis and EAST", "radians"
        ds.createVariable("mask_rho", "f8", ("eta_rho", "xi_rho"))[:] = mask
        ds.createVariable("mask_u", "f8", ("eta_u", "xi_u"))[:] = np.ones((ny, nx - 1))
        ds.createVariable("mask_v", "f8", ("eta_v", "xi_v"))[:] = np.ones((ny - 1, nx))
        ds.createVariable("zeta", "f8", ("ocean_time", "eta_rho", "xi_rho"))[:] = np.full((2, ny, nx), zeta)
        hu = 0.5 * (h[:, :-1] + h[:, 1:])
        depth_u = roms_depths(s[:, None, None], cs[:, None, None], hc, hu[None], zeta)
        prof = profile or (lambda d: np.full(np.shape(d), 0.3))
        for name, dims, data in (("u", ("ocean_time", "s_rho", "eta_u", "xi_u"), prof(depth_u)),
                                 ("v", ("ocean_time", "s_rho", "eta_v", "xi_v"), np.zeros((n, ny - 1, nx)))):
            var = ds.createVariable(name, "f8", dims)
            var.units, var.field = "meter second-1", f"{name}-velocity, scalar, series"
            var[:] = np.stack([data, data])
    return path
