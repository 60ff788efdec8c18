"""`genios simulate`: the simulated glider and the real engine, on one virtual clock."""
from __future__ import annotations

import dataclasses
import json
import shutil
import tempfile
from pathlib import Path

from engine.commands.common import number, planner_args, planner_asked, read_config, say_planner_note, setup_logging
from engine.errors import UsageError
from engine.settings.planner import OLD_CONTROLLERS, from_old_controller


# A year of mission: beyond that a run's logs and journal outgrow any use (and a typo such
# as 1e9 hours would fill the disk).
MAX_SIM_HOURS = 24 * 366.0


def register(sub) -> None:
    p = sub.add_parser(
        "simulate", help="fly a whole mission in simulation with the real engine in the loop",
        description="Runs gsim's glider and the GENIoS engine on one virtual clock, through a "
                    "simulated dockserver folder, and reports how well the mission was flown.")
    p.add_argument("--config", required=True, metavar="F", help="a configuration with a simulation: section")
    p.add_argument("--state-dir", metavar="DIR",
                   help="keep the run's dockserver tree and journal in DIR (new or empty); "
                        "default: a temporary folder, removed afterwards")
    p.add_argument("--hours", type=number(high=MAX_SIM_HOURS, above=0), default=48.0,
                   help=f"simulated hours, up to {MAX_SIM_HOURS:g} (default 48)")
    planner_args(p, "fly every glider with this planner instead of its mission.planner",
                 old="--controller", old_choices=OLD_CONTROLLERS)
    p.add_argument("--twin", action="store_true",
                   help="fly the simulated glider as the engine model's exact twin: its configured "
                        "imperfections (speed spread, compass error, dive length, missed calls) off")
    p.add_argument("--json", action="store_true", help="one JSON object")
    p.set_defaults(func=run_simulate)


def run_simulate(args) -> int:
    from engine.simulate.virtual import timed_simulation

    setup_logging(quiet=True)
    config = read_config(args.config)
    planner = planner_asked(args, "simulate", "--controller", _old_controller)
    if args.old_planner == "genios" and planner is None:   # each glider's own planner, tracking where it is naive
        config = dataclasses.replace(config, gliders=tuple(
            dataclasses.replace(g, mission=dataclasses.replace(g.mission, planner=from_old_controller(
                "genios", g.mission.planner))) for g in config.gliders))
    if args.twin and config.simulation is not None:
        config = dataclasses.replace(config, simulation=config.simulation.twin())
    if args.state_dir:
        workdir = Path(args.state_dir)
        if workdir.exists() and any(workdir.iterdir()):
            raise UsageError(f"--state-dir {workdir}: the folder is not empty; a simulation starts from nothing")
        workdir.mkdir(parents=True, exist_ok=True)
        runs, wall_s = timed_simulation(config, args.hours, workdir, planner=planner)
    else:
        workdir = Path(tempfile.mkdtemp(prefix="genios-sim-"))
        try:
            runs, wall_s = timed_simulation(config, args.hours, workdir, planner=planner)
        finally:
            shutil.rmtree(workdir, ignore_errors=True)
    if args.json:
        out = runs[0].to_json() if len(runs) == 1 else {"gliders": [r.to_json() for r in runs]}
        out["hours"] = args.hours
        out["wall_s"] = round(wall_s, 3)
        print(json.dumps(out, indent=2))
    else:
        for run in runs:
            print(_summary(run, args.hours, wall_s))
    say_planner_note(args)
    return 0


def _old_controller(old: str, given: str | None) -> str | None:
    """--controller naive is --planner naive; --controller genios each glider's planner (None), or the one given."""
    return from_old_controller(old, given) if old == "naive" or given is not None else None


def _summary(run, hours: float, wall_s: float) -> str:
    missed = f", {len(run.missed_calls)} missed calls" if run.missed_calls else ""
    lines = [f"{run.name}: {hours:g} h of {run.mission.replace('_', ' ')} with the {run.planner} planner "
             f"({len(run.surfacings)} surfacings{missed}, {len(run.uploads)} uploads, {wall_s:.1f} s wall)"]
    lines.append(f"  {'fix time (UTC)':<21} {'lat':>10} {'lon':>11} {'predicted':>22} {'miss m':>7} "
                 f"{'current m/s':>13} {'to target 1':>12}")
    for s in run.surfacings:
        pred = (f"{s['predicted_lat']:10.5f} {s['predicted_lon']:11.5f}" if s["predicted_lat"] is not None
                else f"{'-':>22}")
        miss = f"{s['prediction_error_m']:7.0f}" if s["prediction_error_m"] is not None else f"{'-':>7}"
        cur = (f"{s['water_vx']:+.3f},{s['water_vy']:+.3f}" if s["water_vx"] is not None else "-")
        lines.append(f"  {s['time']:<21} {s['lat']:10.5f} {s['lon']:11.5f} {pred} {miss} {cur:>13} "
                     f"{s['to_target_m'] / 1000:9.2f} km")
    tt = "not reached" if run.time_to_target_h is None else f"{run.time_to_target_h:.1f} h"
    if run.mission == "line_control":
        lines.append(f"  line reached: {tt}; legs completed: {run.legs_completed}; cross-track RMS "
                     f"{_m(run.cross_track_rms_m)}; mean cross-track over the last quarter {_m(run.mean_distance_m)}")
    else:
        lines.append(f"  time to target: {tt}; final distance {_m(run.final_distance_m)}; mean distance over the "
                     f"last quarter {_m(run.mean_distance_m)}")
    for w in run.warnings[:5]:
        lines.append(f"  warning: {w}")
    return "\n".join(lines)


def _m(x) -> str:
    return "-" if x is None else f"{x:.0f} m"
