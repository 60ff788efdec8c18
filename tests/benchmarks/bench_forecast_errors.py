"""Never worse than naive, whatever the forecast gets wrong: a sweep of forecast errors.

Both shipped missions (`config/sim-grays-reef-mooring.yaml`, `-line.yaml`), 168 h each, with the
simulated glider's imperfections on (the shipped values, seed 2023). The simulator's true ocean is
the analytic Gray's Reef shelf of the README's wrong-forecast tables (the M2 ellipse, 0.2 m/s across
the shelf, plus a 0.1 m/s residual toward 30 deg; a jet on top of it in the jet cases); GENIoS plans
on GliADCIRC over a forecast that gets it wrong in one way per case, naive (which ignores the
forecast) flies the same true ocean with the same seed:

- `residual-<speed>-<bearing>`: the forecast's steady residual off by a vector of 0.05, 0.10 or
  0.15 m/s toward each of the eight compass points (it lacks the truth's residual, or holds it wrongly);
- `phase<+-h>`: the forecast's tide 1 or 2 h early or late;
- `amp<x>`: the forecast's tide 0.25, 0.6, 1.4 or 4 times the truth's; `amp<x>-wrongres`: the same
  with a weaker residual 170 deg from the truth's (0.05 m/s toward 200 deg, the issue's losing case);
- `jet-across`, `jet-along`: a 0.15 m/s jet (5 km wide) across or along the line (through the
  mooring) that the forecast lacks;
- `perfect`: the forecast the true ocean (the reference).

One row per case and mission: time to target (first within 500 m: the mooring, or the line's first
target), the mooring's mean distance over the last quarter, the line's cross-track RMS, both
controllers and their ratio; then the worst case per figure and the median ratios.

    python tests/benchmarks/bench_forecast_errors.py [--json] [--jobs N] [--cases PATTERN] [--hours H]

Targets (issue 21): every case GENIoS's time to target <= 1.03 x naive's, station distance and line
RMS <= naive's; over the sweep the median ratio <= 0.7 for station distance and line RMS.
"""
from __future__ import annotations

import argparse
import dataclasses
import fnmatch
import json
import logging
import math
import statistics
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO))

from tests.engine.shelf import RESIDUAL as SHELF_RESIDUAL, TIDE  # noqa: E402  (the shelf's true ocean, once)

RESIDUAL = (SHELF_RESIDUAL["speed_mps"], SHELF_RESIDUAL["toward_deg"])   # the true steady residual: m/s, toward deg
LINE_MID = [31.2333, -80.0667]
MOORING = [31.3000, -80.1333]
LINE_BEARING = 141.0      # target 1 -> target 2, degrees true
COMPASS = {"N": 0, "NE": 45, "E": 90, "SE": 135, "S": 180, "SW": 225, "W": 270, "NW": 315}
MISSIONS = ("mooring", "line")
# flown first (a sweep cut short has one case of each kind, the hardest first), then the rest in order
PRIORITY = ("perfect", "amp4x-wrongres", "weaktide-4x-wrongres", "amp4x", "phase-2h", "phase+2h", "jet-across",
            "jet-along", *(f"residual-0.15-{p}" for p in ("N", "NE", "E", "SE", "S", "SW", "W", "NW")),
            "amp0.25x", "amp0.25x-wrongres", "amp1.4x-wrongres", "amp0.6x-wrongres", "phase-1h", "phase+1h")
TARGET_TIME, TARGET_DISTANCE, TARGET_MEDIAN = 1.03, 1.0, 0.7


def uv(speed: float, toward_deg: float) -> tuple[float, float]:
    return speed * math.sin(math.radians(toward_deg)), speed * math.cos(math.radians(toward_deg))


def uniform(u: float, v: float) -> dict:
    return {"type": "uniform", "u_mps": round(u, 6), "v_mps": round(v, 6)}


def tide(scale: float = 1.0, shift_h: float = 0.0) -> dict:
    # phase_deg is the lag: a tide `shift_h` late lags by shift_h x 360 / 12.42 degrees
    return {**TIDE, "major_mps": TIDE["major_mps"] * scale, "minor_mps": TIDE["minor_mps"] * scale,
            "phase_deg": round(shift_h * 360.0 / 12.4206, 4)}


def jet(mission: str, toward_deg: float) -> dict:
    return {"type": "jet", "center": MOORING if mission == "mooring" else LINE_MID, "toward_deg": toward_deg,
            "peak_mps": 0.15, "width_m": 5000}


def true_ocean(kind: str, mission: str) -> dict:
    fields = [tide(0.25 if kind == "weak-tide" else 1.0), uniform(*uv(*RESIDUAL))]
    if kind == "jet-across":
        fields.append(jet(mission, LINE_BEARING + 90.0))
    elif kind == "jet-along":
        fields.append(jet(mission, LINE_BEARING))
    return {"type": "sum", "fields": fields}


def cases() -> list[dict]:
    """Every case: its name, the family, the true ocean's kind and the engine's forecast (a flow spec)."""
    ru, rv = uv(*RESIDUAL)
    out = [{"name": "perfect", "family": "reference", "truth": "shelf",
            "forecast": {"type": "sum", "fields": [tide(), uniform(ru, rv)]}}]
    for speed in (0.05, 0.10, 0.15):
        for point, bearing in COMPASS.items():
            eu, ev = uv(speed, bearing)
            out.append({"name": f"residual-{speed:.2f}-{point}", "family": "steady residual", "truth": "shelf",
                        "forecast": {"type": "sum", "fields": [tide(), uniform(ru + eu, rv + ev)]}})
    for shift in (-2, -1, 1, 2):
        out.append({"name": f"phase{shift:+d}h", "family": "tide phase", "truth": "shelf",
                    "forecast": {"type": "sum", "fields": [tide(shift_h=shift), uniform(ru, rv)]}})
    wrong = uv(0.05, 200.0)   # weaker, 170 deg from the truth's residual
    for scale in (0.25, 0.6, 1.4, 4.0):
        out.append({"name": f"amp{scale:g}x", "family": "tide amplitude", "truth": "shelf",
                    "forecast": {"type": "sum", "fields": [tide(scale), uniform(ru, rv)]}})
        out.append({"name": f"amp{scale:g}x-wrongres", "family": "tide amplitude + wrong residual", "truth": "shelf",
                    "forecast": {"type": "sum", "fields": [tide(scale), uniform(*wrong)]}})
    # the losing case as it was found: the shelf's tide at a quarter of the forecast's (0.05 m/s)
    out.append({"name": "weaktide-4x-wrongres", "family": "tide amplitude + wrong residual", "truth": "weak-tide",
                "forecast": {"type": "sum", "fields": [tide(), uniform(*wrong)]}})
    for kind in ("jet-across", "jet-along"):
        out.append({"name": kind, "family": "jet the forecast lacks", "truth": kind,
                    "forecast": {"type": "sum", "fields": [tide(), uniform(ru, rv)]}})
    return out


def configured(mission: str, truth: str, forecast: dict | None):
    """The shipped mission on the true ocean `truth`, the engine on GliADCIRC over `forecast` (None: naive)."""
    from engine.config import load_config
    from engine.flow.spec import flow_from_spec

    config = load_config(REPO / "config" / f"sim-grays-reef-{mission}.yaml")
    ocean = flow_from_spec(true_ocean(truth, mission))
    sim = config.simulation
    sim = dataclasses.replace(sim, gliders=tuple(dataclasses.replace(g, flow=ocean) for g in sim.gliders))
    spec = {"type": "gliadcirc", "model": forecast} if forecast is not None else {"type": "uniform", "u": 0, "v": 0}
    return dataclasses.replace(config, simulation=sim, gliders=tuple(
        dataclasses.replace(g, flow_spec=spec, flow=flow_from_spec(spec)) for g in config.gliders))


def fly(job: tuple) -> dict:
    """One simulated run: (mission, truth, planner, forecast, hours) -> its figures."""
    from engine.journal.store import Journal
    from engine.simulate.virtual import prepare, simulate

    mission, truth, planner, forecast, hours = job
    logging.disable(logging.WARNING)   # the engine's own warnings (a plan before the first estimate...) are its log's
    t0 = time.perf_counter()
    config = configured(mission, truth, forecast)
    with tempfile.TemporaryDirectory(prefix="bench-fe-") as work:
        run = simulate(config, hours, Path(work), planner=planner)[0]
        journal = Journal(prepare(config, Path(work), planner).journal_path, readonly=True)
        try:
            switches = [(d["kind"], d["time"]) for d in journal.decisions(run.name)
                        if d["kind"] in ("forecast distrusted", "forecast trusted")]
        finally:
            journal.close()
    return {"time_h": time_to_target_h(run, config), "station_m": run.mean_distance_m if mission == "mooring" else None,
            "rms_m": run.cross_track_rms_m if mission == "line" else None,
            "distrusted": [t for k, t in switches if k == "forecast distrusted"], "switches": switches,
            "wall_s": time.perf_counter() - t0}


def time_to_target_h(run, config) -> float | None:
    """The mooring: first within its radius. The line (which starts at its first target): first within the
    radius of its second, the end of the first leg."""
    if run.mission != "line_control":
        return run.time_to_target_h
    from engine.geo import distance_m

    mission = config.gliders[0].mission
    t0 = run.track[0][0]
    for t, lat, lon in run.track:
        if float(distance_m(lat, lon, *mission.targets[1])) <= mission.radius_m:
            return (t - t0) / 3600.0
    return None


def figure_of(mission: str) -> tuple[str, str]:
    return ("station_m", "mean station distance, last quarter") if mission == "mooring" else (
        "rms_m", "line cross-track RMS")


def ratio(a, b):
    return None if a is None or b is None or b == 0 else a / b


def sweep(selected: list[dict], missions, hours: float, jobs: int, log: Path | None = None,
          reuse: dict | None = None) -> list[dict]:
    """Fly every case on every mission, and naive once per true ocean and mission (it ignores the forecast).

    Naive first, then the cases in order; with `log`, each finished run is appended to it (one JSON
    line), so a sweep cut short still has every run it finished (`--from-log` reads them back);
    `reuse`: naive's runs from such a log (naive ignores the forecast: the engine's forecast logic
    cannot change them).
    """
    done = {k: r for k, r in (reuse or {}).items() if k[0] == "naive" and r.get("hours") == hours}
    naive_keys = sorted({(m, c["truth"]) for c in selected for m in missions} - {k[1:] for k in done})
    genios_keys = [(c["name"], m) for c in selected for m in missions]
    work = [(m, t, "naive", None, hours) for m, t in naive_keys]
    work += [(m, c["truth"], "track", c["forecast"], hours) for c in selected for m in missions]
    keys = [("naive", m, t) for m, t in naive_keys] + [("genios", n, m) for n, m in genios_keys]
    with ProcessPoolExecutor(max_workers=jobs) as pool:
        futures = {pool.submit(fly, job): key for job, key in zip(work, keys)}
        for future in as_completed(futures):
            done[futures[future]] = result = future.result()
            if log is not None:
                with open(log, "a") as out:
                    out.write(json.dumps({"key": futures[future], "hours": hours, **result}) + "\n")
    return rows_of(selected, missions, done)


def rows_of(selected: list[dict], missions, done: dict) -> list[dict]:
    """One row per case and mission whose GENIoS and naive runs are both in `done`."""
    out = []
    for c in selected:
        for m in missions:
            g, n = done.get(("genios", c["name"], m)), done.get(("naive", m, c["truth"]))
            if g is None or n is None:
                continue
            key = figure_of(m)[0]
            out.append({"case": c["name"], "family": c["family"], "mission": m,
                        "genios": {"time_h": g["time_h"], key: g[key]}, "naive": {"time_h": n["time_h"], key: n[key]},
                        "time_ratio": ratio(g["time_h"], n["time_h"]), "figure_ratio": ratio(g[key], n[key]),
                        "distrusted": g["distrusted"], "wall_s": round(g["wall_s"], 1)})
    return out


def from_log(path: Path) -> dict:
    return {tuple(r["key"]): r for r in (json.loads(line) for line in path.read_text().splitlines() if line.strip())}


def fmt(x, unit="", digits=0):
    return "-" if x is None else f"{x:,.{digits}f}{unit}"


def passes(row) -> bool:
    """Within the targets: a target neither reached in the run counts as a tie, only GENIoS missing it as a loss."""
    g, n = row["genios"]["time_h"], row["naive"]["time_h"]
    time_ok = n is None or (g is not None and g <= TARGET_TIME * n)
    f = row["figure_ratio"]
    return time_ok and f is not None and f <= TARGET_DISTANCE


def print_table(rows: list[dict], hours: float, wall_s: float) -> None:
    print(f"GENIoS on GliADCIRC over a wrong forecast vs naive, {hours:g} h, imperfect glider (seed 2023)")
    print(f"{'case':<24} {'mission':<8} {'time genios':>11} {'naive':>7} {'ratio':>6}  "
          f"{'figure genios':>13} {'naive':>7} {'ratio':>6}  distrusted")
    for r in rows:
        key = figure_of(r["mission"])[0]
        flag = "" if passes(r) else "  << worse than naive"
        print(f"{r['case']:<24} {r['mission']:<8} {fmt(r['genios']['time_h'], ' h', 1):>11} "
              f"{fmt(r['naive']['time_h'], ' h', 1):>7} {fmt(r['time_ratio'], '', 3):>6}  "
              f"{fmt(r['genios'][key], ' m'):>13} {fmt(r['naive'][key], ' m'):>7} {fmt(r['figure_ratio'], '', 2):>6}  "
              f"{len(r['distrusted'] or [])}{flag}")
    for m in sorted({r["mission"] for r in rows}):
        mine = [r for r in rows if r["mission"] == m]
        name = figure_of(m)[1]
        worst_t = max(mine, key=lambda r: r["time_ratio"] if r["time_ratio"] is not None else math.inf)
        worst_f = max(mine, key=lambda r: r["figure_ratio"] if r["figure_ratio"] is not None else math.inf)
        ratios = [r["figure_ratio"] for r in mine if r["figure_ratio"] is not None]
        print(f"{m}: worst time to target {worst_t['case']} {fmt(worst_t['time_ratio'], '', 3)} x naive; "
              f"worst {name} {worst_f['case']} {fmt(worst_f['figure_ratio'], '', 2)} x naive; "
              f"median ratio {statistics.median(ratios):.2f}" if ratios else f"{m}: no figures")
    print(f"{sum(passes(r) for r in rows)} of {len(rows)} rows within the targets; sweep took {wall_s / 60:.1f} min")


def markdown(rows: list[dict]) -> str:
    """The README's table: one row per case, both missions side by side, the worst and the medians below."""
    by = {(r["case"], r["mission"]): r for r in rows}
    out = ["| case | mooring: time to 500 m, genios / naive | mooring: station distance, genios / naive (ratio) "
           "| line: time to the far end, genios / naive | line: cross-track RMS, genios / naive (ratio) | switches to naive (mooring / line) |",
           "|---|---|---|---|---|---|"]
    for case in dict.fromkeys(r["case"] for r in rows):
        cells = []
        for m in MISSIONS:
            r = by.get((case, m))
            if r is None:
                cells += ["not run", "not run"]
                continue
            key = figure_of(m)[0]
            g, n = r["genios"]["time_h"], r["naive"]["time_h"]
            late = not (n is None or (g is not None and g <= TARGET_TIME * n))
            wide = r["figure_ratio"] is None or r["figure_ratio"] > TARGET_DISTANCE
            cells.append(f"{fmt(g, ' h', 1)} / {fmt(n, ' h', 1)}"
                         + (f" ({fmt(r['time_ratio'], '', 3)}) **later**" if late else ""))
            cells.append(f"{fmt(r['genios'][key], ' m')} / {fmt(r['naive'][key], ' m')} "
                         f"({fmt(r['figure_ratio'], '', 2)})" + (" **worse**" if wide else ""))
        switches = " / ".join(str(len((by.get((case, m)) or {}).get("distrusted") or [])) for m in MISSIONS)
        out.append(f"| `{case}` | " + " | ".join(cells) + f" | {switches} |")
    for m in MISSIONS:
        mine = [r for r in rows if r["mission"] == m]
        if not mine:
            continue
        name = figure_of(m)[1]
        worst_t = max(mine, key=lambda r: r["time_ratio"] if r["time_ratio"] is not None else 0)
        worst_f = max(mine, key=lambda r: r["figure_ratio"] if r["figure_ratio"] is not None else math.inf)
        ratios = [r["figure_ratio"] for r in mine if r["figure_ratio"] is not None]
        out.append(f"| **{m}, worst** | time: `{worst_t['case']}` {fmt(worst_t['time_ratio'], '', 3)} x naive | "
                   f"{name}: `{worst_f['case']}` {fmt(worst_f['figure_ratio'], '', 2)} x naive | median ratio "
                   f"{statistics.median(ratios):.2f} over {len(ratios)} cases | | |")
    return "\n".join(out)


def figures(rows: list[dict]) -> list[dict]:
    out = []
    for m in sorted({r["mission"] for r in rows}):
        key, name = figure_of(m)
        mine = [r for r in rows if r["mission"] == m]
        for r in mine:
            out.append({"name": f"{m}: time to target, case {r['case']}", "value": r["genios"]["time_h"], "unit": "h",
                        "baseline": {"name": "naive, same true ocean and seed", "value": r["naive"]["time_h"]},
                        "ratio": _round(r["time_ratio"], 4), "target": f"<= {TARGET_TIME}"})
            out.append({"name": f"{m}: {name}, case {r['case']}", "value": _round(r["genios"][key], 1), "unit": "m",
                        "baseline": {"name": "naive, same true ocean and seed", "value": _round(r["naive"][key], 1)},
                        "ratio": _round(r["figure_ratio"], 4), "target": f"<= {TARGET_DISTANCE}"})
        for what, rk, target in (("time to target", "time_ratio", TARGET_TIME), (name, "figure_ratio", TARGET_DISTANCE)):
            worst = max(mine, key=lambda r: r[rk] if r[rk] is not None else math.inf)
            value_key = "time_h" if rk == "time_ratio" else key
            out.append({"name": f"{m}: worst {what} over the sweep (case {worst['case']})",
                        "value": _round(worst["genios"][value_key], 2), "unit": "h" if rk == "time_ratio" else "m",
                        "baseline": {"name": "naive", "value": _round(worst["naive"][value_key], 2)},
                        "ratio": _round(worst[rk], 4), "target": f"<= {target}"})
        ratios = [r["figure_ratio"] for r in mine if r["figure_ratio"] is not None]
        if ratios:
            gm = statistics.median(r["genios"][key] for r in mine if r["figure_ratio"] is not None)
            nm = statistics.median(r["naive"][key] for r in mine if r["figure_ratio"] is not None)
            out.append({"name": f"{m}: median ratio GENIoS/naive, {name}, over {len(ratios)} cases",
                        "value": _round(gm, 1), "unit": "m", "baseline": {"name": "naive (median)", "value": _round(nm, 1)},
                        "ratio": _round(statistics.median(ratios), 4), "target": f"<= {TARGET_MEDIAN}"})
    return out


def _round(x, digits=2):
    return None if x is None else round(x, digits)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", action="store_true", help="print the figures as one JSON object")
    ap.add_argument("--jobs", type=int, default=1, help="cases flown in parallel processes")
    ap.add_argument("--cases", default="*", help="shell pattern(s) of case names, comma-separated (default: all)")
    ap.add_argument("--missions", default="mooring,line", help="mooring, line or both (default)")
    ap.add_argument("--hours", type=float, default=168.0, help="simulated hours per run (default 168)")
    ap.add_argument("--rows", help="also write every row (JSON) to this file")
    ap.add_argument("--log", type=Path, help="append each finished run to this file (JSON lines)")
    ap.add_argument("--from-log", type=Path, help="fly nothing: the table of the runs a --log holds")
    ap.add_argument("--markdown", action="store_true", help="print the README's table instead")
    ap.add_argument("--naive-from", type=Path, help="take naive's runs (same hours) from this --log instead of flying them")
    args = ap.parse_args()
    patterns = args.cases.split(",")
    selected = [c for c in cases() if any(fnmatch.fnmatch(c["name"], p) for p in patterns)]
    selected.sort(key=lambda c: PRIORITY.index(c["name"]) if c["name"] in PRIORITY else len(PRIORITY))
    if not selected:
        raise SystemExit(f"no case matches {args.cases!r}; cases: {', '.join(c['name'] for c in cases())}")
    missions = [m for m in args.missions.split(",") if m in MISSIONS]
    t0 = time.perf_counter()
    if args.from_log:
        rows = rows_of(selected, missions, from_log(args.from_log))
    else:
        rows = sweep(selected, missions, args.hours, max(1, args.jobs), args.log,
                     from_log(args.naive_from) if args.naive_from else None)
    wall = time.perf_counter() - t0
    if args.rows:
        Path(args.rows).write_text(json.dumps(rows, indent=1))
    if args.markdown:
        print(markdown(rows))
    elif args.json:
        print(json.dumps({"figures": figures(rows), "hours": args.hours, "wall_s": round(wall, 1)}))
    else:
        print_table(rows, args.hours, wall)


if __name__ == "__main__":
    main()
