"""Benchmark: ADCIRC forecasts on a 300 000-node mesh: index, lookups, tracks, a 24 h plan, memory.

The mesh is the demo ocean's Gray's Reef shelf at 100 m spacing on the coast
(engine.flow.demo_ocean.shelf_mesh(0.1, 0.005): about 308 000 nodes, 614 000
triangles, EC2001-sized), written as a real fort.64.nc with 48 hourly records of
the shelf flow of config/sim-grays-reef-mooring.yaml, then read back with
engine.flow.adcirc. Each figure has a baseline measured in the same run:

- index build (TriangleLocator on the model's triangles) vs scipy's Delaunay of the
  same nodes with the transforms it sets up on its first query (what
  LinearNDInterpolator builds; it re-triangulates, so it is not usable, but it is
  the cost one would compare with);
- batched cold lookups (locate + barycentric + time blend) vs LinearNDInterpolator
  on the same points (one record, no time blend: a flattering baseline);
- lookups along particle tracks with each particle's last triangle remembered vs
  the same points located cold;
- waypoint generation for 24 h (plan_genios) on the ADCIRC forecast vs the same plan
  on the analytic field the file was sampled from;
- memory for 48 hourly records (the mesh, its index and every record in the frame
  cache, traced with tracemalloc) vs the bare records (48 x nodes x 2 doubles).

    python tests/benchmarks/bench_flow.py          # human summary
    python tests/benchmarks/bench_flow.py --json   # {"figures": [...]}
"""
from __future__ import annotations

import sys
import tempfile
import time
import tracemalloc
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from engine.config import load_config  # noqa: E402
from engine.flow.spec import analytic_twin, flow_from_spec  # noqa: E402
from engine.flow.adcirc import read_adcirc  # noqa: E402
from engine.flow.demo_ocean import shelf_mesh, write_fort64  # noqa: E402
from engine.flow.mesh import TriangleLocator  # noqa: E402
from engine.gplan.model import GliderModel, Mission  # noqa: E402
from engine.gplan.tracking import plan_genios  # noqa: E402
from tests.benchmarks.figures import arguments, show  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_waypoints import median_time_s as median_s  # noqa: E402

START = datetime(2023, 3, 10, tzinfo=timezone.utc)
FIX = (31.40, -80.87)
MISSION = Mission("virtual_mooring", ((31.3, -80.1333),), radius_m=500.0)
N_POINTS = 1_000_000
N_PARTICLES, N_STEPS = 100_000, 20
SCIPY_SAMPLE = 100       # scipy locates ~6e3 points/s here: a sample of the points is timed


def figure(name, value, unit, baseline_name, baseline_value, ratio, target):
    return {"name": name, "value": round(value, 4 if value < 100 else 0), "unit": unit,
            "baseline": {"name": baseline_name, "value": round(baseline_value, 4 if baseline_value < 100 else 0)},
            "ratio": round(ratio, 2), "target": target}


def main() -> int:
    args = arguments(__doc__).parse_args()
    from scipy.interpolate import LinearNDInterpolator
    from scipy.spatial import Delaunay

    # the shelf's true ocean as an analytic field (not the demo ADCIRC file the shipped config now flies on)
    sim = load_config(ROOT / "config" / "sim-grays-reef-mooring.yaml").simulation
    truth = flow_from_spec(analytic_twin(sim.gliders[0].flow_spec))
    mesh = shelf_mesh(coast_spacing_km=0.1, growth=0.005)
    figures = []
    with tempfile.TemporaryDirectory(prefix="genios-bench-flow-") as tmp:
        path = Path(tmp) / "fort.64.nc"
        write_fort64(path, mesh, truth, START, 47.0, step_s=3600.0)   # 48 hourly records

        # 1. index build
        build = median_s(lambda: TriangleLocator(mesh.lon, mesh.lat, mesh.triangles), 3)
        points = np.column_stack([mesh.lon, mesh.lat])
        # scipy's index: the Delaunay triangulation, then the barycentric transforms it sets up on
        # its first query (LinearNDInterpolator pays both before its first answer)
        start = time.perf_counter()
        triangulation = Delaunay(points)
        triangulation.find_simplex(points[:1])
        delaunay = time.perf_counter() - start
        figures.append(figure(f"index build, {mesh.lon.size} nodes / {len(mesh.triangles)} triangles", build, "s",
                              "scipy Delaunay of the same nodes and its first-query set-up", delaunay,
                              delaunay / build, "<= 2 s"))

        # 5. memory (first: the field as the engine holds it, every record read)
        tracemalloc.start()
        field = read_adcirc([path], max_frames=48)
        for j in range(field.timeline.times_s.size):
            field.frames.get(j)
        _, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        bare = 48 * mesh.lon.size * 2 * 8
        memory_figure = figure("memory for 48 hourly records (mesh, index, records; peak)", peak / 1e6, "MB",
                               "the bare records, 48 x nodes x (u, v) doubles", bare / 1e6, peak / bare, "<= 500 MB")

        # 2. batched cold lookups
        rng = np.random.default_rng(1)
        t0 = START.timestamp()
        qlat = rng.uniform(30.6, 32.1, N_POINTS)
        qlon = rng.uniform(-81.2, -79.5, N_POINTS)
        qt = t0 + rng.uniform(0, 47 * 3600, N_POINTS)

        def cold():
            field._hint = None
            return field.velocity(qlat, qlon, qt)
        s = cold()
        ok = float((s.status == 0).mean())
        cold_s = median_s(cold, 2)
        u0 = field.frames.get(0)[:, 0]
        interp = LinearNDInterpolator(triangulation, u0)
        # scipy locates a few thousand points per second: a sample of the points is enough
        few = N_POINTS // SCIPY_SAMPLE
        scipy_s = median_s(lambda: interp(qlon[:few], qlat[:few]), 2) * (N_POINTS / few)
        figures.append(figure(f"batched cold lookups (locate + barycentric + time), {N_POINTS} points, "
                              f"{ok:.0%} on the mesh", N_POINTS / cold_s, "points/s",
                              f"scipy LinearNDInterpolator, the first {few} of the points, one record",
                              N_POINTS / scipy_s,
                              scipy_s / cold_s, ">= 2e5 points/s"))

        # 3. particle tracks with the triangle cache
        plat = rng.uniform(30.9, 31.9, N_PARTICLES)
        plon = rng.uniform(-80.9, -79.8, N_PARTICLES)
        track = [(plat + 0.0003 * k, plon + 0.0004 * k, t0 + 60.0 * k) for k in range(N_STEPS)]

        def along(hinted: bool):
            field._hint = None
            for lat_k, lon_k, t_k in track:
                if not hinted:
                    field._hint = None
                field.velocity(lat_k, lon_k, t_k)
        along(True)
        tracked = median_s(lambda: along(True), 3)
        untracked = median_s(lambda: along(False), 1)
        n = N_PARTICLES * N_STEPS
        figures.append(figure(f"lookups along {N_PARTICLES} particle tracks ({N_STEPS} steps of 60 s), "
                              "last triangle remembered", n / tracked, "points/s",
                              "the same points located cold", n / untracked, untracked / tracked,
                              ">= 1e6 points/s"))

        # 4. waypoint generation for 24 h on the ADCIRC forecast
        glider = GliderModel(speed_mps=0.28, current_correction=True)
        fix_time = t0 + 6 * 3600

        def plan(flow):
            return plan_genios(FIX, fix_time, MISSION, 0, glider, flow, horizon_s=24 * 3600,
                               glider_current=(0.05, 0.08))
        on_mesh, analytic = plan(field), plan(truth)
        plan_s = median_s(lambda: plan(field), 3)
        analytic_s = median_s(lambda: plan(truth), 3)
        miss_m = float(np.hypot(*np.subtract(on_mesh.predicted_surfacing[:2], analytic.predicted_surfacing[:2]))
                       * 111_000)
        figures.append(figure(f"genios waypoints for 24 h on the ADCIRC forecast ({len(on_mesh.waypoints)} "
                              f"waypoints; next surfacing {miss_m:.0f} m from the analytic plan's)", plan_s, "s",
                              "same plan on the analytic field the file was sampled from", analytic_s,
                              analytic_s / plan_s, "< 0.5 s"))
        figures.append(memory_figure)
        field.close()

    show(figures, args.json)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
