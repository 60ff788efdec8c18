"""`genios goto read|write`: look at a goto file, or write one from decimal-degree waypoints."""
from __future__ import annotations

import argparse
from pathlib import Path

from engine.commands.common import add_action, add_tool, number
from engine.errors import UsageError
from engine.slocum.goto import MAX_WAYPOINTS, MIN_WPT_DIST_M

NAME = "goto"


def register(sub) -> None:
    actions = add_tool(sub, NAME, "read or write Slocum goto files (goto_lNN.ma)",
                       "Read a goto_list file and show its waypoints, or write a new one.")

    read = add_action(actions, "read", run_read, "check a goto file and list its waypoints",
               "Parse a goto file. An invalid file is refused with one line naming "
               "the line at fault (exit status 2).")
    read.add_argument("file", metavar="FILE", help="the goto file, e.g. goto_l10.ma")
    read.add_argument("--json", action="store_true",
                      help='print {"b_args", "waypoints": [{"lat", "lon"}], "warnings"} as JSON')

    write = add_action(actions, "write", run_write, "write a goto file from decimal-degree waypoints",
               "Write a goto_list file. Waypoints are LAT,LON in signed decimal degrees "
               "(--waypoint -33.5,151.25 for a southern latitude).")
    write.add_argument("--waypoint", action="append", required=True, metavar="LAT,LON",
                       help="a waypoint in decimal degrees, latitude first; repeat in order")
    write.add_argument("--legs", type=number(-2, 1000, integer=True), default=-1, metavar="N",
                       help="num_legs_to_run: N legs, -1 loop forever (default), -2 traverse once")
    write.add_argument("--initial-wpt", type=number(-2, MAX_WAYPOINTS - 1, integer=True), default=0, metavar="N",
                       help="initial_wpt: index from 0 (default 0), -1 one after the last "
                       "achieved, -2 the closest")
    write.add_argument("--radius-m", type=number(MIN_WPT_DIST_M, 100_000), default=100.0, metavar="R",
                       help="list_when_wpt_dist: a waypoint is reached within R metres "
                       "(default 100, minimum 10)")
    write.add_argument("--comment", default=None, metavar="TEXT", help="a header comment line")
    write.add_argument("-o", "--output", default=None, metavar="FILE",
                       help="write FILE atomically instead of printing the file")


def _parse_waypoint(text: str) -> tuple[float, float]:
    parts = text.split(",")
    if len(parts) != 2:
        raise UsageError(f"--waypoint {text!r} is not LAT,LON")
    try:
        lat, lon = (float(part) for part in parts)
    except ValueError:
        raise UsageError(f"--waypoint {text!r} is not LAT,LON in decimal degrees") from None
    return lat, lon


def run_read(args: argparse.Namespace) -> int:
    import json

    from engine.files import read_regular_file
    from engine.slocum.goto import GotoFileError, parse_goto_bytes

    try:
        goto = parse_goto_bytes(read_regular_file(args.file), source=args.file)
    except GotoFileError as exc:
        raise UsageError(str(exc)) from None
    except OSError as exc:
        raise UsageError(f"cannot read {args.file}: {exc.strerror or exc}") from None
    if args.json:
        print(json.dumps({
            "b_args": {b.name: b.value for b in goto.b_args},
            "waypoints": [{"lat": w.lat, "lon": w.lon} for w in goto.waypoints],
            "warnings": list(goto.warnings),
        }, indent=2))
        return 0
    print(_listing(args.file, goto))
    return 0


def _listing(name: str, goto) -> str:
    from engine.slocum.positions import format_ddmm

    lines = [f"{name}: {goto.behavior_name}, {goto.num_waypoints} waypoints"]
    lines += [f"  # {c}" for c in goto.header_comments]
    for b in goto.b_args:
        comment = b.comment.replace("\n", " / ")
        lines.append(f"  {b.name}({b.unit}) = {b.value}" + (f"   # {comment}" if comment else ""))
    lines.append("  wpt (index)   lat deg      lon deg    |  in the file: lon DDMM    lat DDMM")
    for number, w in enumerate(goto.waypoints, start=1):
        row = (f"  {number:3d} ({number - 1}) {w.lat:11.6f} {w.lon:12.6f}    |"
               f"  {format_ddmm(w.lon):>21} {format_ddmm(w.lat):>11}")
        lines.append(row + (f"   # {w.comment}" if w.comment else ""))
    lines += [f"warning: {warning}" for warning in goto.warnings]
    return "\n".join(lines)


def run_write(args: argparse.Namespace) -> int:
    import sys
    from datetime import datetime, timezone

    from engine.slocum.goto import (
        MAX_WAYPOINTS, MIN_WPT_DIST_M, GotoFileError, format_goto, make_goto, parse_goto,
        write_goto,
    )

    waypoints = [_parse_waypoint(text) for text in args.waypoint]
    if len(waypoints) > MAX_WAYPOINTS:
        raise UsageError(f"{len(waypoints)} waypoints; a goto file holds at most {MAX_WAYPOINTS}")
    if not args.radius_m >= MIN_WPT_DIST_M:
        raise UsageError(f"--radius-m {args.radius_m:g} is below the glider's minimum of {MIN_WPT_DIST_M:g} m")
    try:
        goto = make_goto(
            waypoints,
            num_legs_to_run=args.legs,
            initial_wpt=args.initial_wpt,
            list_when_wpt_dist_m=args.radius_m,
            comment=args.comment,
            written_at=datetime.now(timezone.utc),
        )
        text = format_goto(goto)
        parse_goto(text, source=args.output or "<output>")  # never hand out a file we cannot read
    except (ValueError, GotoFileError) as exc:
        raise UsageError(str(exc)) from None
    if args.output is None:
        sys.stdout.write(text)
        return 0
    output = Path(args.output)
    _refuse_special(output)
    try:
        write_goto(output, goto, staging_dir=_staging_for(output))
    except OSError as exc:
        raise UsageError(f"cannot write {args.output}: {exc.strerror or exc}") from None
    return 0


def _refuse_special(output: Path) -> None:
    """A goto file replaces a regular file or nothing: never a link, a device, a pipe or a folder."""
    import stat

    try:
        st = output.lstat()
    except FileNotFoundError:
        return
    except OSError as exc:
        raise UsageError(f"cannot write {output}: {exc.strerror or exc}") from None
    if not stat.S_ISREG(st.st_mode):
        kind = ("a symbolic link" if stat.S_ISLNK(st.st_mode) else "a folder" if stat.S_ISDIR(st.st_mode)
                else "a named pipe" if stat.S_ISFIFO(st.st_mode) else "a device or special file")
        raise UsageError(f"-o {output} is {kind}, not a regular file: refusing to replace it")


def _staging_for(output: Path) -> Path | None:
    """Into a dockserver's to-glider folder, stage in the sibling staging folder (as the engine does)."""
    from engine.dockserver.base import STAGING, TO_GLIDER

    folder = output.absolute().parent
    if folder.name != TO_GLIDER:
        return None
    stage = folder.parent / STAGING
    try:
        stage.mkdir(exist_ok=True)
    except OSError as exc:
        raise UsageError(f"cannot stage {output.name} in {stage}: {exc.strerror or exc}") from None
    return stage
