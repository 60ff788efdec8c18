"""`genios replay`: the real engine, in dry run, over recorded dialog logs on their own clock."""
from __future__ import annotations

import json
import shutil
import tempfile
from pathlib import Path

from engine.commands.common import add_command, read_config, setup_logging
from engine.errors import UsageError
from engine.utc import given_utc


def register(sub) -> None:
    p = add_command(
        sub, "replay", run_replay, "what GENIoS would have done on a recorded deployment (dry run, the logs' own "
        "clock)",
        "Feeds recorded SFMC dialog logs, in the order their connections began, to the real engine "
                    "in dry run on a virtual clock set to the logs' time, and reports per surfacing the fix, what "
                    "the glider was flying, the engine's prediction of it and the miss beside simple baselines, "
                    "what GENIoS would have planned and the gate's decision, and the alerts it would have raised. "
                    "Nothing is written to any dockserver; no alert is sent.")
    p.add_argument("--config", required=True, metavar="F", help="the configuration of the glider (mission, safety, "
                                                                "model, forecast)")
    p.add_argument("--logs", required=True, nargs="+", metavar="DIR", help="folders of SFMC dialog logs")
    p.add_argument("--glider", metavar="NAME", help="whose logs (needed when the folders hold several vehicles')")
    p.add_argument("--from", dest="start", metavar="T", help="only connections from this UTC time (ISO-8601)")
    p.add_argument("--to", dest="end", metavar="T", help="only connections up to this UTC time (ISO-8601)")
    p.add_argument("--state-dir", metavar="D", help="keep the replay's dockserver folder and journal in D (new or "
                                                    "empty); default: a temporary folder, removed afterwards")
    p.add_argument("--out", metavar="DIR", help="also write `genios report`'s files for the replay into DIR")
    p.add_argument("--json", action="store_true", help="one JSON object")


def _time(text: str | None, option: str):
    if text is None:
        return None
    try:
        return given_utc(text)
    except ValueError as exc:
        raise UsageError(f"{option}: {exc}") from None


def run_replay(args) -> int:
    from engine.replay.logs import find_recordings
    from engine.replay.run import replay
    from engine.report.progress import TerminalProgress

    setup_logging(quiet=True)
    start, end = _time(args.start, "--from"), _time(args.end, "--to")
    recordings, warnings = find_recordings(args.logs, glider=args.glider, start=start, end=end)
    config = read_config(args.config)
    for w in warnings:
        print(f"genios replay: warning: {w}", file=__import__("sys").stderr)
    if args.state_dir:
        workdir = Path(args.state_dir)
        if workdir.exists() and (not workdir.is_dir() or any(workdir.iterdir())):
            raise UsageError(f"--state-dir {workdir}: not an empty folder; a replay starts from nothing")
        workdir.mkdir(parents=True, exist_ok=True)
        keep = True
    else:
        workdir, keep = Path(tempfile.mkdtemp(prefix="genios-replay-")), False
    bar = TerminalProgress("genios replay")
    try:
        result = replay(config, recordings, workdir, progress=bar)
        bar.close()
        if args.out:
            from engine.replay.run import prepare
            from engine.report.write import write_report

            cfg = prepare(config, recordings[0].vehicle, workdir)
            for path in write_report(cfg.journal_path, cfg, cfg.gliders[0], args.out):
                print(f"genios replay: wrote {path}", file=__import__("sys").stderr)
    finally:
        bar.close()
        if not keep:
            shutil.rmtree(workdir, ignore_errors=True)
    if args.json:
        print(json.dumps(result, indent=1))
    else:
        print(format_replay(result, recordings[0].vehicle, len(recordings)))
    if not result["surfacings"]:
        print(f"genios replay: no surfacing in the {len(recordings)} logs (no GPS fix in them)",
              file=__import__("sys").stderr)
    return 0


def format_replay(result: dict, glider: str, logs: int) -> str:
    lines = [f"{glider}: {logs} logs, {len(result['surfacings'])} surfacings replayed in dry run",
             f"  {'fix time (UTC)':<20} {'lat':>9} {'lon':>10} {'flying':<10} {'miss m':>7} {'straight':>8} "
             f"{'persist.':>8}  decision"]
    for s in result["surfacings"]:
        base = s["baselines"] or {}
        flying = (s["flying"] or {}).get("source", "-")
        decision = "rejected: " + s["rejected"] if s["rejected"] else (
            f"plan #{s['plan']['id']} {s['decision']['state']}" if s["plan"] else "no plan")
        cells = [f"{s['miss_m']:7.0f}" if s["miss_m"] is not None else f"{'-':>7}"]
        cells += [f"{base[k]:8.0f}" if base.get(k) is not None else f"{'-':>8}" for k in ("straight", "persistence")]
        lines.append(f"  {s['fix_time'][:19]:<20} {s['lat']:9.4f} {s['lon']:10.4f} {flying:<10} {' '.join(cells)}  "
                     f"{decision[:60]}")
        for a in s["alerts"]:
            lines.append(f"    alert {a['kind']} {a['state']}: {a['text'][:100]}")
    m = result["summary"]
    lines.append(f"  {m['dive_pairs']} dive pairs: the engine's miss median {m['miss_median_m']} m, p90 "
                 f"{m['miss_p90_m']} m")
    for name, v in m["baselines"].items():
        lines.append(f"    {name}: median {v['median_m']} m, p90 {v['p90_m']} m")
    lines.append(f"  alerts raised: {', '.join(f'{k} {n}' for k, n in m['alerts'].items()) or 'none'}")
    if m["vehicle"]:
        lines.append(f"  vehicle: {m['vehicle']['line']}")
    return "\n".join(lines)
