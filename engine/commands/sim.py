"""`genios gsim run` (was `genios sim run`): fly the simulated glider(s) alone, writing a dockserver tree.

No GENIoS engine is involved: the gliders fly the goto lists their configuration
gives them, and any goto file a person drops into `DIR/<glider>/to-glider` is
taken at the next surfacing, archived and flown, as the real dockserver does.
"""
from __future__ import annotations

import json
import sys
import time

from engine.commands.common import add_action, add_tool, number
from engine.commands.simulate import MAX_SIM_HOURS
from engine.errors import UsageError

NAME = "gsim"
OLD_NAME = "sim"   # before `genios simulate` (the engine in the loop) stood beside it


def register(sub) -> None:
    actions = add_tool(sub, NAME, "run the glider and dockserver simulator (gsim) on its own",
                       "The simulated Slocum glider(s) of a configuration's simulation: section, "
                       "talking to a dockserver folder tree.", dest="sim_action", aliases=(OLD_NAME,))
    run = add_action(actions, "run", run_sim, "fly the simulated gliders for some hours, writing dialog logs",
               "Fly the gliders of the configuration's simulation: section for HOURS of "
               "simulated time. Dialog logs appear in DIR/<glider>/logs as the surfacings happen; "
               "files put into DIR/<glider>/to-glider are taken at the next surfacing.")
    run.add_argument("--config", required=True, metavar="F", help="a configuration with a simulation: section")
    run.add_argument("--hours", required=True, type=number(high=MAX_SIM_HOURS, above=0), metavar="H",
                     help=f"simulated hours to fly, up to {MAX_SIM_HOURS:g}")
    run.add_argument("--dockserver", required=True, metavar="DIR",
                     help="the dockserver root: DIR/<glider>/{logs,to-glider,from-glider,archive}")
    pace = run.add_mutually_exclusive_group()
    pace.add_argument("--fast", action="store_true",
                      help="virtual clock: as fast as the computer goes (the default)")
    pace.add_argument("--speedup", type=number(high=1e7, above=0), metavar="X",
                      help="wall clock, X times faster than real time (e.g. 240: a 4-hour dive per minute)")
    run.add_argument("--json", action="store_true",
                     help='print {"surfacings": [{"glider", "time", "lat", "lon", "water_vx", "water_vy"}], '
                          '"missed_calls": [{"glider", "time", "lat", "lon"}], "wall_s"}')


def run_sim(args) -> int:
    done = _run_sim(args)
    if getattr(args, "command", None) == OLD_NAME:   # after the run: a refusal stays one line
        print(f"genios {OLD_NAME} is now genios {NAME} (the old name still works)", file=sys.stderr)
    return done


def _run_sim(args) -> int:
    from engine.gsim.clock import VirtualClock, WallClock
    from engine.gsim.config import load_sim_config
    from engine.gsim.glider import Simulation

    sim_config = load_sim_config(args.config)
    start = sim_config.start_time_s
    clock = VirtualClock(start) if args.speedup is None else WallClock(start, args.speedup)
    try:
        simulation = Simulation.from_config(sim_config, args.dockserver)
    except OSError as exc:
        raise UsageError(f"--dockserver {args.dockserver}: {exc.strerror or exc}") from None

    live = args.speedup is not None and not args.json

    def show(events):
        for e in events:
            if e.kind in ("gps_fix", "file_received", "goto_loaded", "goto_rejected", "list_completed"):
                print(f"{_iso(e.time_s)}  {e.glider}  {e.kind}  {e.detail}", flush=True)

    wall0 = time.perf_counter()
    try:
        simulation.run(start + args.hours * 3600.0, clock, on_events=show if live else None)
    except KeyboardInterrupt:
        if not live:
            raise
    wall_s = time.perf_counter() - wall0
    rows = [(g.name, r) for g in simulation.gliders for r in g.surfacings]
    rows.sort(key=lambda row: row[1].time_s)
    # surfacings whose Iridium call failed (simulation.gliders[].imperfections): a fix, but no log
    missed = sorted(((g.name, r) for g in simulation.gliders for r in g.missed_calls), key=lambda row: row[1].time_s)
    if args.json:
        print(json.dumps({
            "surfacings": [{"glider": name, "time": _iso(r.time_s), "lat": r.fix_lat, "lon": r.fix_lon,
                            "water_vx": r.water_vx, "water_vy": r.water_vy, "log_file": r.log_file}
                           for name, r in rows],
            "missed_calls": [{"glider": name, "time": _iso(r.time_s), "lat": r.fix_lat, "lon": r.fix_lon}
                             for name, r in missed],
            "wall_s": round(wall_s, 3),
        }, indent=2))
        return 0
    print(f"{'glider':<12} {'fix time (UTC)':<20} {'lat':>10} {'lon':>11} {'m_water_vx':>10} {'m_water_vy':>10}")
    for name, r in rows:
        vx = "-" if r.water_vx is None else f"{r.water_vx:+.3f}"
        vy = "-" if r.water_vy is None else f"{r.water_vy:+.3f}"
        print(f"{name:<12} {_iso(r.time_s):<20} {r.fix_lat:10.5f} {r.fix_lon:11.5f} {vx:>10} {vy:>10}")
    hours = args.hours
    calls = f" and {len(missed)} whose call failed (no log)" if missed else ""
    print(f"{len(rows)} surfacing(s){calls} in {hours:g} simulated hours, {wall_s:.2f} s wall; logs in {args.dockserver}")
    return 0


def _iso(t_s: float) -> str:
    from engine.utc import from_epoch_s, utc_iso

    return utc_iso(from_epoch_s(t_s).replace(microsecond=0))
