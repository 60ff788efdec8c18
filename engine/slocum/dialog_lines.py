"""One line of an SFMC dialog log at a time: what kind it is and what it says.

Pure functions of one decoded line. Each `parse_*` returns the values it read or
raises `GarbledLine` with the message a pilot sees; the state machine that ties
lines into dialogs and surfacings is `engine.slocum.dialog`.

Every pattern insists on the text that ends its line (`secs ago`, `m`, `deg`, a
four-digit year) so that a line cut short by a dropped Iridium link is refused
instead of read as a shorter number.
"""
from __future__ import annotations

import math
import re
from datetime import datetime, timedelta, timezone

from engine.slocum.positions import PositionError, ddmm_to_deg

NO_VALUE = 69696969.0          # Slocum's "no value" sentinel
NEVER_AGE_S = 1e300            # `1e+308 secs ago` means never measured

_SECS = frozenset(("secs", "sec"))
_isfinite = math.isfinite
_MONTHS = {name: i for i, name in enumerate(
    ("jan", "feb", "mar", "apr", "may", "jun", "jul", "aug", "sep", "oct", "nov", "dec"), start=1)}


class GarbledLine(ValueError):
    """A recognised line whose values cannot be true; the message names what is wrong."""


# The dialog lines, recognised by how they start (after leading blanks). The group
# name is the kind of line; `engine.slocum.dialog` dispatches on it. KIND_PREFIXES
# (the first three characters) lets chatter skip the regex.
KIND_PREFIXES = frozenset(("sen", "Veh", "Cur", "DR ", "DRL", "DR\t", "GPS", "Gli", "Bec",
                           "Mis", "Way"))
LINE_KIND = re.compile(
    r"(?P<sensor>sensor:)"
    r"|(?P<vehicle>Vehicle\s*Name\s*:)"
    r"|(?P<curr_time>Curr\s*Time\s*:)"
    r"|(?P<dr>DR\s*Location\s*:)"
    r"|(?P<gps>GPS\s*Location\s*:)"
    r"|(?P<gps_rejected>GPS\s*(?:TooFar|Invalid)\s*:)"
    r"|(?P<at_surface>Glider\s+\S+\s+at\s+surface)"
    r"|(?P<because>Because\s*:)"
    r"|(?P<mission>MissionName\s*:)"
    r"|(?P<waypoint>Waypoint\s*:)"
)

# Lines that matter wherever they appear in a line (wording varies between
# dockserver versions, so these are loose and case-insensitive). Callers test
# the lowercased line for the keyword first: most lines are chatter.
CARRIER_LOST = re.compile(r"carrier\s*detect\s*lost", re.IGNORECASE)
_FILE_SENT = re.compile(
    r"transfer\w*\s+(?:is\s+)?(?:done|completed?|succeeded|successful)\b[\s:,-]*"
    r"(?:(?:for|of)\s+)?(?:the\s+)?(?:file\s*:?\s*)?['\"]?(?P<name>[^\s'\",;:]+)",
    re.IGNORECASE,
)
# `MAFILES will be re-read` and kin (perhaps after `User typed Control-F,`). The
# surface menu's `Hit Control-F to re-read yo, goto_l, ... mafiles.` says it the
# other way round, and is an offer, not a confirmation.
_MAFILES_REREAD = re.compile(r"\bma\s*files?\b.*\bre-?read", re.IGNORECASE)
_MENU = re.compile(r"\W*hit\b", re.IGNORECASE)

_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?|[-+]?(?:nan|inf(?:inity)?)"
_LOCATION = re.compile(
    r"[A-Za-z ]+:\s*(?P<lat>\S+)\s+[NSns]\s+(?P<lon>\S+)\s+[EWew]\s+measured\s+"
    r"(?P<age>\S+)\s+secs?\s+ago\s*$"
)
_CURR_TIME = re.compile(
    r"Curr\s*Time\s*:\s*(?:[A-Za-z]{3}\s+)?(?P<month>[A-Za-z]{3})\s+(?P<day>\d{1,2})\s+"
    r"(?P<h>\d{1,2}):(?P<m>\d{1,2}):(?P<s>\d{1,2})\s+(?P<year>\d{4})\b"
    r"(?:\s+MT\s*:\s*(?P<mt>" + _NUMBER + r")\s*$)?",
    re.ASCII,  # \d would take other scripts' digits; the glider prints ASCII
)
_VEHICLE = re.compile(r"Vehicle\s*Name\s*:\s*(?P<name>[\w.-]+)\s*$")
_AT_SURFACE = re.compile(r"Glider\s+(?P<name>[\w.-]+)\s+at\s+surface")
_MISSION = re.compile(
    r"MissionName\s*:\s*(?P<name>\S*)(?:\s+MissionNum\s*:\s*(?P<num>.*?))?\s*$")
_WAYPOINT = re.compile(
    r"Waypoint\s*:\s*\(\s*(?P<lat>[^,()\s]+)\s*,\s*(?P<lon>[^,()\s]+)\s*\)"
    r"(?:\s*Range\s*:\s*(?P<range>" + _NUMBER + r")\s*(?P<range_unit>km|m)\b)?"
    r"(?:\s*,?\s*Bearing\s*:\s*(?P<bearing>" + _NUMBER + r")\s*deg\b)?"
    r"(?:\s*,?\s*Age\s*:\s*(?P<age>\S+))?",
    re.ASCII,
)


# After the sensor block: the device trouble counts (total/mission/segment each) and the
# abort history. The counts are whole numbers; all three of each kind must be there.
_COUNTS = r"(\d+)\s*/\s*(\d+)\s*/\s*(\d+)"
_DEVICES = re.compile(
    r"devices\s*:\s*\(\s*t\s*/\s*m\s*/\s*s\s*\)\s*errs\s*:\s*" + _COUNTS + r"\s+warn\s*:\s*" + _COUNTS
    + r"\s+odd\s*:\s*" + _COUNTS + r"\s*$",
    re.ASCII | re.IGNORECASE,
)
_ABORT_TOTAL = re.compile(r"ABORT\s*HISTORY\s*:\s*total\s+since\s+reset\s*:\s*(?P<n>\d+)\s*$",
                          re.ASCII | re.IGNORECASE)
_ABORT_FIELD = re.compile(r"ABORT\s*HISTORY\s*:\s*last\s+abort\s+(?P<field>cause|details|time|segment|mission)"
                          r"\s*:\s*(?P<value>.*?)\s*$", re.IGNORECASE)
# `last abort time:` as firmware 7.5+ prints it (2011-07-02T11:27:05) and as older
# dockserver manuals show it (20050322T14:27:37); UTC.
_ABORT_TIME = re.compile(r"(\d{4})-?(\d\d)-?(\d\d)T(\d\d):(\d\d):(\d\d)$", re.ASCII)


def _c_float(text: str) -> float:
    """float() as the glider's C printf wrote it: Python's float() also takes other
    scripts' digits and '_' between digits, so a digit garbled to '_' would be read
    silently as a shorter number."""
    if "_" in text or not text.isascii():
        raise ValueError(text)
    return float(text)


def number(text: str, what: str) -> float:
    """A finite float, or GarbledLine naming `what`."""
    try:
        value = _c_float(text)
    except ValueError:
        raise GarbledLine(f"{what} {text!r} is not a number") from None
    if not math.isfinite(value):
        raise GarbledLine(f"{what} {text!r} is not a finite number")
    return value


def age_s(text: str, what: str) -> float | None:
    """`N secs ago` -> N seconds; None for never (`1e+308`); GarbledLine if negative or NaN."""
    try:
        value = _c_float(text)
    except ValueError:
        raise GarbledLine(f"{what} age {text!r} is not a number") from None
    if math.isnan(value) or value < 0:
        raise GarbledLine(f"{what} age {text!r} secs is not a possible age")
    return None if value >= NEVER_AGE_S else value


def is_no_value(value: float) -> bool:
    return abs(value - NO_VALUE) < 1.0


def position(text: str, *, limit: float, what: str) -> float | None:
    """Signed DDMM text -> decimal degrees; None for the no-value sentinel."""
    value = number(text, what)
    if is_no_value(value):
        return None
    try:
        return ddmm_to_deg(value, limit=limit)
    except PositionError as exc:
        raise GarbledLine(f"{what}: {exc}") from None


def parse_sensor(text: str) -> tuple[str, float | None, str, float | None]:
    """`sensor:name(unit)=value age secs ago` (stripped) -> (name, value, unit, age_s).

    Units `lat`/`lon` are DDMM: the value comes back in decimal degrees. Plain
    string splitting, no regex: sensor lines are most of a log.
    """
    head, eq, rest = text.partition("=")
    name, paren, unit = head[7:].partition("(")
    parts = rest.split()
    if not (eq and paren and unit[-1:] == ")" and len(parts) == 4 and parts[3] == "ago"
            and parts[2] in _SECS):
        raise GarbledLine("unreadable sensor line")
    name = name.strip()
    if not name.isidentifier():
        raise GarbledLine(f"sensor name {name!r} is garbled")
    unit = unit[:-1].strip()
    try:
        value: float | None = _c_float(parts[0])
        age: float | None = _c_float(parts[1])
    except ValueError:
        raise GarbledLine(f"sensor {name}: {parts[0]!r} {parts[1]!r} are not a value "
                          "and an age") from None
    if not _isfinite(value):
        raise GarbledLine(f"sensor {name} value {parts[0]!r} is not a finite number")
    if not age >= 0:                            # negative or NaN
        raise GarbledLine(f"sensor {name} age {parts[1]!r} secs is not a possible age")
    if age >= NEVER_AGE_S:
        age = None
    if is_no_value(value):
        value = None
    elif unit == "lat" or unit == "lon":
        value = position(parts[0], limit=90.0 if unit == "lat" else 180.0, what=f"sensor {name}")
    return name, value, unit, age


def parse_location(line: str, what: str) -> tuple[float | None, float | None, float | None]:
    """`GPS Location:  6127.509 N   228.117 E measured 40.692 secs ago` -> (lat, lon, age_s).

    The letters never change on Slocum: the sign of the number is the hemisphere.
    """
    m = _LOCATION.match(line)
    if m is None:
        raise GarbledLine(f"unreadable {what} line")
    lat = position(m["lat"], limit=90.0, what=f"{what} latitude")
    lon = position(m["lon"], limit=180.0, what=f"{what} longitude")
    return lat, lon, age_s(m["age"], what)


def parse_curr_time(line: str, now: datetime | None = None) -> tuple[datetime, float | None]:
    """`Curr Time: Sun Jan 26 07:22:01 2025 MT:  263979` -> (UTC time, mission time s)."""
    m = _CURR_TIME.match(line)
    if m is None:
        raise GarbledLine("unreadable Curr Time line")
    month = _MONTHS.get(m["month"].lower())
    if month is None:
        raise GarbledLine(f"Curr Time month {m['month']!r} is not a month")
    try:
        when = datetime(int(m["year"]), month, int(m["day"]), int(m["h"]), int(m["m"]),
                        int(m["s"]), tzinfo=timezone.utc)
    except ValueError as exc:
        raise GarbledLine(f"Curr Time is not a date ({exc})") from None
    if now is not None and when > now + timedelta(days=1):
        raise GarbledLine(f"Curr Time {when:%Y-%m-%d %H:%M:%S} is in the future")
    mt = None
    if m["mt"] is not None:
        mt = float(m["mt"])
        if not math.isfinite(mt):
            mt = None
    return when, mt


def parse_vehicle(line: str) -> str:
    m = _VEHICLE.match(line)
    if m is None:
        raise GarbledLine("unreadable Vehicle Name line")
    return m["name"]


def parse_at_surface(line: str) -> str | None:
    m = _AT_SURFACE.match(line)
    return None if m is None else m["name"]


def parse_because(line: str) -> str | None:
    text = line.split(":", 1)[1].strip()
    return text or None


def parse_mission(line: str) -> tuple[str | None, str | None]:
    """`MissionName:ew33.mi MissionNum:unit_1033-2025-022-0-33 (0103.0033)` -> (name, num)."""
    m = _MISSION.match(line)
    if m is None:
        raise GarbledLine("unreadable MissionName line")
    return m["name"] or None, (m["num"] or None)


def parse_waypoint(line: str):
    """`Waypoint: (6115.0000,245.0000) Range: 27673m, Bearing: 149deg, Age: 14:49h:m`.

    Latitude FIRST here (goto files put longitude first). Returns
    (lat, lon, range_m, bearing_deg, age) or None when the glider has no waypoint.
    """
    m = _WAYPOINT.match(line)
    if m is None:
        raise GarbledLine("unreadable Waypoint line")
    lat = position(m["lat"], limit=90.0, what="Waypoint latitude")
    lon = position(m["lon"], limit=180.0, what="Waypoint longitude")
    if lat is None or lon is None:
        return None
    range_m = bearing = None
    if m["range"] is not None:
        range_m = number(m["range"], "Waypoint range")
        if range_m < 0:
            raise GarbledLine(f"Waypoint range {m['range']!r} is negative")
        if m["range_unit"] == "km":
            range_m *= 1000.0
    if m["bearing"] is not None:
        bearing = number(m["bearing"], "Waypoint bearing")
        if not -360.0 <= bearing <= 360.0:
            raise GarbledLine(f"Waypoint bearing {m['bearing']!r} is not an angle")
    return lat, lon, range_m, bearing, m["age"]


def parse_file_sent(line: str) -> str | None:
    """The file name of a finished zmodem transfer (`zModem transfer DONE for file X`)."""
    m = _FILE_SENT.search(line)
    if m is None:
        return None
    name = m["name"].rstrip(".")
    return name if any(c.isalnum() for c in name) else None


def is_mafiles_reread(line: str) -> bool:
    """`MAFILES will be re-read` (loosely), but not the Control-F menu offer."""
    return _MAFILES_REREAD.search(line) is not None and _MENU.match(line) is None


def parse_devices(line: str) -> tuple[tuple[int, int, int], tuple[int, int, int], tuple[int, int, int]]:
    """`devices:(t/m/s) errs: 0/ 0/ 0 warn: 34/ 6/ 1 odd: 277/ 72/ 4` -> (errors, warnings, oddities)."""
    m = _DEVICES.match(line)
    if m is None:
        raise GarbledLine("unreadable devices: line")
    n = [int(x) for x in m.groups()]
    return (n[0], n[1], n[2]), (n[3], n[4], n[5]), (n[6], n[7], n[8])


def parse_abort_history(line: str) -> tuple[str, object]:
    """One `ABORT HISTORY:` line -> (field, value).

    Fields: `total` (int), `cause`, `details`, `segment`, `mission` (text, None when
    blank) and `time` (UTC datetime).
    """
    m = _ABORT_TOTAL.match(line)
    if m is not None:
        return "total", int(m["n"])
    m = _ABORT_FIELD.match(line)
    if m is None:
        raise GarbledLine("unreadable ABORT HISTORY line")
    field, value = m["field"].lower(), m["value"]
    if field != "time":
        return field, value or None
    t = _ABORT_TIME.match(value)
    if t is None:
        raise GarbledLine(f"ABORT HISTORY last abort time {value!r} is not a time")
    try:
        return field, datetime(*(int(x) for x in t.groups()), tzinfo=timezone.utc)
    except ValueError as exc:
        raise GarbledLine(f"ABORT HISTORY last abort time {value!r} is not a time ({exc})") from None
