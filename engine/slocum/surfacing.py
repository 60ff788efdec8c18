"""What a glider tells the shore at a surfacing, as the dialog-log parser hands it on.

These are plain frozen records; `engine.slocum.dialog` fills them from SFMC
dialog logs and `engine.gsim` writes logs that parse back into them. What the
glider loaded (`GotoListLoaded`) and what SFMC sent it (`Transfer`) are read by
`engine.slocum.dialog_loads`; `FixRef` ties them to the surfacing they happened at.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from datetime import datetime
from types import MappingProxyType
from typing import Mapping

from engine.slocum.goto import BArg


# What makes two reports the same surfacing (one GPS fix), for the parser, the log
# watcher and the journal alike: the same vehicle printing the same position, with fix
# times (Curr Time, one-second resolution, minus an age that drifts by tenths of a
# second between dialog repeats) within a few seconds. Positions are compared the
# short way round the antimeridian. Two different fixes are never this close: the
# glider takes a new fix at each surfacing, minutes apart at the least.
FIX_POSITION_TOLERANCE_DEG = 1e-6
FIX_TIME_TOLERANCE_S = 5.0


def same_fix_at(t1_s: float, lat1: float, lon1: float, t2_s: float, lat2: float, lon2: float) -> bool:
    """Are (time, position) 1 and 2 one GPS fix? Times in POSIX seconds, positions in degrees."""
    if not abs(lat1 - lat2) <= FIX_POSITION_TOLERANCE_DEG:
        return False
    dlon = math.fmod(abs(lon1 - lon2), 360.0)
    if not min(dlon, 360.0 - dlon) <= FIX_POSITION_TOLERANCE_DEG:
        return False
    return abs(t1_s - t2_s) <= FIX_TIME_TOLERANCE_S


@dataclass(frozen=True)
class Sensor:
    """One `sensor:name(unit)=value age secs ago` line. None means never/no value (sentinels)."""

    name: str
    value: float | None
    unit: str
    age_s: float | None


@dataclass(frozen=True)
class WaypointReport:
    """The `Waypoint: (lat,lon) Range: Nm, Bearing: Ndeg, Age: ...` line (lat first)."""

    lat: float
    lon: float
    range_m: float | None
    bearing_deg: float | None
    age: str | None = None


@dataclass(frozen=True)
class DeviceCounts:
    """`devices:(t/m/s) errs: 0/0/0 warn: 34/6/1 odd: 277/72/4`: the glider's device trouble counts.

    Each is (total since reset, this mission, this segment). Errors take a device out of
    service (and abort the mission); enough warnings become an error; oddities never do.
    """

    errors: tuple[int, int, int]
    warnings: tuple[int, int, int]
    oddities: tuple[int, int, int]


@dataclass(frozen=True)
class AbortHistory:
    """The `ABORT HISTORY:` lines: how many aborts since the last reset, and the last one.

    Only `exit reset` zeroes the count, so a count higher than at the previous surfacing
    is an abort during the dive between them. Fields the glider did not print are None.
    """

    total: int | None = None          # `total since reset: N`
    cause: str | None = None          # `last abort cause: MS_ABORT_OVERDEPTH`
    details: str | None = None        # `last abort details: ...` (firmware 7.5+)
    time: datetime | None = None      # `last abort time: 2011-07-02T11:27:05` (UTC)
    segment: str | None = None        # `last abort segment: unit209-2011-182-4-0 (0078.0000)`
    mission: str | None = None        # `last abort mission: IMOSGO20.MI`


class SensorReadings:
    """What a surfacing's sensors say, read the one way whether parsed (Surfacing) or journaled (SurfacingRow)."""

    def sensor_value(self, name: str) -> float | None:
        raise NotImplementedError

    @property
    def depth_averaged_current(self) -> tuple[float, float] | None:
        """The glider's own (east, north) current estimate over its last dive, m/s."""
        vx, vy = self.sensor_value("m_water_vx"), self.sensor_value("m_water_vy")
        return None if vx is None or vy is None else (vx, vy)


@dataclass(frozen=True)
class Surfacing(SensorReadings):
    """One surfacing = one GPS fix, however many dialog repeats or log files carried it."""

    vehicle: str
    fix_time: datetime          # UTC, aware: Curr Time minus the GPS Location age
    lat: float                  # GPS fix, decimal degrees
    lon: float
    log_file: str               # the log file it was first seen in (base name)
    dr_lat: float | None = None
    dr_lon: float | None = None
    curr_time: datetime | None = None        # Curr Time of the first dialog
    last_dialog_time: datetime | None = None  # Curr Time of the latest dialog: the glider was still at the surface
    mission_time_s: float | None = None      # MT of the first dialog
    mission_name: str | None = None
    mission_num: str | None = None
    because: str | None = None
    sensors: Mapping[str, Sensor] = field(default_factory=lambda: MappingProxyType({}))
    waypoint: WaypointReport | None = None
    connection_start: datetime | None = None  # carrier detect found (or the file-name stamp)
    connection_end: datetime | None = None    # carrier detect lost, if seen
    dialogs: int = 1                          # how many repeated dialogs were merged
    line: int = 0                             # 1-based line of the first dialog
    devices: DeviceCounts | None = None       # the latest `devices:` line after its dialogs
    abort_history: AbortHistory | None = None  # the latest `ABORT HISTORY:` block after its dialogs

    def sensor_value(self, name: str) -> float | None:
        s = self.sensors.get(name)
        return None if s is None else s.value


@dataclass(frozen=True)
class FixRef:
    """Which surfacing a record belongs to: its vehicle and GPS fix, as the parser first saw it.

    Find the surfacing with `same_fix_at` (or `Journal.find_surfacing`): a fix seen in
    several files is one surfacing, whose identity is its first report.
    """

    vehicle: str
    fix_time: datetime
    lat: float
    lon: float

    @classmethod
    def of(cls, s: "Surfacing") -> "FixRef":
        return cls(s.vehicle, s.fix_time, s.lat, s.lon)


@dataclass(frozen=True)
class GotoListLoaded:
    """The glider's echo of a goto_list behavior reading its file: what it flies from then on.

    `waypoints` are (lat, lon) decimal degrees in the order of the file. `complete` is True
    only when the b_arg block and every one of `num_waypoints` waypoints were read intact
    (from the file echo, or failing that from `print_waypoint_list()`); otherwise the
    record holds what was read, `problems` says what is missing and the parser has warned.
    `initial_wpt` is the index the glider picked (None when it printed no pick: a mission
    that ended before steering, or a log cut short); `initial_wpt_how` is its reason as
    printed (`CLOSEST`, `NEXT`, `User specified`). `fix` is the surfacing whose dialog came
    before the echo in this log: the glider flies this list on the dive after that fix.
    """

    log_file: str
    line: int                              # the `Reading b_args from` line (or the first echo line seen)
    behavior: str | None                   # `goto_list_6`
    file_name: str | None                  # `goto_l20.ma`; None when only print_waypoint_list() was seen
    b_args: Mapping[str, BArg]             # name -> BArg(name, unit as printed, value), in echo order
    waypoints: tuple[tuple[float, float], ...]
    complete: bool
    mission_time_s: float | None = None    # the glider's mission time on the first echo line
    waypoints_from: str | None = None      # "file" (the echo of its rows) or "print_waypoint_list"
    initial_wpt: int | None = None
    initial_wpt_how: str | None = None
    fix: FixRef | None = None
    problems: tuple[str, ...] = ()

    def arg(self, name: str, default=None):
        """The value of b_arg `name` as the glider read it, or `default` (not in the file: its default)."""
        b_arg = self.b_args.get(name)
        return default if b_arg is None else b_arg.value


@dataclass(frozen=True)
class Transfer:
    """One file SFMC sent the glider, as its `<dockserver command="...dockzr ...">` block reports it.

    `sent` is SFMC's `sending >F< Sent`; `archived_as` the name it kept the file under in
    `archive/` and `archived_at` that name's stamp (UTC). The zModem lines of the same
    file just before the block give `zmodem_bytes` and `zmodem_done` (also reported as a
    `FileSent`). A zModem transfer with no SFMC block (the connection dropped first) is
    only a `FileSent`.
    """

    name: str
    log_file: str                          # the connection it happened in
    line: int                              # the `sending >F<` line (or the archive line when that was lost)
    status: str | None                     # SFMC's word after `sending >F<` ("Sent"); None if not read
    command: str | None = None             # `!dockzr *.*`
    archived_as: str | None = None         # `20220101T145129_goto_l20.ma`
    archived_at: datetime | None = None
    deleted: bool = False                  # SFMC removed it from to-glider
    zmodem_bytes: int | None = None
    zmodem_done: bool = False
    connection_start: datetime | None = None  # the log file name's stamp
    fix: FixRef | None = None              # the surfacing whose dialog came before it in this log

    @property
    def sent(self) -> bool:
        return self.status == "Sent"


@dataclass(frozen=True)
class FileSent:
    """A log line confirming a zModem transfer finished (`zModem transfer DONE for file X`).

    Either way: files going to the glider and data coming from it print the same line.
    SFMC's own account of what it sent the glider is a `Transfer`.
    """

    name: str
    log_file: str
    line: int


@dataclass(frozen=True)
class MafilesReread:
    """The glider confirmed it re-read its .ma files (`MAFILES will be re-read`)."""

    log_file: str
    line: int


@dataclass(frozen=True)
class LogWarning:
    """A line skipped or a value rejected; `str()` is the one line a pilot reads."""

    log_file: str
    line: int
    message: str

    def __str__(self) -> str:
        return f"{self.log_file}:{self.line}: {self.message}"
