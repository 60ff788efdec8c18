"""ROMS on terrain-following s-levels: the level depths from the file's own parameters, u/v turned to east/north.

The depth of rho level k (below the sea surface, m), with S the ROMS transform of
the s-coordinate s_k and its stretching curve C_k (Cs_r):
  Vtransform 1: S = hc s + (h - hc) C,        z = S + zeta (1 + S / h)
  Vtransform 2: S = (hc s + h C) / (hc + h),  z = zeta + (zeta + h) S
and depth = zeta - z. `Cs_r` is used when the file holds it; absent or masked (met.no
packs it as int16 whose valid range [-1, 0] then rejects every raw value) it is
computed from Vstretching, theta_s, theta_b (stretching 1, 2 and 4). The scalars hc,
theta_s, theta_b are CF-decoded (met.no packs them too, as an add_offset).

On ROMS's C-grid u sits between rho points i and i+1 of a row, v between rows j and
j+1. Each is depth-averaged at its own point (h and zeta the mean of the two rho
points; a masked u or v face is land, where the flow through it is zero), then the two
faces either side of a rho point are averaged onto it, and (u, v), along the grid's
xi and eta, are turned by `angle` (xi from east). A subset cut on rho's index range
(met.no's Nordic subset: u as many columns as rho) is the same arithmetic with one
face more. Land rho points (mask_rho 0) have no value.
"""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from engine.flow.depth_mean import band_mean
from engine.flow.forecast import ForecastError
from engine.flow.ncfile import in_mps, issue_time, open_nc, speed_to_mps, text
from engine.flow.ocean_axes import (
    GRID_X, GRID_Y, S_COORDINATES, decoded, horizontal, packed_scalar, record_times, rotate, stored_angle,
    time_dimension,
)


def s_coordinate(ds):
    for var in ds.variables.values():
        if var.ndim == 1 and text(var, "standard_name").lower() in S_COORDINATES and "formula_terms" in var.ncattrs():
            if not var.dimensions[0].endswith("_w"):    # s_w: the layers' interfaces, not where u/v are
                return var
    return None


def is_roms_file(ds) -> bool:
    return s_coordinate(ds) is not None


def formula_terms(scoord) -> dict:
    """The s-coordinate's formula_terms as {term: variable name} (s, C, eta, depth, depth_c)."""
    return dict(re.findall(r"(\w+)\s*:\s*(\w+)", text(scoord, "formula_terms")))


def bathymetry(ds, path: Path):
    """The water depth `h` the s-levels stretch over; its dimensions are the rho points'."""
    name = formula_terms(s_coordinate(ds)).get("depth", "h")
    h_var = ds.variables.get(name)
    if h_var is None:
        raise ForecastError(f"{path}: no bathymetry {name} (the s-level depths need it)")
    return h_var


def land_mask(ds, dims) -> np.ndarray | None:
    """True at water on `dims` (mask_rho/u/v/psi, or a land flag), None when the file has no mask there."""
    for var in ds.variables.values():
        if var.dimensions == tuple(dims) and (var.name.startswith("mask") or
                                              "land" in text(var, "flag_meanings").lower()):
            return decoded(var) > 0.5
    return None


def stretching(vstretching: int, s: np.ndarray, theta_s: float, theta_b: float, path: Path) -> np.ndarray:
    """Cs_r from the stretching parameters (ROMS set_scoord)."""
    if vstretching == 1:
        if theta_s == 0:
            return s.copy()
        return ((1 - theta_b) * np.sinh(theta_s * s) / np.sinh(theta_s)
                + theta_b * (np.tanh(theta_s * (s + 0.5)) / (2 * np.tanh(0.5 * theta_s)) - 0.5))
    if vstretching in (2, 4):
        csur = (1 - np.cosh(theta_s * s)) / (np.cosh(theta_s) - 1) if theta_s > 0 else -s ** 2
        if vstretching == 4:
            return (np.exp(theta_b * csur) - 1) / (1 - np.exp(-theta_b)) if theta_b > 0 else csur
        if theta_b <= 0:
            return csur
        cbot = np.sinh(theta_b * (s + 1)) / np.sinh(theta_b) - 1
        mu = (s + 1) * (1 + (1 - (s + 1)))      # Aweight = Bweight = 1
        return mu * csur + (1 - mu) * cbot
    raise ForecastError(f"{path}: Vstretching {vstretching} is not one GENIoS computes (1, 2, 4): give Cs_r")


def level_depths(vtransform: int, s, c, hc: float, h, zeta) -> np.ndarray:
    """Depths below the surface (K, ...) of the levels over water depth h with surface zeta."""
    s = np.asarray(s, dtype=float).reshape(-1, *([1] * np.ndim(h)))
    c = np.asarray(c, dtype=float).reshape(s.shape)
    if vtransform == 1:
        big_s = hc * s + (h - hc) * c
        z = big_s + zeta * (1 + big_s / h)
    else:
        z = zeta + (zeta + h) * (hc * s + h * c) / (hc + h)
    return zeta - z


class RomsFile:
    kind = "ROMS s-level model"

    def __init__(self, path: Path):
        self.path = path = Path(path)
        self.ds = ds = open_nc(path)
        try:
            self._read_grid(ds, path)
        except Exception:
            ds.close()
            raise

    def _read_grid(self, ds, path: Path) -> None:
        scoord = s_coordinate(ds)
        terms = formula_terms(scoord)
        self.s_dim = scoord.dimensions[0]
        self.u, self.v = self.velocities(ds, path)
        self.time_dim = time_dimension(ds, self.u, path)
        h_var = bathymetry(ds, path)
        self.rho_dims = h_var.dimensions
        self.lon, self.lat, layout = horizontal(ds, h_var, *self.rho_dims, path)
        if layout == "grid":
            self.lon, self.lat = np.meshgrid(self.lon, self.lat)
        self.layout = "curvilinear"
        self.h = decoded(h_var).astype(float)
        zeta_name = terms.get("eta", "zeta")
        self.zeta = ds.variables.get(zeta_name)
        self.s = decoded(scoord).astype(float)
        if "Vtransform" in ds.variables:
            self.vtransform = int(round(packed_scalar(ds, "Vtransform", path)))
        else:
            self.vtransform = 2 if text(scoord, "standard_name").endswith("g2") else 1
        if self.vtransform not in (1, 2):
            raise ForecastError(f"{path}: Vtransform {self.vtransform} is not 1 or 2")
        self.hc = packed_scalar(ds, terms.get("depth_c", "hc"), path)
        c_var = ds.variables.get(terms.get("C", "Cs_r"))
        c = decoded(c_var).astype(float) if c_var is not None else None
        if c is None or not np.all(np.isfinite(c)):
            vstretching = int(round(packed_scalar(ds, "Vstretching", path))) if "Vstretching" in ds.variables else 1
            c = stretching(vstretching, self.s, packed_scalar(ds, "theta_s", path),
                           packed_scalar(ds, "theta_b", path), path)
            self.cs_source = f"computed (Vstretching {vstretching})"
        else:
            self.cs_source = "from the file"
        self.c = c
        angle = stored_angle(ds, self.rho_dims, path)
        self.angle = np.zeros(self.h.shape) if angle is None else angle
        self.mask_rho = land_mask(ds, self.rho_dims)
        self.mask_u = land_mask(ds, self.u.dimensions[2:])
        self.mask_v = land_mask(ds, self.v.dimensions[2:])
        self.scale = speed_to_mps(self.u, path), speed_to_mps(self.v, path)
        self.times_s = record_times(ds, self.time_dim, path)
        if self.times_s.size == 0:
            raise ForecastError(f"{path}: no time records")
        self.issued_s = issue_time(ds, self.times_s)
        self.rows, self.cols = slice(None), slice(None)

    @staticmethod
    def velocities(ds, path: Path):
        def find(standard_names, field, name):
            for var in ds.variables.values():
                if var.ndim == 4 and (text(var, "standard_name").lower() in standard_names
                                      or text(var, "field").lower().startswith(field)):
                    return var
            var = ds.variables.get(name)
            return var if var is not None and var.ndim == 4 else None
        u, v = find(GRID_X, "u-velocity", "u"), find(GRID_Y, "v-velocity", "v")
        if u is None or v is None:
            raise ForecastError(f"{path}: an s-level ROMS file without 3-D u/v (sea_water_x/y_velocity, "
                                "field u-velocity/v-velocity)")
        return u, v

    def crop(self, rows: slice, cols: slice) -> None:
        self.rows, self.cols = rows, cols

    def _zeta(self, k: int) -> np.ndarray:
        if self.zeta is None:
            return np.zeros(self.h.shape)
        z = decoded(self.zeta, (k,) + (slice(None),) * (self.zeta.ndim - 1)).astype(float)
        return np.where(np.isfinite(z), z, 0.0)

    def _face_means(self, var, scale, mask, axis: int, k: int, zeta, top: float, bottom: float) -> np.ndarray:
        """The band mean at each u (axis 1) or v (axis 0) face; 0 at masked (land) faces."""
        levels = in_mps(decoded(var, (k, slice(None), slice(None), slice(None))), scale)
        n = levels.shape[1 + axis]
        h, zeta = self.h, zeta

        def at_faces(a):   # the mean of the two rho points either side, the last face beyond: its one
            lo = np.take(a, np.arange(n), axis=axis, mode="clip")
            hi = np.take(a, np.arange(1, n + 1), axis=axis, mode="clip")
            return 0.5 * (lo + hi)
        same = var.dimensions[2:] == tuple(self.rho_dims)
        hf, zf = (h, zeta) if same else (at_faces(h), at_faces(zeta))
        depths = level_depths(self.vtransform, self.s, self.c, self.hc, hf, zf)
        k_levels = levels.shape[0]
        mean = band_mean(depths.reshape(k_levels, -1), levels.reshape(k_levels, -1), top, bottom,
                         (hf + zf).ravel()).reshape(levels.shape[1:])
        if mask is not None:
            mean = np.where(mask, mean, 0.0)
        return mean

    def frame(self, k: int, top: float, bottom: float):
        zeta = self._zeta(k)
        ub = self._face_means(self.u, self.scale[0], self.mask_u, 1, k, zeta, top, bottom)
        vb = self._face_means(self.v, self.scale[1], self.mask_v, 0, k, zeta, top, bottom)
        ny, nx = self.h.shape
        if self.u.dimensions[2:] == tuple(self.rho_dims):
            ur, vr = ub, vb
        else:
            ur = np.full((ny, nx), np.nan)
            m = min(ub.shape[1] - 1, nx - 1)
            ur[:, 1:m + 1] = 0.5 * (ub[:ny, :m] + ub[:ny, 1:m + 1])
            vr = np.full((ny, nx), np.nan)
            m = min(vb.shape[0] - 1, ny - 1)
            vr[1:m + 1, :] = 0.5 * (vb[:m, :nx] + vb[1:m + 1, :nx])
        east, north = rotate(ur, vr, self.angle)
        if self.mask_rho is not None:
            east, north = np.where(self.mask_rho, east, np.nan), np.where(self.mask_rho, north, np.nan)
        return east[self.rows, self.cols], north[self.rows, self.cols]

    def profile(self, k: int, row: int, col: int):
        """(depths, east, north) at a rho point's nearest u and v faces (east of it, north of it)."""
        r, c = np.arange(self.h.shape[0])[self.rows][row], np.arange(self.h.shape[1])[self.cols][col]
        u = in_mps(decoded(self.u, (k, slice(None), min(r, self.u.shape[2] - 1), min(c, self.u.shape[3] - 1))),
                   self.scale[0])
        v = in_mps(decoded(self.v, (k, slice(None), min(r, self.v.shape[2] - 1), min(c, self.v.shape[3] - 1))),
                   self.scale[1])
        depths = level_depths(self.vtransform, self.s, self.c, self.hc, self.h[r, c], self._zeta(k)[r, c]).ravel()
        east, north = rotate(u, v, self.angle[r, c])
        return depths, east, north
