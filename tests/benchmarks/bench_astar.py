"""Benchmark: the A* route planner (planner: astar) on the scenarios of config/, against an independent optimum
and the baselines a pilot would otherwise fly.

Per scenario (config/bench-jet-crossing.yaml, bench-strong-jet.yaml, bench-eddy.yaml, bench-tidal-gate.yaml), every
figure beside a baseline measured in the same run:

- the time-optimal arrival: a refined fan of Pontryagin extremals (RK4, continuous headings,
  the 4 h dive / 12 min drift schedule starting with the drift, as every plan made at a
  surfacing does: tests/gplan/optimum.py, no planner code), in the start's frame and with the
  sphere's east metres (`true_east`, the world the glider model predicts in);
- A* as configured (`genios route --json`): the route's own arrival and the predicted arrival
  (the engine's glider model flying the route, waypoints, dead reckoning and surfacings
  included), each against the optimum (target: within 0.3 %);
- the naive pilot (`genios route --planner naive`: the target as the waypoint at every dive)
  and flow-cancelling tracking (`--planner track`), flown the same way for the whole horizon,
  against A* predicted (target: A* never slower); where one never arrives, how close it got;
- the engine's choice (engine/gplan/choice.py) and its one line;
- plan time: the 200 x 200 search alone (the fastest of SEARCH_RUNS), the heading optimisation,
  and the whole configured plan, each beside one 24 h plan of the straight-line tracker from the
  same fix, the fastest of TRACKER_RUNS and of one beside each search (the machine's speed drifts:
  the ratio is of the two timed in the same minutes; target: the search within 20 x); the search also in CPU
  seconds against the tracker's (the wall clock of a shared machine is mostly the others' load).

Then uniform flow against Zermelo's closed form, and with --energy the energy objective on the
jet crossing (minutes). `genios simulate` figures (flown) are in README.md with their commands.

On the tidal gate (bench-tidal-gate.yaml) also the best crossing on one heading through the water (no
waiting: optimum.py one_heading), the optimum after holding station at the start for 1-3 h, and the
optimum on one and on two headings a dive (optimum.py per_dive_optimum_s: what a goto file commands, and
what a waypoint achieved mid-dive would add).

With --wrong-tide, the tidal gate flown by gsim (the engine in the loop) where gsim's true tide is not the
engine's forecast (its timing, strength or place), beside the same engine with the turn within the first dive
switched off: a plan that turns bets on the forecast's tide.

    python tests/benchmarks/bench_astar.py [--json] [--scenarios jet,strong,eddy,tide] [--energy] [--wrong-tide]
"""
from __future__ import annotations

import argparse
import copy
import dataclasses
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests" / "gplan"))

from engine.config import load_config  # noqa: E402
from engine.flow.analytic import Uniform  # noqa: E402
from engine.geo import LocalFrame, destination  # noqa: E402
from engine.gplan.astar import AstarSettings, duty_speed, plan_route  # noqa: E402
from engine.gplan.choice import plan_fastest  # noqa: E402
from engine.gplan.route import predict_arrival  # noqa: E402
from engine.gplan.tracking import plan_genios  # noqa: E402
from optimum import optimal_arrival_s, per_dive_optimum_s  # noqa: E402

SCENARIOS = {"jet": ROOT / "config" / "bench-jet-crossing.yaml", "strong": ROOT / "config" / "bench-strong-jet.yaml",
             "eddy": ROOT / "config" / "bench-eddy.yaml", "tide": ROOT / "config" / "bench-tidal-gate.yaml"}
WAITING = ("tide",)      # scenarios where timing the tide is the point: the best single heading beside the optimum
HOLDS_H = (1.0, 2.0, 3.0)   # ... and the optimum after holding station at the start this long, which must not beat it
ENERGY_SPEEDS = (0.2, 0.3, 0.4)
TRACKER_RUNS = 5         # the tracker's plan timed this many times, and once more beside each timed search
SEARCH_RUNS = 3          # the search timed as the tracker is, the fastest of a few: once, it is partly the load


def figure(name, value, unit, baseline_name, baseline_value, ratio, target):
    def rnd(x):
        return None if x is None else round(x, 4 if abs(x) < 100 else 3)
    return {"name": name, "value": rnd(value), "unit": unit,
            "baseline": {"name": baseline_name, "value": rnd(baseline_value)},
            "ratio": None if ratio is None else round(ratio, 5), "target": target}


def scenario(path):
    cfg = load_config(path)
    g = cfg.gliders[0]
    sim = cfg.simulation.gliders[0]
    return cfg, g, (sim.start_lat, sim.start_lon), cfg.simulation.start_time_s


def hours(t, t0):
    return None if t is None else (t - t0) / 3600.0


def closest_km(points, target):
    frame = LocalFrame(*target)
    x, y = frame.to_xy(np.array([p[0] for p in points]), np.array([p[1] for p in points]))
    k = int(np.argmin(np.hypot(x, y)))
    return float(np.hypot(x[k], y[k])) / 1000.0, points[k][2]


def run_scenario(key, path, figures, table):
    cfg, g, start, t0 = scenario(path)
    target, radius = g.mission.targets[0], g.mission.radius_m
    settings = g.mission.astar
    horizon_h = settings.horizon_days * 24.0
    name = path.name

    track_plan_s = track_cpu_s = math.inf   # the fastest of TRACKER_RUNS: a 50 ms plan timed once is mostly the load

    def time_tracker():
        nonlocal track_plan_s, track_cpu_s
        clock, cpu = time.perf_counter(), time.process_time()
        plan_genios(start, t0, g.mission, 0, g.glider, g.flow, horizon_s=cfg.horizon_h * 3600, rules=g.safety)
        track_plan_s = min(track_plan_s, time.perf_counter() - clock)
        track_cpu_s = min(track_cpu_s, time.process_time() - cpu)

    for _ in range(TRACKER_RUNS):
        time_tracker()

    clock = time.perf_counter()
    best, _ = optimal_arrival_s(start, t0, target, radius, g.glider, g.flow, max_hours=horizon_h)
    ref_s = time.perf_counter() - clock
    best_h = hours(best, t0)
    # the same optimum where a metre east is the sphere's (the world the engine's glider model flies in)
    true_best, _ = optimal_arrival_s(start, t0, target, radius, g.glider, g.flow, max_hours=horizon_h, true_east=True)
    true_h = hours(true_best, t0)

    straight_h = per_dive_h = None
    if key in WAITING:
        straight_h = waiting_figures(name, start, t0, target, radius, g, horizon_h, best_h, figures)
        # one heading a dive (what a goto file commands), searched directly: over a crossing of three dives
        # the continuous optimum's turning within a dive is worth an hour's share (1 %)
        clock = time.process_time()
        within_h = best_h + (g.glider.surfacing_interval_s + g.glider.surface_time_s) / 3600.0 * 0.25
        one = per_dive_optimum_s(start, t0, target, radius, g.glider, g.flow, max_hours=within_h)
        per_dive_h, per_dive_cpu = hours(one[0], t0), time.process_time() - clock
        # two headings a dive, which a goto file could command only by a waypoint achieved by dead reckoning
        # within the dive: what the rest of the gap to the continuous optimum is worth
        clock = time.process_time()
        two, _ = per_dive_optimum_s(start, t0, target, radius, g.glider, g.flow, max_hours=within_h, parts=2,
                                    one_heading=one)
        figures.append(figure(f"{name}: the optimum on two headings a dive (each half a dive; optimum.py, "
                              f"{time.process_time() - clock:.0f} s CPU)", hours(two, t0), "h",
                              "time-optimal arrival, continuous headings", best_h,
                              None if two is None else hours(two, t0) / best_h,
                              "(stated: what a second heading within each dive is worth)"))
    plan = plan_fastest(start, t0, g.mission, 0, g.glider, g.flow, cfg.horizon_h * 3600, None, rules=g.safety)
    route = plan.route
    astar_h = plan.choice.arrivals_h["astar"]
    route_h = route.duration_h if route.feasible else None
    if per_dive_h is not None:
        ref = f"the optimum on one heading a dive (optimum.py per_dive_optimum_s, {per_dive_cpu:.0f} s CPU)"
        for what, value in (("route's own arrival", route_h), ("predicted arrival", astar_h)):
            figures.append(figure(f"{name}: A* as configured, {what}", value, "h", ref, per_dive_h,
                                  None if value is None else value / per_dive_h, "<= 1.003"))
        figures.append(figure(f"{name}: the optimum on one heading a dive", per_dive_h, "h",
                              "time-optimal arrival, continuous headings", best_h, per_dive_h / best_h, "(stated)"))
    ref_name = f"time-optimal arrival (Pontryagin extremals, {ref_s:.0f} s)"
    for what, value in (("route's own arrival", route_h), ("predicted arrival (glider model flying the route)",
                                                            astar_h)):
        figures.append(figure(f"{name}: A* as configured, {what}", value, "h", ref_name, best_h,
                              None if value is None or best_h is None else value / best_h, "<= 1.003"))

    figures.append(figure(f"{name}: A* as configured, predicted arrival", astar_h, "h",
                          "time-optimal arrival with the sphere's east metres (optimum.py true_east)", true_h,
                          None if astar_h is None or true_h is None else astar_h / true_h, "<= 1.003"))

    baselines = {}
    for method in ("naive", "track"):
        arrival, points = predict_arrival(start, t0, g.mission, 0, g.glider, g.flow, None, rules=g.safety,
                                          route=None, planner=method, max_hours=horizon_h)
        baselines[method] = hours(arrival, t0)
        if arrival is None:
            km, when = closest_km(points, target)
            note = f"never within {radius:g} m in {horizon_h:.0f} h: closest {km:.1f} km after {hours(when, t0):.0f} h"
        else:
            note = "arrives"
        figures.append(figure(f"{name}: A* predicted arrival", astar_h, "h",
                              f"{method} (genios route --planner {method}; {note})", baselines[method],
                              None if astar_h is None or baselines[method] is None else astar_h / baselines[method],
                              "<= 1.0 (never slower)"))
    figures.append(figure(f"{name}: the engine's choice: {plan.choice.reason}", None, "", "", None, None,
                          "the fastest, in one line"))

    search_s = search_cpu_s = math.inf
    for _ in range(SEARCH_RUNS):
        time_tracker()      # beside each search: this machine's speed drifts by half within a minute
        cpu = time.process_time()
        search = plan_route(start, t0, target, radius, g.glider, g.flow,
                            dataclasses.replace(settings, cells=200, refine=1, optimise_headings=False), rules=g.safety)
        search_cpu_s = min(search_cpu_s, time.process_time() - cpu)
        search_s = min(search_s, search.compute_s)
    figures.append(figure(f"{name}: the 200 x 200 search alone ({search.headings} headings, {search.expanded} nodes "
                          f"expanded; fastest of {SEARCH_RUNS})", search_s, "s",
                          "one 24 h plan of the straight-line tracker, same fix", track_plan_s,
                          search_s / track_plan_s, "<= 20"))
    # the same in CPU seconds: on a shared machine the wall clock is mostly the others' load
    figures.append(figure(f"{name}: the 200 x 200 search alone, CPU", search_cpu_s, "s",
                          "one 24 h plan of the straight-line tracker, same fix, CPU", track_cpu_s,
                          search_cpu_s / track_cpu_s, "<= 20"))
    figures.append(figure(f"{name}: the heading optimisation after the search", route.refine_s, "s",
                          "one 24 h plan of the straight-line tracker, same fix", track_plan_s,
                          route.refine_s / track_plan_s, "(stated)"))
    figures.append(figure(f"{name}: the whole configured plan ({route.reason})", route.compute_s, "s",
                          "one 24 h plan of the straight-line tracker, same fix", track_plan_s,
                          route.compute_s / track_plan_s, "(stated)"))
    table.append({"scenario": name, "optimum_h": best_h, "optimum_true_east_h": true_h,
                  "astar_route_h": route_h, "astar_predicted_h": astar_h,
                  "grid_only_h": search.duration_h if search.feasible else None,
                  "naive_h": baselines["naive"], "track_h": baselines["track"], "chosen": plan.choice.chosen,
                  "one_heading_h": straight_h, "per_dive_optimum_h": per_dive_h,
                  "search_s": search_s, "search_cpu_s": search_cpu_s, "tracker_cpu_s": track_cpu_s,
                  "refine_s": route.refine_s, "plan_s": route.compute_s,
                  "tracker_plan_s": track_plan_s, "reference_s": ref_s})


def waiting_figures(name, start, t0, target, radius, g, horizon_h, best_h, figures):
    """What timing the tide is worth, by the reference alone: the best crossing on one heading through the water
    (no waiting, no turning), and the optimum after first holding station at the start (it never beats the optimum
    shot at once: a time-optimal track stays on the edge of what is reachable, so the optimum waits by flying,
    loitering up-stream in slack water, not by stopping). Returns the one-heading arrival (h)."""
    from engine.flow.analytic import Late

    one, _ = optimal_arrival_s(start, t0, target, radius, g.glider, g.flow, max_hours=horizon_h, one_heading=True)
    figures.append(figure(f"{name}: the best crossing on one heading (no waiting)", hours(one, t0), "h",
                          "time-optimal arrival", best_h, None if one is None else hours(one, t0) / best_h,
                          "(stated: what timing the tide is worth)"))
    for hold in HOLDS_H:
        # holding station for `hold` h, then the optimum: the same fan in the flow `hold` h on
        held, _ = optimal_arrival_s(start, t0, target, radius, g.glider, Late(g.flow, -hold * 3600.0),
                                    max_hours=horizon_h)
        value = None if held is None else hold + hours(held, t0)
        figures.append(figure(f"{name}: hold station {hold:g} h at the start, then the optimum", value, "h",
                              "time-optimal arrival", best_h, None if value is None else value / best_h,
                              ">= 1.0 (holding still never pays)"))
    return hours(one, t0)


def uniform_figure(figures):
    glider = load_config(SCENARIOS["jet"]).gliders[0].glider
    worst = 0.0
    u0 = (32.0, -70.0)
    for bearing in (0, 30, 77, 135, 200):
        tgt = tuple(float(v) for v in destination(*u0, bearing, 200e3))
        r = plan_route(u0, 0.0, tgt, 500.0, glider, Uniform(0.1, 0.05), AstarSettings(cells=200, refine=1,
                                                                                        optimise_headings=False))
        x, y = LocalFrame(*u0).to_xy(*tgt)
        s = duty_speed(glider)
        exact = min(v for v in np.roots([0.1 ** 2 + 0.05 ** 2 - s * s, -2 * (x * 0.1 + y * 0.05 + s * 500),
                                         x * x + y * y - 500 ** 2]).real if v > 0) / 3600
        worst = max(worst, abs(r.duration_h / exact - 1))
    figures.append(figure("uniform 0.11 m/s flow, 200 km at 5 bearings, 200-cell A* grid route: worst error",
                          100 * worst, "%", "Zermelo's closed form (the grid's cycle-averaged speed)", 0.0, None,
                          "<= 1.5 %"))


def energy_figures(figures):
    cfg, g, start, t0 = scenario(SCENARIOS["jet"])
    settings = g.mission.astar
    target = g.mission.targets[0]
    timed = plan_route(start, t0, target, g.mission.radius_m, g.glider, g.flow, settings, rules=g.safety)
    for days in (settings.horizon_days, 30):
        energy = plan_route(start, t0, target, g.mission.radius_m, g.glider, g.flow,
                            dataclasses.replace(settings, objective="energy", speeds_mps=ENERGY_SPEEDS,
                                                horizon_days=days), rules=g.safety)
        chosen = ", ".join(f"{v:g}" for v in sorted(set(energy.leg_speeds_mps)))
        figures.append(figure(f"jet crossing, energy objective over {'/'.join(f'{v:g}' for v in ENERGY_SPEEDS)} m/s, "
                              f"{days:g}-day horizon: energy of the route ({energy.duration_h:.1f} h, legs at "
                              f"{chosen} m/s, {energy.compute_s:.0f} s to plan)", energy.energy_kj, "kJ",
                              f"time route at {g.glider.speed_mps:g} m/s (as configured, {timed.duration_h:.1f} h)",
                              timed.energy_kj, energy.energy_kj / timed.energy_kj, "<= 1.0 (never more)"))


def markdown(table) -> str:
    def h(v):
        return "never" if v is None else f"{v:.2f} h"

    def pct(v, best):
        return "" if v is None or best is None else f" ({100 * (v / best - 1):+.2f} %)"

    rows = ["| scenario | optimum | optimum, true east | A* route | A* predicted | grid alone | naive | tracking | "
            "the engine flies | search / tracker plan | heading optimisation |",
            "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in table:
        best, true = r["optimum_h"], r["optimum_true_east_h"]
        rows.append(f"| {r['scenario']} | {h(best)} | {h(true)} | "
                    f"{h(r['astar_route_h'])}{pct(r['astar_route_h'], best)} | "
                    f"{h(r['astar_predicted_h'])}{pct(r['astar_predicted_h'], best)}, true east"
                    f"{pct(r['astar_predicted_h'], true)} | "
                    f"{h(r['grid_only_h'])}{pct(r['grid_only_h'], best)} | {h(r['naive_h'])}{pct(r['naive_h'], best)}"
                    f" | {h(r['track_h'])}{pct(r['track_h'], best)} | {r['chosen']} | "
                    f"{r['search_s']:.2f} s / {r['tracker_plan_s']:.3f} s = {r['search_s'] / r['tracker_plan_s']:.0f}x"
                    f" | {r['refine_s']:.2f} s |")
    for r in table:
        if r.get("per_dive_optimum_h") is not None:
            best = r["per_dive_optimum_h"]
            rows.append(f"\n{r['scenario']}: the optimum on one heading a dive {h(best)} (continuous headings "
                        f"{h(r['optimum_h'])}); against it A* route {h(r['astar_route_h'])}"
                        f"{pct(r['astar_route_h'], best)}, predicted {h(r['astar_predicted_h'])}"
                        f"{pct(r['astar_predicted_h'], best)}; the best crossing on one heading, no waiting, "
                        f"{h(r['one_heading_h'])}{pct(r['one_heading_h'], r['optimum_h'])} over the optimum")
    return "\n".join(rows)


# the tidal gate flown by gsim where the true tide is not the forecast's (--wrong-tide): each a change to gsim's ocean
WRONG_TIDES = {
    "as forecast": {},
    "30 min early": {"phase_deg": 90 - 14.5},      # 30 min of the M2's 12.42 h
    "30 min late": {"phase_deg": 90 + 14.5},
    "20 % stronger": {"scale": 1.2},
    "20 % weaker": {"scale": 0.8},
    "500 m east (the channel)": {"east_m": 500.0},
}


def _true_tide(flow: dict, change: dict) -> dict:
    flow = copy.deepcopy(flow)
    residual, stream = flow["fields"][0], flow["fields"][1]
    if "phase_deg" in change:
        stream["phase_deg"] = change["phase_deg"]
    for jet in (residual, stream["field"]):
        jet["peak_mps"] *= change.get("scale", 1.0)
        if "east_m" in change:
            jet["center"] = [float(v) for v in destination(*jet["center"], 90.0, change["east_m"])]
    return flow


def wrong_tide_figures(figures):
    """The tidal gate flown by gsim (the engine in the loop, `genios simulate`) where gsim's true tide differs from
    the engine's forecast, beside the same engine with the turn within the first dive switched off."""
    import tempfile

    import yaml

    import engine.gplan.turn as turn
    import engine.simulate.virtual as virtual

    raw = yaml.safe_load(SCENARIOS["tide"].read_text())
    searched = turn.TURN_MAX_DIVES
    step = virtual.TRACK_STEP_S
    virtual.TRACK_STEP_S = 60.0            # the arrival to the minute, not to gsim's 5-minute samples
    try:
        for name, change in WRONG_TIDES.items():
            flown = {}
            for label, dives in (("turn", searched), ("one heading", 0)):
                turn.TURN_MAX_DIVES = dives
                with tempfile.TemporaryDirectory() as d:
                    cfg = copy.deepcopy(raw)
                    cfg["state_dir"] = f"{d}/state"
                    cfg["gliders"][0]["dockserver"]["path"] = f"{d}/dockserver"
                    cfg["simulation"]["gliders"][0]["flow"] = _true_tide(cfg["gliders"][0]["flow"], change)
                    path = Path(d) / "gate.yaml"
                    path.write_text(yaml.safe_dump(cfg))
                    flown[label] = virtual.simulate(load_config(path), 30, Path(d) / "run")[0].time_to_target_h
            figures.append(figure(f"tidal gate flown in gsim, true tide {name}: the plan turning within its first dive",
                                  flown["turn"], "h", "the same engine, one heading a dive (the turn not searched)",
                                  flown["one heading"], None if None in flown.values() else
                                  flown["turn"] / flown["one heading"], "(stated: what the turn bets on the forecast)"))
    finally:
        turn.TURN_MAX_DIVES, virtual.TRACK_STEP_S = searched, step


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print one JSON object of figures")
    parser.add_argument("--scenarios", default=",".join(SCENARIOS), help="comma-separated: " + ", ".join(SCENARIOS))
    parser.add_argument("--energy", action="store_true", help="also the energy objective (minutes)")
    parser.add_argument("--wrong-tide", action="store_true",
                        help="also the tidal gate flown by gsim in a true tide the forecast gets wrong (a minute)")
    args = parser.parse_args()
    keys = [k.strip() for k in args.scenarios.split(",") if k.strip()]
    unknown = [k for k in keys if k not in SCENARIOS]
    if unknown:
        parser.error(f"--scenarios: no scenario {', '.join(unknown)} (choose from {', '.join(SCENARIOS)})")
    figures, table = [], []
    for key in keys:
        run_scenario(key, SCENARIOS[key], figures, table)
    uniform_figure(figures)
    if args.energy:
        energy_figures(figures)
    if args.wrong_tide:
        wrong_tide_figures(figures)
    if args.json:
        print(json.dumps({"figures": figures, "table": table}))
        return 0
    for f in figures:
        value = "" if f["value"] is None else f"{f['value']:g} {f['unit']}"
        print(f"{f['name']}: {value} (target {f['target']})")
        if f["baseline"]["name"]:
            base = "none" if f["baseline"]["value"] is None else f"{f['baseline']['value']:g}"
            print(f"  baseline, {f['baseline']['name']}: {base} {f['unit']}"
                  + ("" if f["ratio"] is None or not math.isfinite(f["ratio"]) else f" -> ratio {f['ratio']:g}"))
    print()
    print(markdown(table))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
