"""Benchmark: a 3-D ocean model (200 x 200 columns x 40 z-levels x 24 records) averaged over a dive band.

A real netCDF file is written (float32 uo/vo, CMEMS-like, levels 0-1500 m, the
columns cut by a sloping sea floor as fill values), then read with
engine.flow.ocean_model averaged over 0-1000 m. Each figure has a baseline measured
in the same run:

- depth-averaging all 24 records (read + band mean of every column, through the
  field's frame cache) vs the Rutgers Glider Guidance System's method done with
  vectorised numpy: each profile interpolated onto 1 m bins, then the bins' mean
  (timed on 6 records and scaled, to keep the run under 2 minutes); the figure's
  name gives the largest difference between the two (m/s);
- peak memory traced (tracemalloc) while depth-averaging the 24 records vs the
  subset's own size (24 x 40 x 200 x 200 x 2 float32);
- lookups along particle tracks afterwards vs the same lookups on a 2-D grid
  forecast (GridForecast) holding the same depth-averaged records.

    python tests/benchmarks/bench_ocean_model.py          # human summary
    python tests/benchmarks/bench_ocean_model.py --json   # {"figures": [...]}
"""
from __future__ import annotations

import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

import netCDF4
import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from engine.flow.grid import GridForecast  # noqa: E402
from engine.flow.ocean_model import read_ocean_model  # noqa: E402
from tests.benchmarks.figures import arguments, show  # noqa: E402

NY = NX = 200
NZ, NT = 40, 24
BAND = (0.0, 1000.0)
T0 = 1_700_000_000.0
N_PARTICLES, N_STEPS = 10_000, 100
BASELINE_RECORDS = 6      # the 1 m bins take ~50x longer: timed on 6 of the 24 records, scaled to 24


def figure(name, value, unit, baseline_name, baseline_value, ratio, target):
    return {"name": name, "value": round(value, 4 if value < 100 else 0), "unit": unit,
            "baseline": {"name": baseline_name, "value": round(baseline_value, 4 if baseline_value < 100 else 0)},
            "ratio": round(ratio, 2), "target": target}


def write_model(path: Path):
    depths = np.concatenate([np.linspace(0, 100, 21), np.geomspace(120, 1500, NZ - 21)])
    lon = np.linspace(-70.0, -66.0, NX)
    lat = np.linspace(38.0, 42.0, NY)
    floor = np.linspace(50.0, 2000.0, NX)[None, :].repeat(NY, 0)       # a shelf sloping east
    rng = np.random.default_rng(4)
    with netCDF4.Dataset(path, "w") as ds:
        for d, n in (("time", NT), ("depth", NZ), ("latitude", NY), ("longitude", NX)):
            ds.createDimension(d, n)
        t = ds.createVariable("time", "f8", ("time",))
        t.units, t.standard_name = "seconds since 1970-01-01", "time"
        t[:] = T0 + 3600.0 * np.arange(NT)
        z = ds.createVariable("depth", "f4", ("depth",))
        z.units, z.positive, z.standard_name = "m", "down", "depth"
        z[:] = depths
        for name, sn, vals in (("longitude", "longitude", lon), ("latitude", "latitude", lat)):
            var = ds.createVariable(name, "f8", (name,))
            var.standard_name, var.units = sn, f"degrees_{'east' if sn == 'longitude' else 'north'}"
            var[:] = vals
        below = depths[:, None, None] > floor[None]
        for name, sn in (("uo", "eastward_sea_water_velocity"), ("vo", "northward_sea_water_velocity")):
            var = ds.createVariable(name, "f4", ("time", "depth", "latitude", "longitude"),
                                    fill_value=np.float32(9.96921e36))
            var.standard_name, var.units = sn, "m s-1"
            var.set_auto_maskandscale(False)
            base = rng.normal(0, 0.2, (NY, NX)).astype(np.float32)
            for k in range(NT):
                a = (base[None] * np.exp(-depths[:, None, None] / 300.0) * np.cos(k / 4.0)
                     + 0.05).astype(np.float32)
                a[below] = np.float32(9.96921e36)
                var[k] = a
    return depths, floor


def one_metre_bins(path: Path, top: float, bottom: float, records: int):
    """GGS's way: every profile onto 1 m bins (linear between levels, held at the ends, none below the last
    valid level's... held there too, as the issue asks), cut at the band, the bins' mean."""
    bins = np.arange(top, bottom, 1.0) + 0.5
    out = []
    with netCDF4.Dataset(path) as ds:
        ds.set_auto_maskandscale(False)
        depths = ds["depth"][:].astype(float)
        k = np.clip(np.searchsorted(depths, bins, side="right") - 1, 0, depths.size - 2)
        w = np.clip((bins - depths[k]) / (depths[k + 1] - depths[k]), 0.0, 1.0)
        for j in range(records):
            pair = []
            for name in ("uo", "vo"):
                a = ds[name][j].astype(float).reshape(NZ, -1)
                a[a > 1e30] = np.nan
                # hold the deepest valid value below it (forward fill down the column)
                last = np.where(np.isfinite(a), np.arange(NZ)[:, None], 0)
                last = np.maximum.accumulate(last, axis=0)
                a = np.take_along_axis(a, last, axis=0)
                binned = a[k] * (1 - w)[:, None] + a[k + 1] * w[:, None]
                pair.append(binned.mean(axis=0).reshape(NY, NX))
            out.append(pair)
    return out


def main() -> int:
    args = arguments(__doc__).parse_args()
    figures = []
    with tempfile.TemporaryDirectory(prefix="genios-bench-ocean-") as tmp:
        path = Path(tmp) / "model.nc"
        write_model(path)
        subset_mb = NT * NZ * NY * NX * 2 * 4 / 1e6

        field = read_ocean_model([path], depth_m=BAND, max_frames=NT)
        tracemalloc.start()
        start, cpu = time.perf_counter(), time.process_time()
        frames = [field.frames.get(j) for j in range(NT)]
        ours_s, ours_cpu = time.perf_counter() - start, time.process_time() - cpu
        _, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()

        start = time.perf_counter()
        binned = one_metre_bins(path, *BAND, BASELINE_RECORDS)
        bins_s = (time.perf_counter() - start) * NT / BASELINE_RECORDS
        worst = max(np.nanmax(np.abs(frames[j][i] - binned[j][i])) for j in range(BASELINE_RECORDS) for i in range(2))
        figures.append(figure(f"depth-averaging {NY}x{NX} columns x {NZ} levels x {NT} records over "
                              f"{BAND[0]:g}-{BAND[1]:g} m (largest difference from 1 m bins {worst:.1e} m/s; "
                              f"{ours_cpu:.2f} s of CPU: the wall time beyond it is the shared machine's)",
                              ours_s, "s", f"1 m bins then their mean (GGS's method), vectorised numpy ({BASELINE_RECORDS} records "
                              f"timed, x{NT // BASELINE_RECORDS})", bins_s,
                              bins_s / ours_s, "<= 2 s"))
        figures.append(figure("peak memory traced while depth-averaging the 24 records", peak / 1e6, "MB",
                              "the subset's own size (float32 u and v)", subset_mb, subset_mb / (peak / 1e6),
                              f"<= {2 * subset_mb:.0f} MB (twice the subset)"))

        # lookups along tracks, every record depth-averaged and cached
        rng = np.random.default_rng(7)
        lat0, lon0 = rng.uniform(38.5, 41.5, N_PARTICLES), rng.uniform(-69.5, -66.5, N_PARTICLES)
        plain = GridForecast(field.lon, field.lat, field.timeline, lambda j: frames[j], field.forecast,
                             max_frames=NT)

        def track(f):
            lat, lon = lat0.copy(), lon0.copy()
            for step in range(N_STEPS):
                s = f.velocity(lat, lon, T0 + 3600.0 + 60.0 * step)
                lat += np.nan_to_num(s.v) * 60.0 / 111_000.0
                lon += np.nan_to_num(s.u) * 60.0 / 80_000.0
        track(field)
        track(plain)          # warm both caches
        start, cpu = time.perf_counter(), time.process_time()
        track(field)
        ours_s, ours_cpu = time.perf_counter() - start, time.process_time() - cpu
        start = time.perf_counter()
        track(plain)
        plain_s = time.perf_counter() - start
        n = N_PARTICLES * N_STEPS
        figures.append(figure(f"lookups along {N_PARTICLES} tracks x {N_STEPS} steps on the depth-averaged model "
                              f"({n / ours_cpu / 1e6:.2f} M points per CPU second)",
                              n / ours_s, "points/s", "the same lookups on a 2-D grid forecast of the same records",
                              n / plain_s, (n / ours_s) / (n / plain_s), ">= 1e6 points/s"))
        field.close()

    show(figures, args.json)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
