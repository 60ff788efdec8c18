"""`genios route`: plan a route from the glider's last fix (or the simulation's start) and say when it arrives."""
from __future__ import annotations

import dataclasses
import json
import time

from engine.commands.common import (
    add_config_args, load, number, planner_args, planner_asked, say_planner_note, setup_logging,
)
from engine.errors import UsageError
from engine.settings.planner import PLANNERS


def register(sub) -> None:
    p = sub.add_parser(
        "route", help="plan a route to the active target and predict the arrival",
        description="Plans from the glider's last fix in the journal (or the simulation's start when there is "
                    "none) to its active target: astar plans a time-optimal route through the whole forecast "
                    "(mission astar: settings) and sets it beside the baselines, flown the same way (choice: the "
                    "fastest, which the engine flies); track is the straight-line flow-cancelling tracker; naive "
                    "the pilot without flow information (the target as the waypoint at every dive). The arrival "
                    "is what the engine's glider model flying the plan gives, surfacings included. --objective "
                    "energy --speeds lets the route choose its speed per leg to save energy: a what-if the engine "
                    "cannot fly (a goto file cannot command a speed), so its arrival and energy are the route's own.")
    add_config_args(p)
    planner_args(p, "default: the mission's planner", old="--method", old_choices=PLANNERS)
    p.add_argument("--objective", choices=("time", "energy"), help="default: the mission's astar objective")
    p.add_argument("--speeds", type=_speeds, metavar="V[,V...]",
                   help="through-water speeds (m/s) the route may choose per leg, e.g. 0.2,0.3,0.4 (default: "
                        "the mission's astar speeds_mps, else the glider's speed)")
    p.add_argument("--json", action="store_true", help="one JSON object")
    p.set_defaults(func=run_route)


def _speeds(text: str) -> tuple[float, ...]:
    """A comma-separated list of 1..6 speeds a glider flies (engine.gplan.model's range, m/s)."""
    import argparse

    from engine.gplan.model import FASTEST_SPEED_MPS, SLOWEST_SPEED_MPS

    parts = [t for t in text.split(",") if t.strip()]
    if not 1 <= len(parts) <= 6:
        raise argparse.ArgumentTypeError(f"{text!r}: give 1 to 6 speeds, comma-separated")
    return tuple(number(SLOWEST_SPEED_MPS, FASTEST_SPEED_MPS)(t.strip()) for t in parts)


def _start(config, g):
    """(fix, fix time s, target index, the glider's current estimate) to plan from."""
    from engine.journal.store import Journal

    if config.journal_path.exists():
        journal = Journal(config.journal_path, create=False, readonly=True)
        try:
            s = journal.last_surfacing(g.name)
            index = int(journal.get_state(g.name, "target_index", 0))
        finally:
            journal.close()
        if s is not None:
            return ((s.lat, s.lon), s.fix_time.timestamp(), index % len(g.mission.targets), s.depth_averaged_current,
                    "last fix")
    sim = config.simulation
    if sim is not None:
        for gs in sim.gliders:
            if gs.name == g.name:
                return (gs.start_lat, gs.start_lon), sim.start_time_s, 0, None, "simulation start"
    raise UsageError(f"{config.path}: {g.name} has no fix in the journal and no simulation start: nothing to "
                     "plan from")


def run_route(args) -> int:
    from engine.utc import from_epoch_s
    from engine.flow.forecast import current_field
    from engine.gplan.astar import AstarSettings
    from engine.gplan.choice import plan_fastest
    from engine.gplan.naive import plan_naive
    from engine.gplan.route import energy_kj, predict_arrival, route_json
    from engine.gplan.tracking import plan_genios
    from engine.utc import utc_iso

    setup_logging(quiet=True)
    config = load(args)
    g = config.glider(args.glider)
    planner = planner_asked(args, "route", "--method", lambda old, given: old) or g.mission.planner
    fix, t0, index, current, origin = _start(config, g)
    flow = current_field(g.flow)
    horizon_s = config.horizon_h * 3600.0
    settings = g.mission.astar or AstarSettings()
    if args.objective or args.speeds:
        settings = dataclasses.replace(settings, objective=args.objective or settings.objective,
                                       speeds_mps=args.speeds or settings.speeds_mps)
    clock = time.perf_counter()
    if planner == "astar":
        plan = plan_fastest(fix, t0, g.mission, index, g.glider, flow, horizon_s, current, rules=g.safety,
                            settings=settings)
        r = route_json(plan, g.glider)
        astar_h = plan.choice.arrivals_h["astar"]
        energy = energy_kj(g.glider, t0, None if astar_h is None else t0 + astar_h * 3600.0)
        out = {"planner": "astar", "objective": r["objective"], "feasible": r["feasible"], "reason": r["reason"],
               "arrival_time_h": None if astar_h is None else round(astar_h, 3),
               "route_arrival_time_h": r["route_arrival_time_h"],
               "energy_kJ": r["energy_kJ"] if set(r["speeds_mps"]) - {g.glider.speed_mps} or energy is None
               else round(energy, 1), "route_energy_kJ": r["route_energy_kJ"], "speeds_mps": r["speeds_mps"],
               "path": r["path"], "compute_s": r["compute_s"], "refine_s": r["refine_s"], "turn": r["turn"],
               "choice": r["choice"]}
    else:
        if planner == "track":
            plan = plan_genios(fix, t0, g.mission, index, g.glider, flow, horizon_s=horizon_s,
                               glider_current=current, rules=g.safety)
        else:
            plan = plan_naive(fix, t0, g.mission, index, g.glider, horizon_s=horizon_s, flow=flow,
                              glider_current=current, rules=g.safety)
        compute_s = time.perf_counter() - clock
        arrival, points = predict_arrival(fix, t0, g.mission, index, g.glider, flow, current, rules=g.safety,
                                          route=None, planner=planner, max_hours=settings.horizon_days * 24.0)
        energy = energy_kj(g.glider, t0, arrival)
        what = ("flow-cancelling tracking toward the target" if planner == "track" else
                "the naive pilot: the target as the waypoint at every dive, no flow information")
        out = {"planner": planner, "objective": "time", "feasible": arrival is not None,
               "reason": what if arrival is not None else
               f"{what}: does not reach the target within {settings.horizon_days:g} days",
               "arrival_time_h": None if arrival is None else round((arrival - t0) / 3600.0, 3),
               "energy_kJ": None if energy is None else round(energy, 1), "speeds_mps": [g.glider.speed_mps],
               "path": [{"lat": round(lat, 6), "lon": round(lon, 6), "time": utc_iso(from_epoch_s(t))}
                        for lat, lon, t in points],
               "compute_s": round(compute_s, 3)}
    out.update({
        "waypoints": [[round(lat, 6), round(lon, 6)] for lat, lon in plan.waypoints],
        "glider": g.name, "from": origin, "start": [fix[0], fix[1]], "start_time": utc_iso(from_epoch_s(t0)),
        "target": list(g.mission.targets[index]), "target_index": index, "warnings": list(plan.warnings),
        "total_s": round(time.perf_counter() - clock, 3),
    })
    if args.json:
        print(json.dumps(out, indent=2))
        say_planner_note(args)
        return 0
    for line in route_lines(out):
        print(line)
    say_planner_note(args)
    return 0


def route_lines(out: dict) -> list[str]:
    """The pilot's text for a route: the same facts as its JSON (`out`), one per line."""
    lines = [f"{out['glider']}: {out['planner']} from the {out['from']} ({out['start'][0]:.5f} {out['start'][1]:.5f}, "
             f"{out['start_time']}) to target {out['target_index'] + 1}"]
    arrival_h = out["arrival_time_h"] if out["arrival_time_h"] is not None else out.get("route_arrival_time_h")
    if out["feasible"] and arrival_h is not None:
        energy = "" if out["energy_kJ"] is None else f", {out['energy_kJ']:g} kJ"
        lines.append(f"  arrives after {arrival_h:g} h{energy} ({out['objective']}-optimal at "
                     f"{', '.join(f'{v:g}' for v in out['speeds_mps'])} m/s; {len(out['path'])} route points; "
                     f"planned in {out['compute_s']:g} s)")
    else:
        lines.append(f"  no arrival: {out['reason']}")
    if out.get("choice"):
        lines.append(f"  planner: {out['choice']['reason']}")
    lines.append(f"  waypoints: {', '.join(f'{a:.5f} {b:.5f}' for a, b in out['waypoints'])}")
    if _flies_turn(out):
        lines.append("  turns within the first dive: waypoint 1 is a turn point the glider achieves by dead reckoning "
                     "mid-dive, then it heads for waypoint 2")
    lines += [f"  warning: {w}" for w in out["warnings"]]
    return lines


def _flies_turn(out: dict) -> bool:
    """Does the plan fly its route's turn within the first dive (its first two waypoints are the turn's)?"""
    turn = out.get("turn")
    waypoints = out.get("waypoints") or []
    return bool(turn) and len(waypoints) >= 2 and all(
        abs(a - c) < 1e-5 and abs(b - d) < 1e-5 for (a, b), (c, d) in zip(waypoints[:2], turn))
