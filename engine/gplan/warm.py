"""Compile the A* search's kernels (engine/gplan/kernels.py) into numba's cache, once: `make venv` runs it.

Compiled on first use, they take some twenty seconds of CPU; cached beside their source they load in under
one. Without this, the first search in every process that finds no cache yet compiles them (on a fresh clone:
each test worker, and every `genios` process that plans A* before one has written it). Small routes through
a tide plus a jet (the bound tile by tile), a tidal stream (the bound from the largest currents anywhere) and
a jet alone (a steady flow) reach every kernel, with the types the engine gives them.

    python -m engine.gplan.warm
"""
from __future__ import annotations

import argparse
import sys
import time

from engine.flow.spec import flow_from_spec
from engine.geo import destination
from engine.gplan.astar import AstarSettings, plan_route
from engine.gplan.model import GliderModel

CENTRE = (32.0, -65.0)
_JET = {"type": "jet", "center": list(CENTRE), "toward_deg": 0.0, "peak_mps": 0.4, "width_m": 8000.0,
        "profile": "gaussian"}
FLOWS = {
    "a tide and a jet": {"type": "sum", "fields": [
        {"type": "tide", "major_mps": 0.2, "minor_mps": 0.1, "major_axis_deg": 30.0}, _JET]},
    "a tidal stream": {"type": "tidal_stream", "period_s": 44712, "field": _JET},
    "a jet": _JET,
}


def main(argv=None) -> int:
    argparse.ArgumentParser(prog="python -m engine.gplan.warm", description=__doc__.splitlines()[0]).parse_args(argv)
    began = time.process_time()
    glider = GliderModel(speed_mps=0.3)
    start, target = destination(*CENTRE, 270.0, 15e3), destination(*CENTRE, 90.0, 15e3)
    settings = AstarSettings(cells=16, margin_km=10, horizon_days=2, refine=1, optimise_headings=False)
    for name, spec in FLOWS.items():
        try:
            route = plan_route(tuple(float(v) for v in start), 1.7e9, tuple(float(v) for v in target), 500.0, glider,
                               flow_from_spec(spec), settings)
        except Exception as e:     # numba missing or failing to compile: one line, not a traceback
            print(f"warm: planning through {name} failed: {type(e).__name__}: {str(e).splitlines()[0]}",
                  file=sys.stderr)
            return 1
        if not route.feasible:
            print(f"warm: no route through {name}: {route.reason}", file=sys.stderr)
            return 1
    print(f"A* kernels compiled into numba's cache ({time.process_time() - began:.0f} s CPU)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
