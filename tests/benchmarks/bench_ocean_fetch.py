"""Benchmark: fetching a 2-day regional subset of a 3-D model from a local OPeNDAP server into the forecast folder.

The real CMEMS clip (../shared/data/ocean3d/cmt_dataset_french_coast.nc: 22 z-levels,
daily) is served by xpublish-opendap on 127.0.0.1; `fetch_in_child` takes the Bay of
Biscay box and the records from 12 h before to 2 days after 2025-02-08 06:00, checks
them and writes the local cycle, in a child process as the engine's fetcher does. The
baseline, in the same run: the same subset read from the local file and written with
netCDF4 (no server, no checks, no child process).

The same for met.no's Nordic-4km ROMS (../shared/data/ocean3d/opendrift_Nordic_subset.nc:
35 s-levels, rotated grid, packed int16, about 100 variables): the box off Lofoten and
the records from 12 h before to 2 days after 2016-02-02 12:00 (all 3 daily means); its
baseline, the same fetch_cycle reading the local file itself (no server, no child). And
NOAA SFBOFS FVCOM (gridded_tri_grid_example-FVCOM.nc) over a box in San Francisco Bay.

    python tests/benchmarks/bench_ocean_fetch.py          # human summary
    python tests/benchmarks/bench_ocean_fetch.py --json   # {"figures": [...]}
"""
from __future__ import annotations

import statistics
import sys
import tempfile
import time
from pathlib import Path

import netCDF4
import numpy as np
import xarray as xr

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from engine.flow.fetch import fetch_cycle, fetch_in_child  # noqa: E402
from tests.flow.opendap_server import opendap_server, servable  # noqa: E402
from tests.benchmarks.figures import arguments, show  # noqa: E402

DATA = ROOT.parent / "shared" / "data" / "ocean3d" / "cmt_dataset_french_coast.nc"
BAY = (45.5, 47.8, -5.0, -1.5)
NOW = 1738994400.0          # 2025-02-08 06:00 Z
REPEATS = 3
NORDIC = DATA.parent / "opendrift_Nordic_subset.nc"
LOFOTEN = (67.2, 67.5, 13.5, 14.6)
NORDIC_NOW = 1454414400.0   # 2016-02-02 12:00 Z
FVCOM = DATA.parent / "gridded_tri_grid_example-FVCOM.nc"
RICHARDSON = (37.862, 37.885, -122.51, -122.48)
FVCOM_NOW = 1716433200.0    # 2024-05-23 03:00 Z


def figure(name, value, unit, baseline_name, baseline_value, ratio, target):
    return {"name": name, "value": round(value, 4), "unit": unit,
            "baseline": {"name": baseline_name, "value": round(baseline_value, 4)},
            "ratio": round(ratio, 2), "target": target}


def local_copy(out: Path) -> None:
    with netCDF4.Dataset(DATA) as src, netCDF4.Dataset(out, "w") as dst:
        src.set_auto_maskandscale(False)
        lat, lon = src["latitude"][:], src["longitude"][:]
        rows = np.flatnonzero((lat >= BAY[0]) & (lat <= BAY[1]))
        cols = np.flatnonzero((lon >= BAY[2]) & (lon <= BAY[3]))
        sel = {"time": slice(2, 5), "depth": slice(None), "latitude": slice(rows[0], rows[-1] + 1),
               "longitude": slice(cols[0], cols[-1] + 1)}
        for name, var in src.variables.items():
            for d in var.dimensions:
                if d not in dst.dimensions:
                    dst.createDimension(d, len(range(*sel[d].indices(len(src.dimensions[d])))))
            new = dst.createVariable(name, var.dtype, var.dimensions)
            new.set_auto_maskandscale(False)
            new[...] = var[tuple(sel[d] for d in var.dimensions)] if var.dimensions else var[...]


def main() -> int:
    args = arguments(__doc__).parse_args()
    if not DATA.is_file():
        print(f"{DATA}: not here (../shared/data): nothing to fetch", file=sys.stderr)
        return 1
    served = xr.open_dataset(DATA, mask_and_scale=False, decode_times=False)
    fetch_s, copy_s = [], []
    with tempfile.TemporaryDirectory(prefix="genios-bench-fetch-") as tmp, opendap_server({"cmems": served}) as url:
        for i in range(REPEATS):
            folder = Path(tmp) / f"fetch{i}"
            folder.mkdir()
            start = time.perf_counter()
            written = fetch_in_child(url("cmems"), folder, BAY, NOW, 2.0, prefix="cmems")
            fetch_s.append(time.perf_counter() - start)
            start = time.perf_counter()
            local_copy(Path(tmp) / f"copy{i}.nc")
            copy_s.append(time.perf_counter() - start)
        size_mb = written.stat().st_size / 1e6
    ours, base = statistics.median(fetch_s), statistics.median(copy_s)
    figures = [figure(f"fetch of a 2-day regional subset ({size_mb:.1f} MB) from a local OPeNDAP server, checked, "
                      "in a child process (median of 3)", ours, "s",
                      "the same subset copied from the local file with netCDF4", base, base / ours, "<= 10 s")]
    if NORDIC.is_file():
        figures.append(model_figure("ROMS s-level (Nordic-4km off Lofoten)", NORDIC, LOFOTEN, NORDIC_NOW, "nordic"))
    if FVCOM.is_file():
        figures.append(model_figure("FVCOM (SFBOFS, 10 hourly records)", FVCOM, RICHARDSON, FVCOM_NOW, "sfbofs"))
    show(figures, args.json)
    return 0


def model_figure(label: str, path: Path, region, now: float, prefix: str) -> dict:
    """A fetch of `path` served as xpublish-opendap can (servable), beside the same fetch_cycle of the file."""
    served = servable(xr.open_dataset(path, mask_and_scale=False, decode_times=False))
    fetch_s, local_s = [], []
    with tempfile.TemporaryDirectory(prefix="genios-bench-fetch-") as tmp, opendap_server({prefix: served}) as url:
        for i in range(REPEATS):
            folder, local = Path(tmp) / f"fetch{i}", Path(tmp) / f"local{i}"
            folder.mkdir()
            local.mkdir()
            start = time.perf_counter()
            written = fetch_in_child(url(prefix), folder, region, now, 2.0, prefix=prefix)
            fetch_s.append(time.perf_counter() - start)
            start = time.perf_counter()
            fetch_cycle(str(path), local, region, now, 2.0, prefix=prefix)
            local_s.append(time.perf_counter() - start)
        size_mb = written.stat().st_size / 1e6
    ours, base = statistics.median(fetch_s), statistics.median(local_s)
    return figure(f"fetch of a 2-day {label} region ({size_mb:.2f} MB) from a local "
                  "OPeNDAP server, checked, in a child process (median of 3)", ours, "s",
                  "the same fetch_cycle reading the local file (no server)", base, base / ours, "<= 10 s")


if __name__ == "__main__":
    raise SystemExit(main())
