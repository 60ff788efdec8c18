"""`genios log parse FILE...`: what the dialog logs say, as a pilot's table or JSON."""
from __future__ import annotations

import sys

from engine.commands.common import add_action, add_tool
from engine.errors import UsageError

NAME = "log"


def register(sub) -> None:
    actions = add_tool(sub, NAME, "read SFMC dialog logs",
                       "Read SFMC dockserver dialog logs (logs/<glider>_<stamp>_....log).")
    parse = add_action(actions, "parse", run_parse, "list the surfacings in dialog logs",
               "Parse dialog logs and list one row per surfacing (GPS fix). Repeated "
               "dialogs of one fix, in one file or in several (a reconnect), are one surfacing. "
               "Garbled lines are skipped with a warning on stderr (file:line: message); a file "
               "that cannot be read stops the command (exit status 2).")
    parse.add_argument("files", nargs="+", metavar="FILE", help="dialog log files")
    parse.add_argument("--json", action="store_true",
                       help='print one JSON object {"surfacings", "warnings", "files_sent", '
                       '"mafiles_reread", "goto_loaded", "transfers"} instead of the table')


def run_parse(args) -> int:
    import json
    from datetime import datetime, timezone
    from pathlib import Path

    from engine.files import read_regular_file
    from engine.slocum.dialog import merge_log_parses, parse_log_bytes, surfacing_to_json
    from engine.slocum.dialog_loads import goto_loaded_to_json, transfer_to_json

    now = datetime.now(timezone.utc)
    parses = []
    for name in args.files:
        path = Path(name)
        try:
            data = read_regular_file(path)
        except OSError as exc:
            raise UsageError(f"cannot read {name}: {exc.strerror or exc}") from None
        parses.append(parse_log_bytes(data, path.name, now=now))
    result = merge_log_parses(parses)

    if args.json:
        json.dump({
            "surfacings": [surfacing_to_json(s) for s in result.surfacings],
            "warnings": [str(w) for w in result.warnings],
            "files_sent": [{"name": f.name, "log_file": f.log_file, "line": f.line}
                           for f in result.files_sent],
            "mafiles_reread": [{"log_file": m.log_file, "line": m.line}
                               for m in result.mafiles_reread],
            "goto_loaded": [goto_loaded_to_json(g) for g in result.goto_loaded],
            "transfers": [transfer_to_json(t) for t in result.transfers],
        }, sys.stdout, indent=2)
        sys.stdout.write("\n")
    else:
        sys.stdout.write(format_table(result))
        for w in result.warnings:
            print(f"warning: {w}", file=sys.stderr)
    return 0


_COLUMNS = (  # (header, width) - fixed so rows line up in a terminal or a mail
    ("FIX TIME (UTC)", 19), ("VEHICLE", 12), ("LAT", 10), ("LON", 11),
    ("LAT DDMM", 10), ("LON DDMM", 11), ("MISSION", 12), ("DA CURRENT", 17),
    ("WAYPOINT", 17), ("BATTERY", 8), ("DIALOGS", 7),
)


def _cells(s) -> list[str]:
    import math

    from engine.geo import toward_deg
    from engine.slocum.positions import format_ddmm

    current = "-"
    dac = s.depth_averaged_current
    if dac is not None:
        vx, vy = dac
        toward = toward_deg(vx, vy)
        current = f"{math.hypot(vx, vy):.3f} m/s {toward:03.0f}T"
    waypoint = "-"
    wp = s.waypoint
    if wp is not None:
        rng = "?" if wp.range_m is None else f"{wp.range_m:.0f} m"
        brg = "?" if wp.bearing_deg is None else f"{wp.bearing_deg % 360:03.0f}T"
        waypoint = f"{rng} {brg}"
    battery = s.sensor_value("m_battery")
    return [
        s.fix_time.strftime("%Y-%m-%d %H:%M:%S"),
        s.vehicle,
        f"{s.lat:.5f}", f"{s.lon:.5f}",
        format_ddmm(s.lat, 4), format_ddmm(s.lon, 4),
        s.mission_name or "-",
        current,
        waypoint,
        "-" if battery is None else f"{battery:.2f} V",
        str(s.dialogs),
    ]


def _loaded_line(g) -> str:
    """One goto_list echo: what the glider flies on the dive after the fix it follows."""
    after = "-" if g.fix is None else g.fix.fix_time.strftime("%Y-%m-%d %H:%M:%S")
    parts = [f"{len(g.waypoints)} waypoints"]
    if g.initial_wpt is not None:
        parts.append(f"first #{g.initial_wpt}" + (f" ({g.initial_wpt_how})" if g.initial_wpt_how else ""))
    for name, unit in (("num_legs_to_run", ""), ("list_when_wpt_dist", " m")):
        value = g.arg(name)
        if value is not None:
            parts.append(f"{name} {value:g}{unit}")
    state = "" if g.complete else "  INCOMPLETE: " + "; ".join(g.problems)
    return (f"  after {after}  {g.file_name or '?'} ({g.behavior or '?'}): {', '.join(parts)}"
            f"{state}  ({g.log_file}:{g.line})\n")


def _transfer_line(t) -> str:
    archived = f"archived as {t.archived_as}" if t.archived_as else "not archived"
    return f"  {t.name}  {t.status or '?'}, {archived}  ({t.log_file}:{t.line})\n"


def format_table(result) -> str:
    """The pilot's table: one row per surfacing, then the transfers seen and what the glider loaded."""
    def row(cells):
        return "  ".join(c.ljust(w) if i < len(_COLUMNS) - 1 else c
                         for i, (c, (_, w)) in enumerate(zip(cells, _COLUMNS))).rstrip() + "\n"

    out = [row([h for h, _ in _COLUMNS])]
    out += [row(_cells(s)) for s in result.surfacings]
    if not result.surfacings:
        out.append("(no surfacing found)\n")
    for f in result.files_sent:
        out.append(f"zmodem transfer done: {f.name}  ({f.log_file}:{f.line})\n")
    for m in result.mafiles_reread:
        out.append(f"MAFILES re-read  ({m.log_file}:{m.line})\n")
    if result.transfers:
        out.append("SFMC sent the glider:\n")
        out += [_transfer_line(t) for t in result.transfers]
    if result.goto_loaded:
        out.append("goto_list loaded (flown on the dive after the fix):\n")
        out += [_loaded_line(g) for g in result.goto_loaded]
    return "".join(out)
