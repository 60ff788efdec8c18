"""`genios flow sample` (what a forecast file says at a place and time), `genios flow compare` and `genios flow demo`.

    genios flow sample --model fort.64.nc --at -80.9,31.4,2023-03-10T06:00:00Z --json
    {"samples": [{"lon": -80.9, "lat": 31.4, "time": "2023-03-10T06:00:00Z", "u": 0.12, "v": -0.05, "status": "ok"}]}

Several --model files are forecast cycles of one model, joined in time (the newest
issued wins where they overlap). u and v are null where the status is not ok:
"outside" (off the mesh or grid), "no_data" (a dry node, a masked cell, a hole
between cycles) or "out_of_time" (before or after the forecast's span).

    genios flow compare --config F [--state-dir D] [--glider NAME] [--json | --csv]

The flow comparison (engine.flow.compare) from the journal, one row per surfacing:
the glider's depth-averaged estimate, the forecast and GliADCIRC over the same dive,
along-shore and cross-shore, `!` where the glider and the prediction both exceed
`flow_warning_mps`; GliADCIRC's next 12 h; the mean error of each prediction.
"""
from __future__ import annotations

import json
import math
import sys
from datetime import datetime, timezone
from pathlib import Path

from engine.commands.common import add_config_args, number
from engine.errors import UsageError
from engine.utc import given_utc, utc_iso

DEFAULT_DEMO_CONFIG = Path(__file__).resolve().parents[2] / "config" / "sim-grays-reef-mooring.yaml"
MAX_DEMO_HOURS = 24 * 60.0


def register(sub) -> None:
    p = sub.add_parser("flow", help="forecast files: sample them, compare them with the glider, write the demo ocean",
                       description="Read ocean forecast files (ADCIRC, HF-radar and other CF grids), and compare the "
                                   "forecast and GliADCIRC with the glider's own depth-averaged currents.")
    actions = p.add_subparsers(dest="flow_action", metavar="ACTION", required=True)
    s = actions.add_parser(
        "sample", help="the current a forecast file gives at places and times",
        description="Sample forecast files at LON,LAT,TIME points: barycentric on an ADCIRC mesh, bilinear "
                    "on a grid, linear in time; the status says where there is no value.")
    s.add_argument("--model", action="append", required=True, metavar="FILE",
                   help="a forecast file (netCDF); repeat for several cycles of the same model")
    s.add_argument("--at", action="append", required=True, metavar="LON,LAT,TIME", type=_point,
                   help="decimal degrees and an ISO 8601 UTC time, e.g. -80.9,31.4,2023-03-10T06:00:00Z")
    s.add_argument("--depth", metavar="TOP,BOTTOM", type=_band, default=None,
                   help="a 3-D ocean model is averaged over these depths (m below the surface, cut by the water "
                        "depth); default 0,1000")
    s.add_argument("--profile", action="store_true",
                   help="a 3-D ocean model: also print the level values of the column nearest each point, at "
                        "the record nearest its time")
    s.add_argument("--json", action="store_true", help="one JSON object")
    s.set_defaults(func=run_sample)
    c = actions.add_parser(
        "compare", help="per surfacing: the glider's current beside the forecast and GliADCIRC",
        description="From the journal (read-only: an engine may be running), per surfacing: the glider's "
                    "depth-averaged current estimate beside the forecast and GliADCIRC averaged over the same "
                    "dive, along-shore and cross-shore (gliders[].coast_angle_deg), flagged '!' where both the "
                    "glider and the prediction exceed gliders[].flow_warning_mps; then GliADCIRC's next 12 h "
                    "from the last fix and each prediction's mean error.")
    add_config_args(c, glider=False)
    c.add_argument("--glider", metavar="NAME", help="only this glider (default: every configured glider)")
    fmt = c.add_mutually_exclusive_group()
    fmt.add_argument("--json", action="store_true", help='one JSON object: {"rows": [...], "forecast": [...], '
                                                         '"summary": {...}} (several gliders: {"gliders": [...]})')
    fmt.add_argument("--csv", action="store_true", help="one CSV table: a line per surfacing, then the forecast")
    c.epilog = ("Without --glider every configured glider is compared, one table each. --state-dir may be a "
                "folder kept by `genios simulate --state-dir`.")
    c.set_defaults(func=run_compare)
    d = actions.add_parser(
        "demo", help="write the Gray's Reef demo ocean as an ADCIRC fort.64.nc",
        description="An ADCIRC-format fort.64.nc on a generated triangular mesh of the Georgia shelf "
                    "(30.5-32.2 N, 81.4-79.4 W), its currents sampled from a configuration's true ocean.")
    d.add_argument("--out", required=True, metavar="FILE", help="the file to write (replaced if it exists)")
    d.add_argument("--config", metavar="F", default=str(DEFAULT_DEMO_CONFIG),
                   help="whose simulated true ocean to sample (default config/sim-grays-reef-mooring.yaml)")
    d.add_argument("--start", type=_time, help="first record (ISO 8601 UTC); default the simulation's start_time")
    d.add_argument("--hours", type=number(above=0, high=MAX_DEMO_HOURS), default=264.0,
                   help="hours of records (default 264: a 240 h mission and a day to plan ahead)")
    d.add_argument("--step-min", type=number(low=1, high=180), default=30.0,
                   help="minutes between records (default 30)")
    d.add_argument("--coast-spacing-km", type=number(low=0.05, high=50), default=1.0,
                   help="node spacing at the coast (km); it grows 5 %% of the distance offshore")
    d.add_argument("--json", action="store_true", help="one JSON object")
    d.set_defaults(func=run_demo)


def _time(text: str) -> datetime:
    import argparse

    try:
        return given_utc(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def _band(text: str) -> tuple[float, float]:
    import argparse

    parts = text.split(",")
    try:
        top, bottom = (float(p) for p in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not TOP,BOTTOM (metres below the surface, e.g. 0,200)") \
            from None
    if not (math.isfinite(top) and math.isfinite(bottom) and 0 <= top <= bottom <= 11000):
        raise argparse.ArgumentTypeError(f"{text!r}: expected 0 <= TOP <= BOTTOM <= 11000 m")
    return top, bottom


def _point(text: str) -> tuple[float, float, datetime]:
    import argparse

    parts = text.split(",", 2)
    if len(parts) != 3:
        raise argparse.ArgumentTypeError(f"{text!r} is not LON,LAT,TIME")
    try:
        lon, lat = float(parts[0]), float(parts[1])
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: LON and LAT must be decimal degrees") from None
    if not (math.isfinite(lon) and -180 <= lon <= 360):
        raise argparse.ArgumentTypeError(f"{text!r}: longitude {parts[0]} is not in -180..360")
    if not (math.isfinite(lat) and -90 <= lat <= 90):
        raise argparse.ArgumentTypeError(f"{text!r}: latitude {parts[1]} is not in -90..90")
    return lon, lat, _time(parts[2])


def run_sample(args) -> int:
    import numpy as np

    from engine.flow.base import status_name
    from engine.flow.forecast import ForecastError
    from engine.flow.ncfile_forecast import read_forecast

    try:
        field = read_forecast([Path(m) for m in args.model], depth_m=args.depth)
    except ForecastError as exc:
        raise UsageError(str(exc)) from None
    profiles = getattr(field, "profile", None)
    if (args.depth is not None or args.profile) and profiles is None:
        raise UsageError(f"{args.model[0]}: --depth and --profile are for 3-D ocean models; this forecast "
                         "is already depth-averaged (or a surface field)")
    lon = np.array([p[0] for p in args.at])
    lat = np.array([p[1] for p in args.at])
    t = np.array([p[2].timestamp() for p in args.at])
    s = field.velocity(lat, lon, t)
    samples = []
    for i, (x, y, when) in enumerate(args.at):
        ok = int(s.status[i]) == 0
        samples.append({"lon": x, "lat": y, "time": utc_iso(when), "u": float(s.u[i]) if ok else None,
                        "v": float(s.v[i]) if ok else None, "status": status_name(s.status[i])})
        if getattr(field, "band_m", None) is not None:
            samples[-1]["depth_m"] = list(field.band_m)
        if args.profile:
            samples[-1]["profile"] = _profile_json(profiles(y, x, when.timestamp()))
    if args.json:
        print(json.dumps({"samples": samples}))
        return 0
    f = field.forecast
    print(f"{f.source}: issued {utc_iso(f.issued)}, valid {utc_iso(_utc(f.valid_from_s))} to "
          f"{utc_iso(_utc(f.valid_until_s))}")
    for r in samples:
        value = f"u {r['u']:+.4f} v {r['v']:+.4f} m/s" if r["u"] is not None else r["status"]
        print(f"  {r['lon']:11.5f} {r['lat']:10.5f} {r['time']}  {value}")
        p = r.get("profile")
        if args.profile and p is None:
            print("      no profile: off the model")
        elif p is not None:
            print(f"      levels of the column at {p['lat']:.5f} {p['lon']:.5f}, {p['time']}:")
            for d, u, v in zip(p["depth_m"], p["u"], p["v"]):
                print(f"      {d:9.2f} m  " + (f"u {u:+.4f} v {v:+.4f}" if u is not None and v is not None
                                              else "no data"))
    return 0


def _profile_json(p):
    import math as _m

    if p is None:
        return None

    def num(x):
        return float(x) if _m.isfinite(x) else None
    return {"lat": p.lat, "lon": p.lon, "time": utc_iso(_utc(p.time_s)), "depth_m": [num(d) for d in p.depths_m],
            "u": [num(x) for x in p.u], "v": [num(x) for x in p.v]}


def _utc(seconds: float) -> datetime:
    return datetime.fromtimestamp(seconds, tz=timezone.utc)


def run_compare(args) -> int:
    from engine.commands.common import load
    from engine.commands.flow_table import comparison_csv, comparison_table
    from engine.commands.report import journal_path
    from engine.journal.store import Journal
    from engine.report.data import mission_from
    from engine.report.flow_compare import flow_comparison

    config = load(args)
    gliders = [config.glider(args.glider)] if args.glider else list(config.gliders)
    journal = Journal(journal_path(config, args.state_dir), readonly=True)
    try:
        found = [flow_comparison(mission_from(journal, g)) for g in gliders]
    finally:
        journal.close()
    if args.json:
        out = [c.to_json() for c in found]
        print(json.dumps(out[0] if len(out) == 1 else {"gliders": out}))
    elif args.csv:
        sys.stdout.write(comparison_csv(found))
    else:
        print("\n\n".join(comparison_table(c) for c in found))
    return 0


def run_demo(args) -> int:
    from engine.commands.common import read_config
    from engine.flow.demo_ocean import shelf_mesh, write_fort64

    config = read_config(args.config)
    if config.simulation is not None and config.simulation.gliders:
        truth = config.simulation.gliders[0].flow
        start = args.start or config.simulation.start_time
    else:
        truth = config.gliders[0].flow
        start = args.start
    if start is None:
        raise UsageError(f"{args.config} has no simulation start_time: give --start")
    if isinstance(start, (int, float)):
        start = _utc(start)
    out = Path(args.out)
    if out.is_dir():
        raise UsageError(f"--out {out}: is a folder; give a file name such as fort.64.nc")
    mesh = shelf_mesh(coast_spacing_km=args.coast_spacing_km)
    try:
        info = write_fort64(out, mesh, truth, start, args.hours, step_s=args.step_min * 60.0)
    except OSError as exc:
        raise UsageError(f"--out {out}: cannot write it ({exc.strerror or exc})") from None
    if args.json:
        print(json.dumps(info))
    else:
        print(f"wrote {info['file']}: {info['nodes']} nodes, {info['triangles']} triangles, {info['records']} "
              f"records every {args.step_min:g} min from {info['start']} ({info['bytes'] / 1e6:.1f} MB)")
    return 0
