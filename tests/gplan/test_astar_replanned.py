"""A* planned again at every surfacing keeps the route it found: a re-plan never drops into a slower basin.

Flown in gsim, the strong jet's plan 32 (132 h, 50 km short of the jet) optimised its
grid route's headings into an extremal arriving at 372.9 h where plan 31, 4 h before
on the same route, had found 361.0 h; the engine then flew the naive pilot for 7 of the
next 9 plans and the glider arrived 2.3 h late. Reduced here (80 km across a 0.75 m/s
jet 5 km wide, a 40-cell grid): the plan from the third surfacing, alone, lands 5 % late.
"""
from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

from engine.checks.safety import SafetyRules
from engine.gplan.astar import AstarSettings
from engine.gplan.model import Mission
from engine.gplan.route import plan_astar, predict_arrival

sys.path.insert(0, str(Path(__file__).resolve().parent))
from jet_sea import GLIDER, at, jet_flow  # noqa: E402

# the schedule gsim's glider keeps and the engine learns (a fix every 4.25 h, not 4.2)
SLOCUM = dataclasses.replace(GLIDER, surfacing_interval_s=243.9 * 60, surface_time_s=11 * 60)
SETTINGS = AstarSettings(cells=40, neighbourhood=3, margin_km=20, horizon_days=10, refine=1)


def test_a_plan_from_the_next_fixes_keeps_the_route_the_last_plan_found():
    flow = jet_flow(peak=0.75, width_m=5000, tide=False)
    start, target = at(270, 40), at(90, 40)
    mission = Mission("virtual_mooring", (target,), 500.0, planner="astar")
    first = plan_astar(start, 0.0, mission, 0, SLOCUM, flow, settings=SETTINGS)
    assert first.route.per_dive, first.route.reason
    # where the glider model flying it surfaces the third time: the engine plans again from there
    _, surfacings = predict_arrival(start, 0.0, mission, 0, SLOCUM, flow, None, rules=SafetyRules(),
                                    route=first.route)
    lat, lon, t = surfacings[3]
    alone = plan_astar((lat, lon), t, mission, 0, SLOCUM, flow, settings=SETTINGS)
    kept = plan_astar((lat, lon), t, mission, 0, SLOCUM, flow, settings=SETTINGS, previous_route=first.route.points)
    # its own grid route leads the heading optimisation into a slower basin (84.6 h against 80.4 h) ...
    assert alone.arrival_s > 1.03 * first.arrival_s
    # ... the last plan's route, optimised again from the fix, keeps the first plan's arrival
    assert kept.arrival_s <= first.arrival_s + 60.0
    assert "from the last plan's route" in kept.route.reason and kept.route.per_dive
