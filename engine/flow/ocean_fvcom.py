"""FVCOM on sigma layers: u/v on the unstructured mesh's elements, depths from siglay, h and zeta at its nodes.

A layer's depth below the surface at a node is -siglay (h + zeta) (siglay runs from
0 at the surface to -1 at the bottom); an element's is the mean of its three nodes
(FVCOM's own node-to-element rule), and so is its water depth h + zeta. `nv` lists
each element's nodes, 1-based. An element with wet_cells 0 is dry: no value. FVCOM's
u/v are constant over an element (its control volume), so the field is too: a point
takes the value of the element it is in, exactly the stored one at its centroid.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from engine.flow.depth_mean import band_mean
from engine.flow.forecast import ForecastError
from engine.flow.ncfile import in_mps, issue_time, open_nc, read_raw, speed_to_mps, text, variable_by
from engine.flow.ocean_axes import (
    EAST, NORTH, SIGMA_COORDINATES, decoded, is_lat, is_lon, record_times, time_dimension,
)


def sigma_layers(ds):
    for var in ds.variables.values():
        if text(var, "standard_name").lower() in SIGMA_COORDINATES and var.ndim in (1, 2):
            dim = var.dimensions[0]
            if any(dim in v.dimensions for v in ds.variables.values() if v.ndim == 3 and v.name in ("u", "v")) \
                    or dim == "siglay":
                return var
    return None


def is_fvcom_file(ds) -> bool:
    return sigma_layers(ds) is not None and "nv" in ds.variables


class FvcomFile:
    kind = "FVCOM sigma-layer model"
    layout = "elements"

    def __init__(self, path: Path):
        self.path = path = Path(path)
        self.ds = ds = open_nc(path)
        try:
            self._read_mesh(ds, path)
        except Exception:
            ds.close()
            raise

    @classmethod
    def mesh(cls, ds, path: Path) -> "FvcomFile":
        """The mesh (nodes, elements, sigma, h) of a dataset already open, remote or local."""
        self = cls.__new__(cls)
        self.path, self.ds = Path(path), ds
        self._read_mesh(ds, self.path)
        return self

    def _read_mesh(self, ds, path: Path) -> None:
        sig = sigma_layers(ds)
        self.u = variable_by(ds, standard_names=EAST, names=("u",))
        self.v = variable_by(ds, standard_names=NORTH, names=("v",))
        if self.u is None or self.v is None or self.u.ndim != 3 or self.u.dimensions[1] != sig.dimensions[0]:
            raise ForecastError(f"{path}: no eastward/northward velocity on ({sig.dimensions[0]}, element)")
        self.time_dim = time_dimension(ds, self.u, path)
        self.elem_dim = self.u.dimensions[2]
        nv = read_raw(ds.variables["nv"]).astype(np.int64)
        if nv.shape[0] == 3 and nv.shape[1] != 3:
            nv = nv.T
        self.base = 1 if nv.min() == 1 else 0
        self.nodes = nv - self.base                       # 1-based in every FVCOM file seen
        node_dim = sig.dimensions[-1] if sig.ndim == 2 else None
        lon = next((v for v in ds.variables.values() if v.ndim == 1 and is_lon(v) and
                    (node_dim is None or v.dimensions[0] == node_dim) and v.dimensions[0] != self.elem_dim), None)
        lat = next((v for v in ds.variables.values() if v.ndim == 1 and is_lat(v) and
                    v.dimensions == (lon.dimensions if lon is not None else ())), None)
        if lon is None or lat is None:
            raise ForecastError(f"{path}: no node longitude/latitude")
        self.node_dim = lon.dimensions[0]
        node_lon = decoded(lon).astype(float)
        self.node_lon = np.where(node_lon > 180, node_lon - 360, node_lon)
        self.node_lat = decoded(lat).astype(float)
        if self.nodes.max() >= self.node_lon.size or self.nodes.min() < 0:
            raise ForecastError(f"{path}: nv names nodes the mesh does not have")
        sigma = decoded(sig).astype(float)
        if sigma.ndim == 1:
            sigma = np.repeat(sigma[:, None], self.node_lon.size, axis=1)
        if text(sig, "positive").lower() == "down" or np.nanmean(sigma) > 0:
            sigma = -np.abs(sigma)
        self.sigma = sigma                       # (K, node), <= 0
        h_var = ds.variables.get("h")
        if h_var is None:
            raise ForecastError(f"{path}: no bathymetry h (the sigma-layer depths need it)")
        self.h = decoded(h_var).astype(float)
        self.zeta = ds.variables.get("zeta")
        self.wet = ds.variables.get("wet_cells")
        self.scale = speed_to_mps(self.u, path), speed_to_mps(self.v, path)
        self.times_s = record_times(ds, self.time_dim, path)
        if self.times_s.size == 0:
            raise ForecastError(f"{path}: no time records")
        self.issued_s = issue_time(ds, self.times_s)
        self.elements = np.arange(self.nodes.shape[0])
        # for open_cycles' "same mesh" check
        self.lon, self.lat = self.node_lon, self.node_lat

    def crop(self, elements: np.ndarray) -> None:
        self.elements = elements

    def _depths(self, k: int):
        zeta = np.zeros(self.h.shape) if self.zeta is None else decoded(self.zeta, (k, slice(None))).astype(float)
        zeta = np.where(np.isfinite(zeta), zeta, 0.0)
        total = self.h + zeta                                     # at the nodes
        nodes = self.nodes[self.elements]
        depth = (-self.sigma * total)[:, nodes].mean(axis=2)      # (K, element)
        return depth, total[nodes].mean(axis=1)

    def _levels(self, k: int):
        out = []
        for var, scale in ((self.u, self.scale[0]), (self.v, self.scale[1])):
            a = in_mps(decoded(var, (k, slice(None), slice(None))), scale)[:, self.elements]
            if self.wet is not None:
                wet = read_raw(self.wet, (k, slice(None)))[self.elements] != 0
                a = np.where(wet, a, np.nan)
            out.append(a)
        return out

    def frame(self, k: int, top: float, bottom: float):
        depth, water = self._depths(k)
        u, v = self._levels(k)
        return band_mean(depth, u, top, bottom, water), band_mean(depth, v, top, bottom, water)

    def profile(self, k: int, element: int):
        depth, _ = self._depths(k)
        u, v = self._levels(k)
        return depth[:, element], u[:, element], v[:, element]
