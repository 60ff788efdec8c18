"""Which reader a forecast file needs: an unstructured mesh (ADCIRC) or a regular grid.

Told apart by what the file holds (UGRID mesh metadata or an element table; 1-D
longitude/latitude axes), never by its name, so `genios flow sample --model F`
and a forecast folder take any of them.
"""
from __future__ import annotations

from pathlib import Path
from typing import Sequence

from engine.flow.adcirc import Region, is_mesh_file, read_adcirc
from engine.flow.forecast import ForecastError
from engine.flow.grid import is_grid_file, read_grid
from engine.flow.ncfile import open_nc
from engine.flow.unstructured import DEFAULT_MAX_FRAMES

KINDS = ("auto", "adcirc", "grid")


def file_kind(path: Path) -> str:
    """"adcirc" or "grid"; ForecastError for a file that is neither."""
    ds = open_nc(path)
    try:
        if is_mesh_file(ds):
            return "adcirc"
        if is_grid_file(ds):
            return "grid"
    finally:
        ds.close()
    raise ForecastError(f"{path}: neither an ADCIRC mesh (no mesh_topology or element table) nor a "
                        "longitude/latitude grid of currents")


def read_forecast(paths: Sequence[Path | str], region: Region | None = None, *, kind: str = "auto",
                  max_frames: int = DEFAULT_MAX_FRAMES):
    """The forecast in `paths` (forecast cycles of one model, joined on one time axis)."""
    paths = [Path(p) for p in paths]
    if not paths:
        raise ForecastError("no forecast files given")
    if kind not in KINDS:
        raise ValueError(f"kind must be one of {', '.join(KINDS)}")
    if kind == "auto":
        kinds = {p: file_kind(p) for p in paths}
        if len(set(kinds.values())) > 1:
            mesh = next(p for p, k in kinds.items() if k == "adcirc")
            grid = next(p for p, k in kinds.items() if k == "grid")
            raise ForecastError(f"{grid}: a grid, but {mesh} is an ADCIRC mesh: give the files of one model")
        kind = kinds[paths[0]]
    reader = read_adcirc if kind == "adcirc" else read_grid
    return reader(paths, region, max_frames=max_frames)
