"""Goto files (`goto_lNN.ma`): the waypoint list a Slocum glider's goto_list behavior follows.

SFMC's layout::

    behavior_name=goto_list
    # Written by SFMC on UTC: 2026-03-26T23:40:15.434929
    <start:b_arg>
        b_arg: num_waypoints(nodim) 2        # optional comment
    <end:b_arg>
    <start:waypoints>
    -12406.12	4439.3                         # LONGITUDE FIRST, signed DDDMM.MMMM DDMM.MMMM
    <end:waypoints>

Decisions a pilot may want to know:

- Rows beyond `num_waypoints` are ignored by the glider. They are read (and must still be
  valid positions, since a garbled row means a garbled file) but left out of `waypoints`
  and reported in `warnings`. Fewer rows than `num_waypoints` is refused.
- A full-line `# comment` inside `<start:b_arg>` continues the comment of the b_arg above
  it (SFMC's templates do this); it is kept in that BArg's comment after a newline.
- Unknown b_arg names are kept and warned about; known ones have their values checked.
- Positions are held exactly as the file states them. `format_goto` writes 4 decimals of
  minutes, so `parse_goto(format_goto(g)) == g` for every g whose positions lie on that
  grid, which `make_goto` guarantees and any file written with <= 4 decimals satisfies.
"""
from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path
from typing import Sequence

from engine.files import write_atomically
from engine.slocum.positions import PositionError, ddmm_to_deg, format_ddmm

GOTO_FILE_NAME = "goto_l10.ma"
MAX_WAYPOINTS = 8  # standard firmware; some tools cap at 7
MIN_WPT_DIST_M = 10.0  # the firmware's minimum for list_when_wpt_dist

BEHAVIOR_NAME = "goto_list"

# name -> unit, in the order SFMC writes them.
KNOWN_B_ARGS = {
    "num_legs_to_run": "nodim",
    "start_when": "enum",
    "list_stop_when": "enum",
    "initial_wpt": "enum",
    "num_waypoints": "nodim",
    "list_when_wpt_dist": "m",
}
_WHOLE_B_ARGS = ("num_legs_to_run", "start_when", "list_stop_when", "initial_wpt", "num_waypoints")

# The comments SFMC puts beside the values it knows.
_VALUE_COMMENTS = {
    ("start_when", 0): "BAW_IMMEDIATELY",
    ("list_stop_when", 7): "BAW_WHEN_WPT_DIST",
    ("initial_wpt", -1): "One after last achieved",
    ("initial_wpt", -2): "Closest",
}

# ASCII digits only: Python's float() also takes other scripts' digits, the glider does not.
_DDMM_RE = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)")
_NUMBER_RE = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
_INT_RE = re.compile(r"[+-]?[0-9]+")
_B_ARG_RE = re.compile(r"b_arg\s*:\s*([A-Za-z_][A-Za-z0-9_]*)\s*\(([^()]*)\)\s*(\S+)")
_BEHAVIOR_RE = re.compile(r"behavior_name\s*=\s*(\S+)", re.IGNORECASE)
# Where the glider's reader may see a different file than this parser: a line break
# other than LF (a lone CR, VT, FF, FS, NEL, U+2028 ...) could hide a waypoint row in a
# comment, and str.split() separates fields at whitespace a C parser does not (NBSP,
# U+3000, \x1c). So lines hold no such break, and code outside comments is printable
# ASCII, spaces and tabs.
_LINE_BREAK_RE = re.compile("[\n\r\x0b\x0c\x1c-\x1e\x85\u2028\u2029]")
_NOT_CODE_RE = re.compile(r"[^ -~\t]")


class GotoFileError(ValueError):
    """A goto file that must not be used. str() is one line: '<source>:<line>: what is wrong'."""

    def __init__(self, source: str, line: int, message: str):
        super().__init__(f"{source}:{line}: {message}")
        self.source = source
        self.line = line
        self.message = message


@dataclass(frozen=True)
class BArg:
    """`b_arg: name(unit) value # comment`. A multi-line comment continues on `# ...` lines."""

    name: str
    unit: str
    value: int | float
    comment: str = ""


@dataclass(frozen=True)
class GotoWaypoint:
    """One waypoint in signed decimal degrees (the file holds it lon first, in DDMM)."""

    lat: float
    lon: float
    comment: str = ""


@dataclass(frozen=True)
class GotoFile:
    b_args: tuple[BArg, ...]
    waypoints: tuple[GotoWaypoint, ...]
    behavior_name: str = BEHAVIOR_NAME
    header_comments: tuple[str, ...] = ()  # the '# ...' lines before <start:b_arg>, without '# '
    warnings: tuple[str, ...] = field(default=(), compare=False)

    def arg(self, name: str, default=None):
        """The value of b_arg `name`, or `default` if the file has none."""
        for b_arg in self.b_args:
            if b_arg.name == name:
                return b_arg.value
        return default

    @property
    def num_waypoints(self) -> int:
        """How many waypoints the glider will use (rows beyond num_waypoints are not kept)."""
        return len(self.waypoints)


# ---------------------------------------------------------------------------- reading


def _split_comment(line: str) -> tuple[str, str | None]:
    """'code # comment' -> ('code', 'comment'); no '#' -> ('code', None)."""
    code, hash_sign, comment = line.partition("#")
    return code.strip(), (comment.strip() if hash_sign else None)


def _shown(text: str, limit: int = 40) -> str:
    """A piece of a bad line, quoted, short and on one line, for an error message."""
    return repr(text if len(text) <= limit else text[:limit] + "...")


def _parse_number(text: str) -> int | float | None:
    if not _NUMBER_RE.fullmatch(text):
        return None
    try:
        value = int(text) if _INT_RE.fullmatch(text) else float(text)
    except ValueError:  # more digits than int() accepts
        return None
    return value if math.isfinite(value) else None


def _b_arg_problem(name: str, value: int | float, num_waypoints: int | None) -> str | None:
    """Why this b_arg value must not go to a glider, or None if it may."""
    if name in _WHOLE_B_ARGS and float(value) != int(value):
        return f"{name} must be a whole number, not {value!r}"
    if name == "num_waypoints" and not 1 <= value <= MAX_WAYPOINTS:
        return f"num_waypoints {value:g} is outside 1..{MAX_WAYPOINTS}"
    if name == "num_legs_to_run":
        if value == 0:
            return "num_legs_to_run 0 is illegal (N legs, -1 loop forever, -2 traverse once)"
        if value < -2:
            return f"num_legs_to_run {value:g} is illegal (N legs, -1 loop forever, -2 traverse once)"
    if name == "initial_wpt" and num_waypoints is not None and not -2 <= value < num_waypoints:
        return (f"initial_wpt {value:g} is not -2 (closest), -1 (one after last achieved) "
                f"or a waypoint index 0..{num_waypoints - 1}")
    if name == "list_when_wpt_dist" and value < MIN_WPT_DIST_M:
        return f"list_when_wpt_dist {value:g} m is below the firmware minimum of {MIN_WPT_DIST_M:g} m"
    return None


def _parse_position(text: str, *, limit: float, what: str, source: str, line: int) -> float:
    if not _DDMM_RE.fullmatch(text):
        raise GotoFileError(source, line, f"{what} {_shown(text)} is not a DDMM number")
    try:
        return ddmm_to_deg(float(text), limit=limit)
    except PositionError as exc:
        raise GotoFileError(source, line, f"{what} {text}: {exc}") from None


class _Parser:
    """One pass over the lines; each state is the block the line is in."""

    def __init__(self, source: str):
        self.source = source
        self.behavior_name: str | None = None
        self.header_comments: list[str] = []
        self.b_args: list[BArg] = []
        self.b_arg_lines: dict[str, int] = {}
        self.rows: list[tuple[int, GotoWaypoint]] = []
        self.warnings: list[str] = []
        self.state = "header"
        self.block_lines: dict[str, int] = {}

    def error(self, line: int, message: str) -> GotoFileError:
        return GotoFileError(self.source, line, message)

    def feed(self, n: int, raw: str) -> None:
        odd = _LINE_BREAK_RE.search(raw)
        if odd:
            raise self.error(n, f"character {odd.group()!r} inside the line (only LF or CRLF may end a line)")
        odd = _NOT_CODE_RE.search(raw.partition("#")[0])
        if odd:
            raise self.error(n, f"character {odd.group()!r} outside a comment (only printable ASCII, spaces and tabs)")
        code, comment = _split_comment(raw)
        marker = code.lower()
        if not code:
            if comment is not None:
                self.comment_line(comment)
            return
        if marker.startswith("<") and marker.endswith(">"):
            self.marker(n, marker)
            return
        getattr(self, f"line_in_{self.state}")(n, code, comment)

    def comment_line(self, comment: str) -> None:
        if self.state == "header":
            self.header_comments.append(comment)
        elif self.state == "b_arg" and self.b_args:
            last = self.b_args[-1]
            self.b_args[-1] = BArg(last.name, last.unit, last.value, f"{last.comment}\n{comment}")
        # comments elsewhere carry nothing the glider or the pilot needs back

    def marker(self, n: int, marker: str) -> None:
        expected = {
            "header": "<start:b_arg>",
            "b_arg": "<end:b_arg>",
            "between": "<start:waypoints>",
            "waypoints": "<end:waypoints>",
        }.get(self.state)
        if marker == expected:
            self.block_lines[marker] = n
            self.state = {"header": "b_arg", "b_arg": "between", "between": "waypoints",
                          "waypoints": "done"}[self.state]
            return
        if expected is None:
            raise self.error(n, f"{marker} after <end:waypoints>")
        raise self.error(n, f"{marker} where {expected} was expected")

    def line_in_header(self, n: int, code: str, comment: str | None) -> None:
        match = _BEHAVIOR_RE.fullmatch(code)
        if not match and _B_ARG_RE.fullmatch(code):
            raise self.error(n, "b_arg line before <start:b_arg> (missing <start:b_arg>)")
        if not match:
            raise self.error(n, f"unexpected line {_shown(code)} before <start:b_arg>")
        if self.behavior_name is not None:
            raise self.error(n, "a second behavior_name line")
        if match.group(1).lower() != BEHAVIOR_NAME:
            raise self.error(n, f"behavior {_shown(match.group(1))} is not {BEHAVIOR_NAME}")
        self.behavior_name = match.group(1)

    def line_in_b_arg(self, n: int, code: str, comment: str | None) -> None:
        match = _B_ARG_RE.fullmatch(code)
        if not match:
            raise self.error(n, f"{_shown(code)} is not 'b_arg: name(unit) value'")
        name, unit, text = match.group(1), match.group(2).strip(), match.group(3)
        value = _parse_number(text)
        if value is None:
            raise self.error(n, f"b_arg {name} value {_shown(text)} is not a finite number")
        if name in self.b_arg_lines:
            raise self.error(n, f"b_arg {name} given twice (first on line {self.b_arg_lines[name]})")
        if name not in KNOWN_B_ARGS:
            self.warnings.append(f"{self.source}:{n}: b_arg {name} is not a goto_list argument")
        self.b_arg_lines[name] = n
        self.b_args.append(BArg(name, unit, value, comment or ""))

    def line_in_between(self, n: int, code: str, comment: str | None) -> None:
        if all(_DDMM_RE.fullmatch(part) for part in code.split()):
            raise self.error(n, "waypoint row before <start:waypoints> (missing <start:waypoints>)")
        raise self.error(n, f"unexpected line {_shown(code)} between <end:b_arg> and <start:waypoints>")

    def line_in_waypoints(self, n: int, code: str, comment: str | None) -> None:
        fields = code.split()
        if len(fields) != 2:
            raise self.error(n, f"waypoint row {_shown(code)} is not 'lon lat' (longitude first)")
        lon = _parse_position(fields[0], limit=180.0, what="longitude", source=self.source, line=n)
        lat = _parse_position(fields[1], limit=90.0, what="latitude", source=self.source, line=n)
        self.rows.append((n, GotoWaypoint(lat, lon, comment or "")))

    def line_in_done(self, n: int, code: str, comment: str | None) -> None:
        raise self.error(n, f"unexpected line {_shown(code)} after <end:waypoints>")

    def finish(self, last_line: int) -> GotoFile:
        if self.state != "done":
            missing = {"header": "<start:b_arg>", "b_arg": "<end:b_arg>",
                       "between": "<start:waypoints>", "waypoints": "<end:waypoints>"}[self.state]
            raise self.error(last_line, f"file ends without {missing}")
        if self.behavior_name is None:
            raise self.error(1, f"no behavior_name={BEHAVIOR_NAME} line before <start:b_arg>")
        values = {b.name: b.value for b in self.b_args}
        if "num_waypoints" not in values:
            raise self.error(self.block_lines["<end:b_arg>"], "no num_waypoints b_arg")
        for b_arg in self.b_args:  # num_waypoints first: initial_wpt is checked against it
            problem = _b_arg_problem(b_arg.name, b_arg.value, None)
            if problem:
                raise self.error(self.b_arg_lines[b_arg.name], problem)
        count = int(values["num_waypoints"])
        if "initial_wpt" in values:
            problem = _b_arg_problem("initial_wpt", values["initial_wpt"], count)
            if problem:
                raise self.error(self.b_arg_lines["initial_wpt"], problem)
        if len(self.rows) < count:
            raise self.error(
                self.block_lines["<end:waypoints>"],
                f"{len(self.rows)} waypoint rows but num_waypoints "
                f"(line {self.b_arg_lines['num_waypoints']}) says {count}",
            )
        for n, _ in self.rows[count:]:
            self.warnings.append(
                f"{self.source}:{n}: waypoint row beyond num_waypoints {count}; the glider ignores it"
            )
        return GotoFile(
            b_args=tuple(self.b_args),
            waypoints=tuple(wpt for _, wpt in self.rows[:count]),
            behavior_name=self.behavior_name,
            header_comments=tuple(self.header_comments),
            warnings=tuple(self.warnings),
        )


def parse_goto(text: str, source: str = "<goto>") -> GotoFile:
    """Goto file text -> GotoFile. Raises GotoFileError naming the line; never anything else."""
    if text.startswith("\ufeff"):
        text = text[1:]
    # split on "\n" only: str.splitlines() also breaks at \x0b, \x1c, \u2028 ... and
    # the line numbers would no longer match the pilot's editor.
    lines = text.split("\n")
    if lines and lines[-1] == "":
        lines.pop()
    parser = _Parser(source)
    for n, raw in enumerate(lines, start=1):
        parser.feed(n, raw.rstrip("\r"))
    return parser.finish(max(len(lines), 1))


def read_goto(path) -> GotoFile:
    """Read and parse a goto file; errors name the path. OSError if it cannot be read."""
    return parse_goto_bytes(Path(path).read_bytes(), source=str(path))


def parse_goto_bytes(data: bytes, source: str = "<goto file>") -> GotoFile:
    """A goto file's bytes, decoded (UTF-8, naming the line of a bad byte) and parsed."""
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise GotoFileError(source, line, "is not text (bad byte)") from None
    return parse_goto(text, source=source)


# ---------------------------------------------------------------------------- writing


def _one_line(comment: str, what: str) -> str:
    if _LINE_BREAK_RE.search(comment) or comment != comment.strip():
        raise ValueError(f"{what} comment {comment!r} must be one line without surrounding spaces")
    return comment


def _value_text(b_arg: BArg) -> str:
    value = b_arg.value
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"b_arg {b_arg.name} value {value!r} is not a finite number")
    return str(value) if isinstance(value, int) else repr(float(value))


def format_goto(goto: GotoFile) -> str:
    """GotoFile -> the text SFMC would write (tab-indented b_args, rows `lon<TAB>lat`)."""
    declared = goto.arg("num_waypoints")
    if declared is None or declared != len(goto.waypoints):
        raise ValueError(f"num_waypoints b_arg {declared!r} does not match {len(goto.waypoints)} waypoints")
    out = [f"behavior_name={goto.behavior_name}"]
    for comment in goto.header_comments:
        out.append(f"# {_one_line(comment, 'header')}".rstrip())
    out.append("")
    out.append("<start:b_arg>")
    for b_arg in goto.b_args:
        first, *more = b_arg.comment.split("\n")
        line = f"\tb_arg: {b_arg.name}({b_arg.unit}) {_value_text(b_arg)}"
        out.append(f"{line} # {_one_line(first, b_arg.name)}" if first else line)
        out.extend(f"\t# {_one_line(extra, b_arg.name)}".rstrip() for extra in more)
    out.append("<end:b_arg>")
    out.append("<start:waypoints>")
    for wpt in goto.waypoints:
        row = f"{format_ddmm(wpt.lon)}\t{format_ddmm(wpt.lat)}"
        out.append(f"{row} # {_one_line(wpt.comment, 'waypoint')}" if wpt.comment else row)
    out.append("<end:waypoints>")
    return "\n".join(out) + "\n"


def _on_file_grid(deg: float, limit: float) -> float:
    """The position the file will hold: rounded to 0.0001 minute exactly as the parser reads it."""
    return ddmm_to_deg(float(format_ddmm(deg)), limit=limit)


def make_goto(
    waypoints: Sequence[tuple[float, float]],
    *,
    num_legs_to_run: int = -1,
    initial_wpt: int = 0,
    list_when_wpt_dist_m: float = 100,
    start_when: int = 0,
    list_stop_when: int = 7,
    comment: str | None = None,
    written_at: datetime | None = None,
) -> GotoFile:
    """A goto_list for these (lat, lon) decimal-degree waypoints; ValueError if it is not valid.

    Positions are quantised to what the file will hold, so read(write(g)) == g.
    `written_at` (timezone-aware) adds SFMC's 'Written by ... on UTC:' header line.
    """
    points = list(waypoints)
    if not 1 <= len(points) <= MAX_WAYPOINTS:
        raise ValueError(f"{len(points)} waypoints; a goto file holds 1..{MAX_WAYPOINTS}")
    kept = []
    for number, (lat, lon) in enumerate(points, start=1):
        lat, lon = float(lat), float(lon)
        if not (math.isfinite(lat) and abs(lat) <= 90.0):
            raise ValueError(f"waypoint {number}: latitude {lat!r} is not within -90..90")
        if not (math.isfinite(lon) and abs(lon) <= 180.0):
            raise ValueError(f"waypoint {number}: longitude {lon!r} is not within -180..180")
        kept.append(GotoWaypoint(_on_file_grid(lat, 90.0), _on_file_grid(lon, 180.0)))
    radius = float(list_when_wpt_dist_m)
    if not math.isfinite(radius):
        raise ValueError(f"list_when_wpt_dist {list_when_wpt_dist_m!r} m is not a finite number")
    values = {
        "num_legs_to_run": num_legs_to_run,
        "start_when": start_when,
        "list_stop_when": list_stop_when,
        "initial_wpt": initial_wpt,
        "num_waypoints": len(kept),
        "list_when_wpt_dist": int(radius) if radius.is_integer() else radius,
    }
    b_args = []
    for name, value in values.items():
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError(f"{name} {value!r} is not a number")
        problem = _b_arg_problem(name, value, len(kept))
        if problem:
            raise ValueError(problem)
        if name in _WHOLE_B_ARGS:
            value = int(value)
        b_args.append(BArg(name, KNOWN_B_ARGS[name], value, _VALUE_COMMENTS.get((name, value), "")))
    header = []
    if written_at is not None:
        if written_at.tzinfo is None or written_at.utcoffset() is None:
            raise ValueError("written_at must be timezone-aware")
        utc = written_at.astimezone(timezone.utc).replace(tzinfo=None)
        header.append(f"Written by GENIoS on UTC: {utc.isoformat()}")
    if comment is not None:
        for line in comment.splitlines():
            line = line.strip()
            if not (line.isascii() and line.isprintable()):
                raise ValueError(f"comment line {line!r} must be printable ASCII (the glider's)")
            header.append(line)
    return GotoFile(b_args=tuple(b_args), waypoints=tuple(kept), header_comments=tuple(header))


def write_goto(path, goto: GotoFile, *, staging_dir: Path | str | None = None) -> Path:
    """Write atomically: a temp file, fsync, os.replace over `path`. Returns the path.

    The temp file goes in `staging_dir` (on the same filesystem) or else beside `path`.
    Writing into a dockserver's to-glider folder, the caller must name a staging folder
    outside it: the dockserver sends whatever sits in to-glider, partial files included.
    """
    path = Path(path)
    return write_atomically(path, format_goto(goto), staging_dir=staging_dir, durable_rename=True,
                            mode=0o644)   # the dockserver's account must read it
