"""Benchmark: GENIoS waypoint generation for the next 24 h (prediction + waypoints) at Gray's Reef.

One plan_genios call in an M2 tide + along-shelf residual (the flow spec's
documented example), RK4 at 60 s. The baseline is the same plan with the plain
one-step-at-a-time RK4 loop (integrator="stepwise"), measured in the same run.
Target: under 0.5 s per plan.

    python tests/benchmarks/bench_waypoints.py          # human summary
    python tests/benchmarks/bench_waypoints.py --json   # {"figures": [...]}; ratio = baseline / value
"""
from __future__ import annotations

import argparse
import json
import statistics
import time
from datetime import datetime, timezone

from engine.flow.spec import flow_from_spec
from engine.gplan.model import GliderModel, Mission
from engine.gplan.tracking import plan_genios

SHELF_FLOW = {
    "type": "sum",
    "fields": [
        {"type": "tide", "major_mps": 0.2, "minor_mps": -0.05, "major_axis_deg": 300,
         "epoch": "2023-03-01T00:00:00Z", "reference": [31.4, -80.9],
         "amplitude_gradient_per_km": [-0.00866, 0.005], "phase_gradient_deg_per_km": [0.173, -0.1]},
        {"type": "uniform", "speed_mps": 0.05, "toward_deg": 30},
        {"type": "jet", "center": [31.265, -80.627], "toward_deg": 30, "peak_mps": 0.10, "width_m": 40000},
    ],
}
FIX = (31.35, -80.55)
FIX_TIME_S = datetime(2023, 3, 14, 9, 30, tzinfo=timezone.utc).timestamp()
MISSION = Mission("virtual_mooring", ((31.3, -80.1333),), radius_m=500.0)  # the 2023 journey-1 target


def median_time_s(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print one JSON object of figures")
    args = parser.parse_args()

    flow = flow_from_spec(SHELF_FLOW)
    glider = GliderModel()

    def plan(integrator):
        return plan_genios(FIX, FIX_TIME_S, MISSION, 0, glider, flow, horizon_s=24 * 3600, integrator=integrator)

    fast_plan, slow_plan = plan("sweeps"), plan("stepwise")  # warm up, and check they agree
    fast = median_time_s(lambda: plan("sweeps"), 7)
    slow = median_time_s(lambda: plan("stepwise"), 3)
    figure = {
        "name": "genios waypoints for 24 h (6 legs, RK4 60 s, tide + residual)",
        "value": round(fast, 4),
        "unit": "s",
        "baseline": {"name": "same plan, plain stepwise RK4 loop", "value": round(slow, 4)},
        "ratio": round(slow / fast, 1),
        "target": "< 0.5 s",
    }
    if args.json:
        print(json.dumps({"figures": [figure]}))
        return 0
    lat, lon, _ = fast_plan.predicted_surfacing
    lat2, lon2, _ = slow_plan.predicted_surfacing
    print(f"{figure['name']}: {fast * 1000:.1f} ms (target {figure['target']})")
    print(f"  baseline, {figure['baseline']['name']}: {slow * 1000:.0f} ms -> {figure['ratio']}x faster")
    print(f"  {len(fast_plan.waypoints)} waypoints; next surfacing {lat:.5f}, {lon:.5f} "
          f"(stepwise: {lat2:.5f}, {lon2:.5f}); warnings: {len(fast_plan.warnings)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
