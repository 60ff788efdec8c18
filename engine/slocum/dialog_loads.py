"""What the glider loaded and what SFMC sent it, read from the dialog log.

Two record kinds (`engine.slocum.surfacing`), handed out by `DialogParser` in
`ParseUpdate.goto_loaded` and `.transfers`:

- `GotoListLoaded`: a goto_list behavior's echo of reading its file (file name, every
  b_arg, the waypoints, the waypoint it picked first): the list the glider flies from then on.
- `Transfer`: one file SFMC sent the glider (`sending >F< Sent`), with the name it was
  archived under and that name's stamp.

What the logs hold (the whole sunfish deployment, Jan-Feb 2022: 196 logs; the two
unit_1033 logs hold neither kind):

- The echo, after `MAFILES will be re-read` (Ctrl-F) or at a mission start; every line
  of it but print_waypoint_list()'s table carries the mission time and the behavior::

      1360107  7 behavior goto_list_6: Reading b_args from goto_l20.ma
      1360107    behavior goto_list_6: num_legs_to_run(nodim)=-2.000000      (one per b_arg)
      1360107    behavior goto_list_6: Reading waypoints from file:
      1360107    behavior goto_list_6:    0 lon: -4647.9500   lat: 5035.7600 (LON first)
      1360107    behavior goto_list_6: pick_initial_wpt(): CLOSEST waypoint selected wpt#0
      print_waypoint_list():
         num_wpts_listed = 4 / num_wpts_to_run = -2 / initial_wpt = #0 (one per line)
         # lat lon lmc_x lmc_y
         #0   5035.760  -4647.950               194944               172263  (LAT first)

  29 echoes in 24 logs, all of goto_l20.ma by behavior goto_list_6, none garbled; up to
  three in one connection (2022-01-21, 01-26: one per Ctrl-F, whatever file was sent).
  `initial_wpt` -1 in 26 of them, 4 or 5 in three; the pick is `CLOSEST`, `NEXT` or
  `User specified`. 11 have no `list_when_wpt_dist` (a b_arg the file does not set is not
  echoed: the behavior's default applies). 2 to 10 waypoints (more than the 8 of
  standard firmware). 28 go on to print_waypoint_list(); the one that does not is a
  mission start (regm22.mi, 2022-01-15 14:41, mission time `12.49`) aborted before the
  glider steered. One log ends right after the table, cut mid-line. Other behaviors
  (yo, surface, sample) echo their files the same way and are not read here; one could
  not open its file (`ERROR behavior sample_8: beh_read_bargs_from_file(): Error opening
  c:/mafiles/sample02.ma`), which for a goto_list makes the echo incomplete. Not seen,
  but handled: another behavior number, a garbled or cut echo, print_waypoint_list()
  without its b_arg block, another goto file echoed (goto_l98.ma went once, with four
  missions, and was never read while logged).
- SFMC's block after the zModem transfers it pushed (`!zr` on the glider)::

      Starting zModem transfer of goto_l20.ma to/from sunfish size is 485
      zModem transfer DONE for file goto_l20.ma
      <dockserver command="!dockzr *.*">
      sending >goto_l20.ma< Sent                                 (all files first,
      archiving >/var/.../to-glider/goto_l20.ma< as >/var/.../archive/20220101T145129_goto_l20.ma< Successful
      deleting >/var/.../to-glider/goto_l20.ma< Successful        then archive+delete pairs)
      </dockserver>

  45 blocks: 34 sent 55 files (goto_l20.ma 15 times, goto_l98.ma, sample*.ma, yo20.ma,
  8 missions *.mi; commands `!dockzr *.*`, `!dockzr *.ma`, `!dockzr -archive *.ma`,
  `!dockzr *.mi`, `dockzr *.*`, `dockzr *.mi`, `dockzr -archive *.mi`), every archive
  name parses; 11 sent nothing (`not found>*.*<` and the usage text, `dockszr` among
  them), 10 of those in the middle of a dialog, splitting one of its lines in two (8
  sensor lines, 2 `GPS Location:`: 10 of the 28 warnings of the deployment).
  One zModem transfer of goto_l20.ma (2022-02-17 00:17) finished as the connection
  dropped, before SFMC's block: it is only a `FileSent`; the file went again at 11:33.

Robustness: a record is handed out once, when it is over: an echo when its
print_waypoint_list() table is whole (or a behavior line after the table ends it), when
the next goto_list echo begins, or at `finish()`; a transfer at `</dockserver>` (or the
next block, or `finish()`). A garbled line is skipped with a warning naming it; an echo
missing anything (a b_arg or waypoint row unreadable or lost, a count that disagrees,
the file list and the table disagreeing, the glider failing to open the file, no b_arg
block at all) is reported with `complete=False`, its `problems`, and a warning at its
first line: never as a shorter list that looks whole. A line without its line end at
the end of the log (a dropped connection) is not read: a number cut short still parses.
An echo split over two connections (never seen here) gives two records, each
incomplete or without a pick, one per log. Limits: a b_arg line lost outright (gone
with its line end, not garbled) cannot be told from one the file does not set; and a
digit garbled into another digit is caught only by the table's cross-check.
"""
from __future__ import annotations

import copy
import math
import re
from datetime import datetime
from pathlib import PurePosixPath, PureWindowsPath
from types import MappingProxyType

from engine.slocum import dialog_lines as dl
from engine.slocum.archive_name import parse_archive_name
from engine.slocum.dialog_lines import GarbledLine
from engine.slocum.goto import BArg
from engine.slocum.surfacing import FixRef, GotoListLoaded, LogWarning, Transfer
from engine.utc import utc_iso

__all__ = ["LoadsReader", "goto_loaded_to_json", "transfer_to_json"]

# `1360107  7 behavior goto_list_6: ...`: mission time, the cycle number when it changed,
# `ERROR` for errors. The prefix is optional so that a line whose start was garbled away
# still counts as its behavior's.
_BEHAVIOR_LINE = re.compile(
    r"(?:(?P<mt>\d+(?:\.\d+)?)\s+(?:\d+\s+)?)?(?P<error>ERROR\s+)?behavior\s+(?P<behavior>\w+)\s*:\s*"
    r"(?P<rest>.*?)\s*$", re.ASCII)
_GOTO_BEHAVIOR = re.compile(r"goto_list_\d+", re.ASCII | re.IGNORECASE)
# The glider's names are 8.3 DOS names; anything else in one is line noise.
_READING_B_ARGS = re.compile(r"Reading\s+b_args\s+from\s+(?P<file>[\w.-]+)$", re.ASCII)
_READING_WAYPOINTS = re.compile(r"Reading\s+waypoints\s+from\s+file\s*:?$")
_B_ARG = re.compile(r"(?P<name>[A-Za-z_]\w*)\s*\((?P<unit>[\w/%.-]*)\)\s*=\s*(?P<value>\S+)$", re.ASCII)
_FILE_ROW = re.compile(r"(?P<i>\d+)\s+lon\s*:\s*(?P<lon>\S+)\s+lat\s*:\s*(?P<lat>\S+)$", re.ASCII)
_PICK = re.compile(r"pick_initial_wpt\(\)\s*:\s*(?P<how>.*?)\s*wpt\s*#\s*(?P<i>\d+)$", re.ASCII)
_OPEN_ERROR = re.compile(r"beh_read_bargs_from_file\(\)\s*:\s*Error\s+opening\s+(?P<path>\S+)")

# print_waypoint_list()'s table: no prefix, latitude FIRST.
_TABLE_START = re.compile(r"print_waypoint_list\(\)\s*:?$")
_TABLE_COUNT = re.compile(r"(?P<what>num_wpts_listed|num_wpts_to_run)\s*=\s*(?P<n>-?\d+)$", re.ASCII)
_TABLE_INITIAL = re.compile(r"initial_wpt\s*=\s*#?\s*(?P<n>-?\d+)$", re.ASCII)
_TABLE_HEADER = re.compile(r"#\s*lat\s+lon\s+lmc_x\s+lmc_y$")
_TABLE_ROW = re.compile(r"#(?P<i>\d+)\s+(?P<lat>\S+)\s+(?P<lon>\S+)\s+(?P<x>-?\d+)\s+(?P<y>-?\d+)$", re.ASCII)

# SFMC's block around what it sent. The names between > and < are SFMC's, as it wrote them.
_BLOCK_START = re.compile(r"<\s*dockserver\s+command\s*=\s*\"(?P<command>[^\"]*)\"\s*>$")
_BLOCK_END = re.compile(r"<\s*/\s*dockserver\s*>$")
_SFMC_FILE = re.compile(
    r"(?P<verb>sending|archiving|deleting)\s*>(?P<src>[^<>]+)<(?:\s*as\s*>(?P<dst>[^<>]+)<)?\s*(?P<status>\w+)$")
_ZMODEM_START = re.compile(r"Starting\s+zModem\s+transfer\s+of\s+(?P<name>\S+)\s+to/from\s+\S+\s+size\s+is\s+"
                           r"(?P<size>\d+)$", re.ASCII | re.IGNORECASE)

# The table prints DDMM to 3 decimals, the file echo to 4: they agree within half the last digit,
# compared in degrees (59.9999' in the file is 1 deg 00.000' in the table, 40 apart as DDMM numbers).
_TABLE_TOLERANCE_DEG = (0.0005 + 1e-9) / 60.0


class _GarbledRow(GarbledLine):
    """A file-echo waypoint row that cannot be read (print_waypoint_list() may stand in)."""


class _GarbledTable(GarbledLine):
    """A print_waypoint_list() line that cannot be read (a cross-check: the file echo may stand in)."""


class _GarbledPick(GarbledLine):
    """A pick_initial_wpt() line that cannot be read (the table's initial_wpt may stand in)."""


def _base_name(path: str) -> str:
    """The file name of an SFMC path (POSIX) or a glider path (`c:/mafiles/x.ma`)."""
    return PureWindowsPath(PurePosixPath(path).name).name


def _position(text: str, *, lat: bool, what: str) -> tuple[float, float]:
    """DDMM text -> (decimal degrees, DDMM); GarbledLine for garbage or the no-value sentinel."""
    deg = dl.position(text, limit=90.0 if lat else 180.0, what=what)
    if deg is None:
        raise GarbledLine(f"{what} {text!r} is the no-value sentinel")
    return deg, float(text)


def _row_position(m: re.Match, what: str, garbled: type[GarbledLine]) -> tuple[float, float, float, float]:
    """A waypoint row's (lat, lon, lat DDMM, lon DDMM); `garbled` names the first bad column in the line's order."""
    read = {}
    try:
        for key in sorted(("lat", "lon"), key=m.start):
            word = "latitude" if key == "lat" else "longitude"
            read[key] = _position(m[key], lat=key == "lat", what=f"{what} {word}")
    except GarbledLine as exc:
        raise garbled(str(exc)) from None
    (lat, lat_ddmm), (lon, lon_ddmm) = read["lat"], read["lon"]
    return lat, lon, lat_ddmm, lon_ddmm


def _whole_number(text: str, what: str) -> int | float:
    value = dl.number(text, what)
    return int(value) if value.is_integer() else value


class _Echo:
    """One goto_list echo being read."""

    def __init__(self, line: int, behavior: str | None, file_name: str | None,
                 mission_time_s: float | None, fix: FixRef | None):
        self.line = line
        self.behavior = behavior
        self.file_name = file_name
        self.mission_time_s = mission_time_s
        self.fix = fix
        self.b_args: dict[str, BArg] = {}
        self.in_rows = False                       # past `Reading waypoints from file:`
        self.rows: dict[int, tuple[float, float, float, float]] = {}   # i -> lat, lon, lat DDMM, lon DDMM
        self.pick: tuple[str, int] | None = None
        self.table: _Table | None = None
        self.problems: list[str] = []              # each makes the record incomplete
        self.row_problems: list[str] = []          # unless print_waypoint_list() gives the list
        self.table_problems: list[str] = []        # unless the file echo gives the list
        self.pick_garbled = False                  # matters only if the table gives no initial_wpt

    def problem(self, message: str) -> None:
        if message not in self.problems:
            self.problems.append(message)


class _Table:
    """print_waypoint_list()'s lines."""

    def __init__(self, line: int):
        self.line = line
        self.listed: int | None = None
        self.to_run: int | None = None
        self.initial: int | None = None
        self.rows: dict[int, tuple[float, float, float, float]] = {}

    @property
    def whole(self) -> bool:
        return self.listed is not None and len(self.rows) == self.listed and \
            set(self.rows) == set(range(self.listed))


class _Sent:
    """One file of an SFMC block being read."""

    def __init__(self, name: str, line: int, status: str | None, fix: FixRef | None):
        self.name, self.line, self.status, self.fix = name, line, status, fix
        self.archived_as: str | None = None
        self.archived_at: datetime | None = None
        self.deleted = False


class _Block:
    """One `<dockserver command=...>` ... `</dockserver>` block being read."""

    def __init__(self, command: str | None):
        self.command = command
        self.files: dict[str, _Sent] = {}


class LoadsReader:
    """The echo and transfer lines of ONE log, fed by `DialogParser` one line at a time.

    `read()` takes a stripped line that is not part of a surface dialog; `finish()` ends
    what is open. Both put records and `LogWarning`s on `out`, in the order they
    happened, for the parser to take with `take()`. Never raises for any input.
    """

    def __init__(self, log_file: str, connection_start: datetime | None):
        self.log_file = log_file
        self.connection_start = connection_start
        self.out: list[GotoListLoaded | Transfer | LogWarning] = []
        self._echo: _Echo | None = None
        self._block: _Block | None = None
        self._zmodem: dict[str, list] = {}         # name -> [bytes, done] since the last block

    def copy(self) -> LoadsReader:
        return copy.deepcopy(self)

    def take(self) -> list:
        out, self.out = self.out, []
        return out

    @staticmethod
    def wants(text: str) -> bool:
        """Cheap first test (most chatter is not ours)."""
        return ("behavior" in text or text[:1] in "#<snadiSpz" or "zModem" in text)

    # -- input -------------------------------------------------------------------

    def read(self, text: str, line: int, fix: FixRef | None, *, partial: bool = False) -> None:
        """One stripped line; `partial` when it had no line end (the log's cut-off end)."""
        try:
            self._read(text, line, fix, partial)
        except GarbledLine as exc:
            echo = self._echo
            if echo is not None:
                what = f"line {line} unreadable ({exc})"
                if isinstance(exc, _GarbledRow):
                    echo.row_problems.append(what)
                elif isinstance(exc, _GarbledTable):
                    echo.table_problems.append(what)
                elif isinstance(exc, _GarbledPick):
                    echo.pick_garbled = True
                elif self._relevant_to_echo(text):
                    echo.problem(what)
            self._warn(line, str(exc))

    def finish(self) -> None:
        self._close_echo()
        self._close_block()

    def _read(self, text: str, line: int, fix: FixRef | None, partial: bool) -> None:
        if "behavior" in text:
            m = _BEHAVIOR_LINE.match(text)
            if m is not None:
                self._read_behavior(m, line, fix, partial, text)
                return
        echo = self._echo
        if echo is not None and echo.table is not None and self._read_table(text, line, partial):
            return
        if text[:5] == "print" and _TABLE_START.match(text):
            if partial:
                return self._cut(line, "table")
            if echo is None or echo.table is not None:
                # A table with no echo before it (or a second table): the list the glider
                # built, without the file it came from.
                self._close_echo()
                echo = self._echo = _Echo(line, None, None, None, fix)
                echo.problem("print_waypoint_list() without a `Reading b_args from` block: "
                             "the file and its b_args are unknown")
            echo.table = _Table(line)
            return
        self._read_sfmc(text, line, fix, partial)

    def _cut(self, line: int, bucket: str | None = None) -> None:
        """A line of ours without its line end: not read (a number cut short still parses)."""
        echo = self._echo
        if echo is not None and bucket is not None:
            what = f"line {line} cut short at the end of the log"
            if bucket == "row":
                echo.row_problems.append(what)
            elif bucket == "table":
                echo.table_problems.append(what)
            elif bucket == "pick":
                echo.pick_garbled = True
            else:
                echo.problem(what)
        self._warn(line, "line cut short at the end of the log: not read")

    @staticmethod
    def _relevant_to_echo(text: str) -> bool:
        return "goto_list" in text

    # -- the echo ----------------------------------------------------------------

    def _read_behavior(self, m: re.Match, line: int, fix: FixRef | None, partial: bool, text: str) -> None:
        behavior, rest = m["behavior"], m["rest"]
        echo = self._echo
        if echo is not None and echo.table is not None:
            # The glider goes on after its table: the echo is over.
            self._close_echo()
            echo = None
        if not _GOTO_BEHAVIOR.fullmatch(behavior):
            return
        mt = float(m["mt"]) if m["mt"] is not None else None
        if partial:
            if "lon" in rest:
                self._cut(line, "row")
            elif rest[:5] == "pick_":
                self._cut(line, "pick")
            elif rest[:5] == "Readi" or "=" in rest or m["error"]:
                self._cut(line, "echo")
            return
        reading = _READING_B_ARGS.match(rest)
        if reading is not None:
            self._close_echo()
            self._echo = _Echo(line, behavior, reading["file"], mt, fix)
            return
        if m["error"]:
            opened = _OPEN_ERROR.search(rest)
            if opened is not None:
                echo = self._echo_for(behavior, line, mt, fix)
                echo.problem(f"the glider could not open {opened['path']}")
                self._close_echo()
            return
        if _READING_WAYPOINTS.match(rest):
            echo = self._echo_for(behavior, line, mt, fix)
            echo.in_rows = True
            return
        b_arg = _B_ARG.match(rest)
        if b_arg is not None:
            self._read_b_arg(b_arg, behavior, line, mt, fix)
            return
        row = _FILE_ROW.match(rest)
        if row is not None:
            self._read_file_row(row, behavior, line, mt, fix)
            return
        pick = _PICK.match(rest)
        if pick is not None:
            echo = self._echo_for(behavior, line, mt, fix, lone_ok=True)
            how = re.sub(r"\s*waypoint\s+selected$", "", pick["how"]).strip()
            echo.pick = (how, int(pick["i"]))
            return
        # What is left of an echo line, garbled beyond recognition.
        if "lon" in rest and "lat" in rest:
            self._echo_for(behavior, line, mt, fix)
            raise _GarbledRow(f"unreadable {behavior} waypoint line")
        if "(" in rest and "=" in rest:
            self._echo_for(behavior, line, mt, fix)
            raise GarbledLine(f"unreadable {behavior} b_arg line")
        if rest.startswith("pick_initial"):
            self._echo_for(behavior, line, mt, fix, lone_ok=True)
            raise _GarbledPick(f"unreadable {behavior} pick_initial_wpt() line")
        if rest.startswith("Reading b_arg"):
            # A new echo of an unknown file begins.
            self._open_lost(behavior, line, mt, fix, f"its `Reading b_args from` line {line} is unreadable")
            raise GarbledLine(f"unreadable {behavior} Reading b_args line")
        if rest.startswith("Reading"):
            self._echo_for(behavior, line, mt, fix)
            raise GarbledLine(f"unreadable {behavior} Reading line")
        # STATE / SUBSTATE and the rest of the behavior's chatter: not the echo's business.

    def _echo_for(self, behavior: str, line: int, mt: float | None, fix: FixRef | None, *,
                  lone_ok: bool = False) -> _Echo:
        """The open echo of `behavior`, or a new one whose `Reading b_args` line was lost."""
        echo = self._echo
        if echo is not None and echo.behavior == behavior and echo.table is None:
            return echo
        if lone_ok:
            return self._open_lost(behavior, line, mt, fix, "no `Reading b_args from` block before the "
                                   "pick: the file and its b_args are unknown")
        return self._open_lost(behavior, line, mt, fix)

    def _open_lost(self, behavior: str, line: int, mt: float | None, fix: FixRef | None,
                   why: str | None = None) -> _Echo:
        """A new echo that begins without its `Reading b_args from` line (lost or garbled away)."""
        self._close_echo()
        echo = self._echo = _Echo(line, behavior, None, mt, fix)
        echo.problem(why or f"its `Reading b_args from` line was not read (first echo line {line})")
        return echo

    def _read_b_arg(self, m: re.Match, behavior: str, line: int, mt: float | None, fix: FixRef | None) -> None:
        echo = self._echo_for(behavior, line, mt, fix)
        if echo.in_rows or echo.pick is not None:      # b_args come first: this is another echo
            echo = self._open_lost(behavior, line, mt, fix)
        name = m["name"]
        value = _whole_number(m["value"], f"{behavior} b_arg {name}")
        if name in echo.b_args:
            echo.problem(f"b_arg {name} echoed twice (line {line})")
        echo.b_args[name] = BArg(name, m["unit"].strip(), value)

    def _read_file_row(self, m: re.Match, behavior: str, line: int, mt: float | None, fix: FixRef | None) -> None:
        echo = self._echo_for(behavior, line, mt, fix)
        if echo.pick is not None:                      # rows come before the pick: another echo
            echo = self._open_lost(behavior, line, mt, fix)
        i = int(m["i"])
        echo.in_rows = True
        position = _row_position(m, f"{behavior} waypoint {i}", _GarbledRow)
        if i in echo.rows:
            echo.row_problems.append(f"waypoint {i} echoed twice (line {line})")
        echo.rows[i] = position

    def _read_table(self, text: str, line: int, partial: bool) -> bool:
        """A line of the open echo's print_waypoint_list() table; False when it is not one."""
        echo = self._echo
        table = echo.table
        first = text[:1]
        if first != "#" and text[:3] not in ("num", "ini"):
            return False
        if partial:
            self._cut(line, "table")
            return True
        if first == "#":
            if _TABLE_HEADER.match(text):
                return True
            m = _TABLE_ROW.match(text)
            if m is None:
                raise _GarbledTable("unreadable print_waypoint_list() row")
            i = int(m["i"])
            position = _row_position(m, f"print_waypoint_list() #{i}", _GarbledTable)
            if i in table.rows:
                echo.table_problems.append(f"print_waypoint_list() #{i} printed twice (line {line})")
            table.rows[i] = position
            if table.whole:
                self._close_echo()
            return True
        m = _TABLE_COUNT.match(text)
        if m is not None:
            setattr(table, "listed" if m["what"] == "num_wpts_listed" else "to_run", int(m["n"]))
            if table.listed == 0:
                self._close_echo()
            return True
        m = _TABLE_INITIAL.match(text)
        if m is not None:
            table.initial = int(m["n"])
            return True
        if text.startswith(("num_wpts", "initial_wpt")):
            raise _GarbledTable("unreadable print_waypoint_list() line")
        return False

    def _close_echo(self) -> None:
        echo, self._echo = self._echo, None
        if echo is None:
            return
        record = _loaded(self.log_file, echo)
        if record.problems:
            what = record.file_name or "an unknown file"
            self._warn(record.line, f"goto_list echo of {what} ({record.behavior or 'behavior unknown'}) "
                                    f"incomplete: {'; '.join(record.problems)}")
        self.out.append(record)

    # -- SFMC's transfers --------------------------------------------------------

    def _read_sfmc(self, text: str, line: int, fix: FixRef | None, partial: bool) -> None:
        first = text[:1]
        if first == "S" and "zModem" in text:
            m = _ZMODEM_START.match(text)
            if m is not None and not partial:
                self._zmodem[m["name"]] = [int(m["size"]), False]
            return
        if first == "<":
            if partial:
                return self._cut(line)
            m = _BLOCK_START.match(text)
            if m is not None:
                self._close_block()
                self._block = _Block(m["command"])
            elif _BLOCK_END.match(text):
                self._close_block()
            return
        if first not in "sad":
            return
        m = _SFMC_FILE.match(text)
        if m is None:
            if text.startswith(("sending >", "archiving >", "deleting >")):
                if partial:
                    return self._cut(line)
                raise GarbledLine(f"unreadable SFMC {text.split(' ', 1)[0]} line")
            return
        if partial:
            return self._cut(line)
        verb, status = m["verb"], m["status"]
        block = self._block
        if block is None:       # its `<dockserver command=...>` line was garbled
            block = self._block = _Block(None)
        if verb == "sending":
            name = _base_name(m["src"])
            if name in block.files:
                self._warn(line, f"SFMC reported sending {name} twice in one block")
            block.files[name] = _Sent(name, line, status, fix)
            return
        name = _base_name(m["src"])
        sent = block.files.get(name)
        if sent is None:
            self._warn(line, f"SFMC {verb} {name} with no `sending >{name}<` line before it")
            sent = block.files[name] = _Sent(name, line, None, fix)
        if verb == "deleting":
            sent.deleted = status == "Successful"
            return
        if m["dst"] is None:
            raise GarbledLine(f"SFMC archiving line for {name} names no archive file")
        if status != "Successful":
            self._warn(line, f"SFMC could not archive {name} ({status})")
            return
        archived = _base_name(m["dst"])
        parsed = parse_archive_name(archived)
        if parsed is None:
            self._warn(line, f"archive name {archived!r} is not <YYYYMMDDTHHMMSS>_<name>")
        elif parsed[1] != name:
            self._warn(line, f"{name} archived under another file's name, {archived!r}")
        sent.archived_as = archived
        sent.archived_at = None if parsed is None else parsed[0]

    def file_done(self, name: str) -> None:
        """`zModem transfer DONE for file F` (the parser's `FileSent`)."""
        got = self._zmodem.setdefault(name, [None, False])
        got[1] = True

    def _close_block(self) -> None:
        block, self._block = self._block, None
        if block is None:
            return
        for sent in block.files.values():
            size, done = self._zmodem.get(sent.name, (None, False))
            self.out.append(Transfer(
                name=sent.name, log_file=self.log_file, line=sent.line, status=sent.status,
                command=block.command, archived_as=sent.archived_as, archived_at=sent.archived_at,
                deleted=sent.deleted, zmodem_bytes=size, zmodem_done=done,
                connection_start=self.connection_start, fix=sent.fix))
        self._zmodem = {}

    def _warn(self, line: int, message: str) -> None:
        self.out.append(LogWarning(self.log_file, line, message))


def _loaded(log_file: str, echo: _Echo) -> GotoListLoaded:
    """The record of an echo that is over: what it says, and what it is missing."""
    problems = list(echo.problems)
    n = echo.b_args.get("num_waypoints")
    count = None
    if n is not None:
        if isinstance(n.value, int) and n.value >= 0:
            count = n.value
        else:
            problems.append(f"num_waypoints {n.value!r} is not a count")
    elif echo.file_name is not None:
        problems.append("no num_waypoints b_arg read")
    rows, table = echo.rows, echo.table
    file_whole = count is not None and set(rows) == set(range(count)) and not echo.row_problems
    table_whole = (table is not None and table.whole and not echo.table_problems
                   and (count is None or table.listed == count))

    # The file echo's rows, else print_waypoint_list()'s; each stands in for the other.
    row_problems = list(echo.row_problems)
    if count is not None:
        missing = [i for i in range(count) if i not in rows]
        extra = sorted(i for i in rows if i >= count)
        if missing and (rows or echo.in_rows or echo.file_name is not None):
            row_problems.append(f"{count - len(missing)} of {count} waypoint rows read "
                                f"(missing {', '.join(map(str, missing))})")
        if extra:
            row_problems.append(f"waypoint rows beyond num_waypoints {count}: {', '.join(map(str, extra))}")
    table_problems = list(echo.table_problems)
    if table is not None and not table.whole:
        table_problems.append("print_waypoint_list() incomplete" if table.listed is not None
                              else "print_waypoint_list() without num_wpts_listed")
    if table is not None and table.whole and count is not None and table.listed != count:
        problems.append(f"print_waypoint_list() lists {table.listed} waypoints, num_waypoints is {count}")

    if file_whole:
        points, source = tuple((rows[i][0], rows[i][1]) for i in range(count)), "file"
        if table_whole:
            for i in range(count):
                a, b = rows[i], table.rows[i]
                if abs(a[0] - b[0]) > _TABLE_TOLERANCE_DEG or abs(a[1] - b[1]) > _TABLE_TOLERANCE_DEG:
                    problems.append(f"print_waypoint_list() #{i} ({b[2]:.3f}, {b[3]:.3f}) disagrees with "
                                    f"the file's waypoint {i} ({a[2]:.4f}, {a[3]:.4f})")
    elif table_whole:
        points, source = tuple((table.rows[i][0], table.rows[i][1]) for i in range(table.listed)), \
            "print_waypoint_list"
    else:
        problems += row_problems + table_problems
        if rows:
            points, source = tuple((rows[i][0], rows[i][1]) for i in sorted(rows)), "file"
        elif table is not None and table.rows:
            points, source = tuple((table.rows[i][0], table.rows[i][1]) for i in sorted(table.rows)), \
                "print_waypoint_list"
        else:
            points, source = (), None
            if echo.file_name is not None and count is None:
                problems.append("no waypoint read")

    initial = how = None
    if echo.pick is not None:
        how, initial = echo.pick
    table_initial = table.initial if table is not None else None
    if initial is None:
        initial = table_initial
        if initial is None and echo.pick_garbled:
            problems.append("the initial waypoint the glider picked is unreadable")
    elif table_initial is not None and table_initial != initial:
        problems.append(f"pick_initial_wpt() chose #{initial}, print_waypoint_list() says #{table_initial}")
    if initial is not None and points and not 0 <= initial < len(points):
        problems.append(f"initial waypoint #{initial} is not in the list of {len(points)}")
    problems = list(dict.fromkeys(problems))
    return GotoListLoaded(
        log_file=log_file, line=echo.line, behavior=echo.behavior, file_name=echo.file_name,
        b_args=MappingProxyType(dict(echo.b_args)), waypoints=points, complete=not problems,
        mission_time_s=echo.mission_time_s, waypoints_from=source, initial_wpt=initial,
        initial_wpt_how=how, fix=echo.fix, problems=tuple(problems))


# ---------------------------------------------------------------- JSON

def _fix_json(fix: FixRef | None) -> dict | None:
    if fix is None:
        return None
    return {"vehicle": fix.vehicle, "fix_time": utc_iso(fix.fix_time), "lat": fix.lat, "lon": fix.lon}


def _finite(x):
    return None if isinstance(x, float) and not math.isfinite(x) else x


def goto_loaded_to_json(g: GotoListLoaded) -> dict:
    """The JSON object `genios log parse --json` prints for one goto_list echo."""
    return {
        "file_name": g.file_name,
        "behavior": g.behavior,
        "complete": g.complete,
        "problems": list(g.problems),
        "b_args": {name: {"value": _finite(b.value), "unit": b.unit} for name, b in g.b_args.items()},
        "waypoints": [{"lat": lat, "lon": lon} for lat, lon in g.waypoints],
        "waypoints_from": g.waypoints_from,
        "initial_wpt": g.initial_wpt,
        "initial_wpt_how": g.initial_wpt_how,
        "mission_time_s": g.mission_time_s,
        "fix": _fix_json(g.fix),
        "log_file": g.log_file,
        "line": g.line,
    }


def transfer_to_json(t: Transfer) -> dict:
    """The JSON object `genios log parse --json` prints for one file SFMC sent."""
    return {
        "name": t.name,
        "sent": t.sent,
        "status": t.status,
        "archived_as": t.archived_as,
        "archived_at": None if t.archived_at is None else utc_iso(t.archived_at),
        "deleted": t.deleted,
        "command": t.command,
        "zmodem_bytes": t.zmodem_bytes,
        "zmodem_done": t.zmodem_done,
        "connection_start": None if t.connection_start is None else utc_iso(t.connection_start),
        "fix": _fix_json(t.fix),
        "log_file": t.log_file,
        "line": t.line,
    }
