"""Which reader a forecast file needs: an unstructured mesh (ADCIRC), a regular grid, or a 3-D ocean model.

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

_WHAT = {"adcirc": "an ADCIRC mesh", "grid": "a grid", "ocean_model": "a 3-D ocean model"}
KINDS = ("auto", "adcirc", "grid", "ocean_model")


def file_kind(path: Path) -> str:
    """"adcirc", "ocean_model" (velocities on depth levels) or "grid"; ForecastError for a file that is none."""
    from engine.flow.ocean_model import model_kind

    ds = open_nc(path)
    try:
        if model_kind(ds) is not None:
            return "ocean_model"
        if is_mesh_file(ds):
            return "adcirc"
        if is_grid_file(ds):
            return "grid"
    finally:
        ds.close()
    raise ForecastError(f"{path}: neither an ADCIRC mesh (no mesh_topology or element table) nor a "
                        "longitude/latitude grid of currents")


def read_forecast(paths: Sequence[Path | str], region: Region | None = None, *, kind: str = "auto",
                  max_frames: int = DEFAULT_MAX_FRAMES, depth_m: tuple[float, float] | None = None):
    """The forecast in `paths` (forecast cycles of one model, joined on one time axis); a 3-D ocean model
    averaged over `depth_m` (default engine.flow.ocean_model.DEFAULT_BAND_M)."""
    paths = [Path(p) for p in paths]
    if not paths:
        raise ForecastError("no forecast files given")
    if kind not in KINDS:
        raise ValueError(f"kind must be one of {', '.join(KINDS)}")
    if kind == "auto":
        kinds = {p: file_kind(p) for p in paths}
        if len(set(kinds.values())) > 1:
            (a, ka), (b, kb) = next(iter(kinds.items())), next((p, k) for p, k in kinds.items()
                                                                if k != kinds[paths[0]])
            raise ForecastError(f"{b}: {_WHAT[kb]}, but {a} is {_WHAT[ka]}: give the files of one model")
        kind = kinds[paths[0]]
    if kind == "ocean_model":
        from engine.flow.ocean_model import DEFAULT_BAND_M, read_ocean_model

        return read_ocean_model(paths, region, depth_m=depth_m or DEFAULT_BAND_M, max_frames=max_frames)
    reader = read_adcirc if kind == "adcirc" else read_grid
    return reader(paths, region, max_frames=max_frames)
