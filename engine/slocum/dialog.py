"""SFMC dialog logs -> surfacings, incrementally, as the dockserver writes them.

A log holds one connection: several repeats of the surface dialog (one GPS fix),
menus, zmodem chatter and science-computer text, with CR, LF and CRLF line ends
mixed. `DialogParser` reads one growing file a chunk at a time and reports a
surfacing as soon as its first dialog's GPS fix and sensor block are complete, so
the engine can upload while the glider is still on the surface; later repeats of
the same fix update that surfacing instead of adding one. What the glider loaded
(its goto_list echo) and what SFMC sent it are read by `engine.slocum.dialog_loads`
and handed out once each, when over (`goto_loaded`, `transfers`).

Garbled lines are skipped with a `LogWarning` naming the file and line; no input
makes `feed()` or `finish()` raise. Line numbers count CR, LF and CRLF each as one
line end (Python's universal newlines), the way the parser splits the text.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field, replace
from datetime import datetime, timedelta, timezone
from pathlib import Path, PurePath
from types import MappingProxyType
from typing import Iterable

from engine.slocum import dialog_lines as dl
from engine.slocum.dialog_lines import GarbledLine
from engine.slocum.dialog_loads import LoadsReader
from engine.slocum.surfacing import (
    AbortHistory, DeviceCounts, FileSent, FixRef, GotoListLoaded, LogWarning, MafilesReread, Sensor,
    Surfacing, Transfer, WaypointReport, same_fix_at,
)
from engine.utc import utc_iso

__all__ = [
    "DialogParser", "LogParse", "ParseUpdate", "connection_start_from_name",
    "glider_from_name", "merge_log_parses", "merge_same_fix", "parse_log_bytes", "parse_log_files",
    "report_order", "same_fix", "surfacing_to_json",
]



@dataclass
class ParseUpdate:
    """What one `feed()`/`finish()` produced: surfacings new or changed (latest state).

    The other lists hold what happened, each item once: goto_list echoes and SFMC
    transfers are handed out when they are over (see `engine.slocum.dialog_loads`).
    """

    surfacings: list[Surfacing] = field(default_factory=list)
    files_sent: list[FileSent] = field(default_factory=list)
    mafiles_reread: list[MafilesReread] = field(default_factory=list)
    warnings: list[LogWarning] = field(default_factory=list)
    goto_loaded: list[GotoListLoaded] = field(default_factory=list)
    transfers: list[Transfer] = field(default_factory=list)

    def __bool__(self) -> bool:
        return bool(self.surfacings or self.files_sent or self.mafiles_reread or self.warnings
                    or self.goto_loaded or self.transfers)


@dataclass
class LogParse(ParseUpdate):
    """Everything read from one or several whole log files (the same lists)."""


# ---------------------------------------------------------------- identity

def same_fix(a: Surfacing, b: Surfacing) -> bool:
    """True when `a` and `b` are one GPS fix (repeats, or a reconnect in another file)."""
    return a.vehicle == b.vehicle and same_fix_at(a.fix_time.timestamp(), a.lat, a.lon,
                                                  b.fix_time.timestamp(), b.lat, b.lon)


def report_order(s: Surfacing) -> tuple:
    """Which report of one fix came first: by Curr Time, then connection (file-name stamp), then line.

    Merging in this order makes whole-file parsing and incremental polling agree.
    """
    stamp = connection_start_from_name(s.log_file)
    return (s.curr_time or s.fix_time, stamp is None, stamp or datetime.min.replace(tzinfo=timezone.utc),
            s.log_file, s.line)


def merge_same_fix(earlier: Surfacing, later: Surfacing) -> Surfacing:
    """One surfacing from two reports of the same fix, `earlier` seen first.

    The first report keeps its identity (fix time, position, file, line, Curr Time);
    header fields it lacked are filled from the later one; sensors and the
    waypoint take the latest values; `dialogs` add up. Across files (a
    reconnect) the connection end is the latest connection's (None while open).
    """
    if later.log_file != earlier.log_file:
        connection_end = later.connection_end
    else:
        connection_end = later.connection_end or earlier.connection_end
    starts = [t for t in (earlier.connection_start, later.connection_start) if t is not None]
    dr = (earlier.dr_lat, earlier.dr_lon)
    if None in dr:
        dr = (later.dr_lat, later.dr_lon)
    return replace(
        earlier,
        dr_lat=dr[0], dr_lon=dr[1],
        curr_time=earlier.curr_time or later.curr_time,
        last_dialog_time=max((t for t in (earlier.last_dialog_time, later.last_dialog_time) if t is not None),
                             default=None),
        mission_time_s=(earlier.mission_time_s if earlier.mission_time_s is not None
                        else later.mission_time_s),
        mission_name=earlier.mission_name or later.mission_name,
        mission_num=earlier.mission_num or later.mission_num,
        because=earlier.because or later.because,
        sensors=MappingProxyType({**earlier.sensors, **later.sensors}),
        waypoint=later.waypoint or earlier.waypoint,
        connection_start=min(starts) if starts else None,
        connection_end=connection_end,
        dialogs=earlier.dialogs + later.dialogs,
        devices=later.devices or earlier.devices,
        abort_history=later.abort_history or earlier.abort_history,
    )


# ---------------------------------------------------------------- file names

_NAME_SFMC8 = re.compile(r"^(?P<glider>.+?)_(?P<stamp>\d{8}T\d{6})_(?P<rest>[^.]+)\.log$", re.I)
_NAME_LEGACY = re.compile(r"^(?P<glider>.+?)_(?P<via>[A-Za-z]+)_(?P<stamp>\d{8}T\d{6})\.log$", re.I)


def _name_match(log_file: str):
    name = PurePath(str(log_file)).name
    return _NAME_SFMC8.match(name) or _NAME_LEGACY.match(name)


def connection_start_from_name(log_file: str) -> datetime | None:
    """The UTC connection start stamped in a dialog-log file name, or None.

    SFMC 8.x: `<glider>_<YYYYMMDDTHHMMSS>_<transport>_<port>.log`;
    legacy: `<glider>_<modem|network>_<YYYYMMDDTHHMMSS>.log`.
    """
    m = _name_match(log_file)
    if m is None:
        return None
    try:
        return datetime.strptime(m["stamp"], "%Y%m%dT%H%M%S").replace(tzinfo=timezone.utc)
    except ValueError:
        return None


def glider_from_name(log_file: str) -> str | None:
    """The glider name a dialog-log file name starts with, or None."""
    m = _name_match(log_file)
    return None if m is None else m["glider"]


# ---------------------------------------------------------------- the parser

class _Dialog:
    """One surface dialog being read (mutable; becomes a Surfacing when it ends)."""

    __slots__ = ("line", "vehicle", "curr_time", "mission_time_s", "dr", "gps", "gps_line",
                 "sensors", "in_sensors", "header_vehicle", "because", "mission_name",
                 "mission_num")

    def __init__(self, line: int, header: _Header):
        self.line = line
        self.vehicle: str | None = None
        self.curr_time: datetime | None = None
        self.mission_time_s: float | None = None
        self.dr: tuple[float | None, float | None] | None = None
        self.gps: tuple[float | None, float | None, float | None] | None = None
        self.gps_line = 0
        self.sensors: dict[str, tuple] = {}   # name -> (name, value, unit, age_s)
        self.in_sensors = False          # past `GPS Location:`: only sensor lines follow
        self.header_vehicle = header.vehicle
        self.because = header.because
        self.mission_name = header.mission_name
        self.mission_num = header.mission_num

    def copy(self) -> _Dialog:
        other = object.__new__(_Dialog)
        for name in self.__slots__:
            setattr(other, name, getattr(self, name))
        other.sensors = dict(self.sensors)
        return other


class _Header:
    """`Glider X at surface.` / `Because:` / `MissionName:` lines awaiting their dialog."""

    __slots__ = ("vehicle", "because", "mission_name", "mission_num")

    def __init__(self) -> None:
        self.vehicle = self.because = self.mission_name = self.mission_num = None

    def copy(self) -> _Header:
        other = _Header()
        for name in self.__slots__:
            setattr(other, name, getattr(self, name))
        return other


_HEAD_FIELDS = {"vehicle": "vehicle", "curr_time": "curr_time", "dr": "dr", "gps": "gps"}
_HEAD_KINDS = frozenset((*_HEAD_FIELDS, "gps_rejected"))


class DialogParser:
    """Incremental parser for ONE growing log file; keeps its place, never re-parses bytes.

    `feed(new_bytes)` as the file grows, `finish()` at end of input. Each returns a
    `ParseUpdate`; `surfacings`, `files_sent`, `mafiles_reread`, `goto_loaded`,
    `transfers` and `warnings` hold everything so far.
    """

    def __init__(self, log_file: str, *, now: datetime | None = None):
        self.log_file = str(log_file)
        self.bytes_consumed = 0
        self.files_sent: list[FileSent] = []
        self.mafiles_reread: list[MafilesReread] = []
        self.goto_loaded: list[GotoListLoaded] = []
        self.transfers: list[Transfer] = []
        self.warnings: list[LogWarning] = []
        self._now = now
        self._connection_start = connection_start_from_name(self.log_file)
        self._loads = LoadsReader(self.log_file, self._connection_start)
        self._fix_ref: FixRef | None = None     # the surfacing of the latest dialog with a fix
        self._partial = False                   # reading a last line that has no line end
        self._name_glider = glider_from_name(self.log_file)
        self._tail = bytearray()        # bytes after the last line end
        self._after_cr = False          # the last byte fed ended a line with CR
        self._at_start = True           # a BOM can only come first
        self._line_no = 0
        self._dialog: _Dialog | None = None
        self._header = _Header()
        # This file's surfacings. Their `sensors` hold raw (name, value, unit,
        # age_s) tuples: Sensor records are made only for what is handed out, since
        # most sensor lines are superseded by the next dialog's.
        self._records: list[Surfacing] = []
        self._public: list[Surfacing | None] = []   # handed-out form, None = stale
        self._sensor_target: int | None = None  # surfacing stray sensor lines still belong to
        self._last: int | None = None           # surfacing of the latest dialog with a fix
        self._vehicle: str | None = None        # last vehicle name seen
        self._latest_curr_time: datetime | None = None
        self._update = ParseUpdate()
        self._dirty: dict[int, None] = {}

    @property
    def surfacings(self) -> list[Surfacing]:
        return [self._surfacing(i) for i in range(len(self._records))]

    def _surfacing(self, i: int) -> Surfacing:
        s = self._public[i]
        if s is None:
            r = self._records[i]
            s = self._public[i] = replace(r, sensors=MappingProxyType(
                {name: Sensor(*raw) for name, raw in r.sensors.items()}))
        return s

    def copy(self) -> DialogParser:
        """An independent parser at the same place in the file.

        Lets a caller see what `finish()` would give for a file that has stopped
        growing mid-line, without ending the real parser; cheap (no bytes re-read).
        """
        other = object.__new__(DialogParser)
        other.__dict__.update(self.__dict__)
        # Everything mutable is copied; records are frozen and their sensor dicts
        # are never changed once a dialog has become a record.
        other.files_sent, other.mafiles_reread = list(self.files_sent), list(self.mafiles_reread)
        other.goto_loaded, other.transfers = list(self.goto_loaded), list(self.transfers)
        other.warnings = list(self.warnings)
        other._loads = self._loads.copy()
        other._tail = bytearray(self._tail)
        other._records, other._public = list(self._records), list(self._public)
        other._dirty = dict(self._dirty)
        u = self._update
        other._update = ParseUpdate(list(u.surfacings), list(u.files_sent),
                                    list(u.mafiles_reread), list(u.warnings),
                                    list(u.goto_loaded), list(u.transfers))
        other._header = self._header.copy()
        other._dialog = None if self._dialog is None else self._dialog.copy()
        return other

    # -- input -------------------------------------------------------------

    def feed(self, data: bytes) -> ParseUpdate:
        """Parse bytes appended to the file; a partial last line waits for its end."""
        try:
            data = bytes(data)
            self.bytes_consumed += len(data)
            if self._after_cr and data:
                self._after_cr = False
                if data[:1] == b"\n":    # the LF of a CRLF whose CR ended the last chunk
                    data = data[1:]
            cut = max(data.rfind(b"\n"), data.rfind(b"\r"))
            if cut < 0:
                self._tail += data
            else:
                block = bytes(self._tail) + data[:cut + 1] if self._tail else data[:cut + 1]
                self._tail = bytearray(data[cut + 1:])
                self._after_cr = cut == len(data) - 1 and data[cut] == 0x0D
                self._read_block(block)
        except Exception as exc:  # noqa: BLE001 - telemetry must never stop the engine
            self._warn(self._line_no, f"parser error ({type(exc).__name__}: {exc}); bytes skipped")
        return self._take_update()

    def finish(self) -> ParseUpdate:
        """End of input: parse a partial last line and end the open dialog."""
        try:
            if self._tail:
                block, self._tail = bytes(self._tail), bytearray()
                self._partial = True
                try:
                    self._read_block(block)
                finally:
                    self._partial = False
            self._after_cr = False
            self._end_dialog()
            self._loads.finish()
            self._take_loads()
        except Exception as exc:  # noqa: BLE001
            self._warn(self._line_no, f"parser error ({type(exc).__name__}: {exc})")
        return self._take_update()

    def _read_block(self, block: bytes) -> None:
        text = block.decode("utf-8", "replace")
        if self._at_start:
            self._at_start = False
            if text.startswith("\ufeff"):
                text = text[1:]
        lines = text.replace("\r\n", "\n").replace("\r", "\n").split("\n")
        if lines[-1] == "":
            lines.pop()
        # The loop is the parser's hot path: sensor lines (most of a log) skip
        # the general dispatch.
        parse_sensor, read_line = dl.parse_sensor, self._read_line
        line_no = self._line_no
        for line in lines:
            line_no += 1
            text = line.strip()
            if not text:
                continue
            self._line_no = line_no
            try:
                if text[:7] == "sensor:":
                    d = self._dialog
                    if d is not None:
                        sensor = parse_sensor(text)     # (name, value, unit, age_s)
                        d.sensors[sensor[0]] = sensor
                    elif self._sensor_target is not None:
                        self._read_stray_sensor(text)
                else:
                    read_line(text)
            except GarbledLine as exc:
                self._warn(line_no, str(exc))
            except Exception as exc:  # noqa: BLE001
                self._warn(line_no, f"parser error ({type(exc).__name__}: {exc}); line skipped")
        self._line_no = line_no

    # -- one line ----------------------------------------------------------

    def _read_line(self, text: str) -> None:
        """One stripped, non-blank line that is not a sensor line."""
        kind = None
        if text[:3] in dl.KIND_PREFIXES:
            m = dl.LINE_KIND.match(text)
            if m is not None:
                kind = m.lastgroup
        if kind in _HEAD_KINDS:
            self._read_dialog_head(kind, text)
            return
        if self._dialog is not None:
            self._end_dialog()
        if kind is None:                        # chatter: stray sensors may still follow
            self._read_event(text)
            return
        self._sensor_target = None
        if kind == "at_surface":
            self._header = _Header()
            self._header.vehicle = dl.parse_at_surface(text)
        elif kind == "because":
            self._header.because = dl.parse_because(text)
        elif kind == "mission":
            self._header.mission_name, self._header.mission_num = dl.parse_mission(text)
        elif kind == "waypoint":
            self._read_waypoint(text)

    def _read_dialog_head(self, kind: str, text: str) -> None:
        d = self._dialog
        attr = _HEAD_FIELDS.get(kind)
        # A new dialog starts at `Vehicle Name:`, or at any head line that cannot
        # belong to the open one (its field already read, or its sensors begun).
        if d is None or d.in_sensors or kind == "vehicle" or (
                attr is not None and getattr(d, attr) is not None):
            self._end_dialog()
            self._sensor_target = None
            d = self._dialog = _Dialog(self._line_no, self._header)
            self._header = _Header()
        if kind == "vehicle":
            d.vehicle = self._vehicle = dl.parse_vehicle(text)
        elif kind == "curr_time":
            d.curr_time, d.mission_time_s = dl.parse_curr_time(text, self._now)
            self._latest_curr_time = d.curr_time
        elif kind == "dr":
            lat, lon, _ = dl.parse_location(text, "DR Location")
            d.dr = (lat, lon)
        elif kind == "gps":
            d.in_sensors = True
            d.gps_line = self._line_no
            d.gps = dl.parse_location(text, "GPS Location")

    def _read_stray_sensor(self, text: str) -> None:
        """A sensor line after noise split its block: it still belongs to that surfacing."""
        sensor = dl.parse_sensor(text)
        i = self._sensor_target
        r = self._records[i]
        self._set(i, replace(r, sensors={**r.sensors, sensor[0]: sensor}))

    def _read_waypoint(self, text: str) -> None:
        got = dl.parse_waypoint(text)
        if got is None or self._last is None:
            return
        lat, lon, range_m, bearing, age = got
        i = self._last
        self._set(i, replace(self._records[i],
                             waypoint=WaypointReport(lat, lon, range_m, bearing, age)))

    def _read_event(self, text: str) -> None:
        if self._loads.wants(text):
            self._loads.read(text, self._line_no, self._fix_ref, partial=self._partial)
            self._take_loads()
        low = text.lower()
        if low[:8] == "devices:":
            self._read_devices(text)
        elif low[:13] == "abort history":
            self._read_abort_history(text)
        elif "carrier" in low and dl.CARRIER_LOST.search(low):
            self._sensor_target = None
            if self._latest_curr_time is None:
                return
            for i, s in enumerate(self._records):
                if s.connection_end is None:
                    self._set(i, replace(s, connection_end=self._latest_curr_time))
        elif "transfer" in low:
            name = dl.parse_file_sent(text)
            if name:
                if not self._partial:
                    self._loads.file_done(name)
                item = FileSent(name, self.log_file, self._line_no)
                self.files_sent.append(item)
                self._update.files_sent.append(item)
        elif "file" in low and dl.is_mafiles_reread(text):
            item = MafilesReread(self.log_file, self._line_no)
            self.mafiles_reread.append(item)
            self._update.mafiles_reread.append(item)

    def _read_devices(self, text: str) -> None:
        """The device counts printed after a dialog belong to that dialog's surfacing."""
        devices = DeviceCounts(*dl.parse_devices(text))
        if self._last is not None and self._records[self._last].devices != devices:
            self._set(self._last, replace(self._records[self._last], devices=devices))

    def _read_abort_history(self, text: str) -> None:
        """`ABORT HISTORY:` lines, one field each, after a dialog: its surfacing's abort history.

        A `total` line starts the block; when a repeated dialog prints the same total, what
        the earlier block said is kept until its lines come again (an update cut mid-block
        never loses the cause of an abort it has already reported).
        """
        field, value = dl.parse_abort_history(text)
        if self._last is None:
            return
        i = self._last
        r = self._records[i]
        old = r.abort_history
        if field == "total":
            history = old if old is not None and old.total == value else AbortHistory(total=value)
        else:
            history = replace(old or AbortHistory(), **{field: value})
        if history != old:
            self._set(i, replace(r, abort_history=history))

    # -- dialogs into surfacings -------------------------------------------

    def _end_dialog(self) -> None:
        d, self._dialog = self._dialog, None
        if d is None or d.gps is None:
            return
        lat, lon, age = d.gps
        if lat is None or lon is None or age is None:
            return                              # no fix this time (69696969 / never)
        if d.curr_time is None:
            self._warn(d.gps_line, "GPS Location without a readable Curr Time: not used as a fix")
            return
        try:
            fix_time = d.curr_time - timedelta(seconds=age)
        except OverflowError:
            self._warn(d.gps_line, f"GPS Location age {age:g} secs is not a possible age")
            return
        vehicle = d.vehicle or d.header_vehicle or self._vehicle or self._name_glider
        if vehicle is None:
            self._warn(d.line, "dialog without a Vehicle Name: not used")
            return
        dr_lat, dr_lon = d.dr if d.dr is not None else (None, None)
        if dr_lat is None or dr_lon is None:
            dr_lat = dr_lon = None
        record = Surfacing(
            vehicle=vehicle, fix_time=fix_time, lat=lat, lon=lon, log_file=self.log_file,
            dr_lat=dr_lat, dr_lon=dr_lon, curr_time=d.curr_time, last_dialog_time=d.curr_time,
            mission_time_s=d.mission_time_s, mission_name=d.mission_name,
            mission_num=d.mission_num, because=d.because,
            sensors=d.sensors, connection_start=self._connection_start,
            dialogs=1, line=d.line,
        )
        for i, s in enumerate(self._records):
            if same_fix(s, record):
                self._set(i, merge_same_fix(s, record))
                break
        else:
            i = len(self._records)
            self._records.append(record)
            self._public.append(None)
            self._dirty[i] = None
        self._last = self._sensor_target = i
        self._fix_ref = FixRef.of(self._records[i])

    def _set(self, i: int, record: Surfacing) -> None:
        self._records[i] = record
        self._public[i] = None
        self._dirty[i] = None

    def _warn(self, line: int, message: str) -> None:
        w = LogWarning(self.log_file, line, message)
        self.warnings.append(w)
        self._update.warnings.append(w)

    def _take_loads(self) -> None:
        """What the echo and transfer reader finished, in the order it happened."""
        for item in self._loads.take():
            if isinstance(item, LogWarning):
                self.warnings.append(item)
                self._update.warnings.append(item)
            elif isinstance(item, GotoListLoaded):
                self.goto_loaded.append(item)
                self._update.goto_loaded.append(item)
            else:
                self.transfers.append(item)
                self._update.transfers.append(item)

    def _take_update(self) -> ParseUpdate:
        update, self._update = self._update, ParseUpdate()
        update.surfacings = [self._surfacing(i) for i in self._dirty]
        self._dirty = {}
        return update


# ---------------------------------------------------------------- whole files

def parse_log_bytes(data: bytes, log_file: str, *, now: datetime | None = None) -> LogParse:
    """Parse one complete log file's bytes (`log_file` is its base name)."""
    parser = DialogParser(log_file, now=now)
    parser.feed(data)
    parser.finish()
    return LogParse(parser.surfacings, list(parser.files_sent),
                    list(parser.mafiles_reread), list(parser.warnings),
                    list(parser.goto_loaded), list(parser.transfers))


def merge_log_parses(parses: Iterable[LogParse]) -> LogParse:
    """Several files' results as one: a fix seen in several files is one surfacing."""
    merged = LogParse()
    arrivals: list[Surfacing] = []
    for p in parses:
        arrivals.extend(p.surfacings)
        merged.files_sent.extend(p.files_sent)
        merged.mafiles_reread.extend(p.mafiles_reread)
        merged.warnings.extend(p.warnings)
        merged.goto_loaded.extend(p.goto_loaded)
        merged.transfers.extend(p.transfers)
    for s in sorted(arrivals, key=report_order):
        for j, m in enumerate(merged.surfacings):
            if same_fix(m, s):
                merged.surfacings[j] = merge_same_fix(m, s)
                break
        else:
            merged.surfacings.append(s)
    merged.surfacings.sort(key=lambda s: s.fix_time)
    return merged


def parse_log_files(paths, *, now: datetime | None = None) -> LogParse:
    """Parse whole log files and merge them (OSError if one cannot be read)."""
    return merge_log_parses(
        parse_log_bytes(Path(p).read_bytes(), Path(p).name, now=now) for p in paths)


# ---------------------------------------------------------------- JSON

def _iso(t: datetime | None) -> str | None:
    return None if t is None else utc_iso(t)


def _finite(x: float | None) -> float | None:
    return x if x is None or math.isfinite(x) else None


def surfacing_to_json(s: Surfacing) -> dict:
    """The JSON object `genios log parse --json` prints for one surfacing."""
    wp = s.waypoint
    return {
        "vehicle": s.vehicle,
        "fix_time": _iso(s.fix_time),
        "lat": s.lat,
        "lon": s.lon,
        "dr_lat": s.dr_lat,
        "dr_lon": s.dr_lon,
        "mission_name": s.mission_name,
        "mission_num": s.mission_num,
        "because": s.because,
        "mission_time_s": _finite(s.mission_time_s),
        "curr_time": _iso(s.curr_time),
        "last_dialog_time": _iso(s.last_dialog_time),
        "sensors": {name: {"value": _finite(x.value), "unit": x.unit, "age_s": _finite(x.age_s)}
                    for name, x in s.sensors.items()},
        "waypoint": None if wp is None else {
            "lat": wp.lat, "lon": wp.lon, "range_m": wp.range_m,
            "bearing_deg": wp.bearing_deg, "age": wp.age},
        "connection_start": _iso(s.connection_start),
        "connection_end": _iso(s.connection_end),
        "dialogs": s.dialogs,
        "log_file": s.log_file,
        "line": s.line,
        "devices": None if s.devices is None else {
            "errors": list(s.devices.errors), "warnings": list(s.devices.warnings),
            "oddities": list(s.devices.oddities)},
        "abort_history": None if s.abort_history is None else {
            "total": s.abort_history.total, "cause": s.abort_history.cause,
            "details": s.abort_history.details, "time": _iso(s.abort_history.time),
            "segment": s.abort_history.segment, "mission": s.abort_history.mission},
    }
