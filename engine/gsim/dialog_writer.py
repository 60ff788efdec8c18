"""The text a simulated glider prints over Iridium, in the SFMC dialog-log format.

Pure functions from small records to bytes. The shapes copy the real logs in
`shared/data/slocum/dialog_logs` (column widths, number formats, CRLF on the
glider's own lines, bare LF on the zmodem chatter); the sensor set and the
`Because:` wording are the simulator's own. Positions are signed DDMM with
three decimals (`-8052.200 E` is 80 deg 52.2' W), `Waypoint:` is latitude first.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from datetime import datetime, timezone

from engine.slocum.positions import format_ddmm

CRLF = "\r\n"
NO_VALUE = 69696969.0        # the firmware's "no value" sentinel
NEVER = "1e+308"             # "secs ago" of something never measured
SFMC_GLIDERS = "/var/opt/sfmc-dockserver/stations/default/gliders"   # SFMC 8's gliders' folders, as it logs them
GOTO_BEHAVIOR = "goto_list_6"   # the goto_list behavior's name in sunfish's missions (its number is the mission's)

_DAYS = ("Mon", "Tue", "Wed", "Thu", "Fri", "Sat", "Sun")
_MONTHS = ("Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep", "Oct", "Nov", "Dec")


@dataclass(frozen=True)
class Fix:
    """A position the glider prints with its age: decimal degrees, POSIX seconds."""

    lat: float
    lon: float
    t_s: float


@dataclass(frozen=True)
class SensorReading:
    """`sensor:name(unit)=value age secs ago`; `age_s` None prints as never (1e+308)."""

    name: str
    unit: str
    value: float
    age_s: float | None


@dataclass(frozen=True)
class DialogState:
    """Everything one surface dialog shows, at time `t_s`."""

    vehicle: str
    t_s: float
    mission_time_s: float
    mission_name: str
    mission_num: str
    because: str
    gps: Fix
    dr: Fix
    gps_invalid: Fix | None
    sensors: tuple[SensorReading, ...]
    waypoint: tuple[float, float] | None      # (lat, lon) of c_wpt
    waypoint_range_m: float | None
    waypoint_bearing_deg: float | None
    waypoint_age_s: float | None
    time_until_dive_s: float | None


def log_file_name(vehicle: str, connection_start_s: float) -> str:
    """SFMC 8.x: `<glider>_<YYYYMMDDTHHMMSS>_network_net_0.log`, stamp = connection start UTC."""
    stamp = datetime.fromtimestamp(math.floor(connection_start_s), tz=timezone.utc)
    return f"{vehicle}_{stamp:%Y%m%dT%H%M%S}_network_net_0.log"


def archive_name(name: str, transfer_s: float) -> str:
    """What the dockserver calls a sent file in `archive/`: `YYYYMMDDTHHMMSS_<name>`."""
    stamp = datetime.fromtimestamp(math.floor(transfer_s), tz=timezone.utc)
    return f"{stamp:%Y%m%dT%H%M%S}_{name}"


def curr_time_text(t_s: float) -> str:
    """asctime-style UTC with English names, whole seconds: `Sun Jan 26 07:22:01 2025`."""
    d = datetime.fromtimestamp(math.floor(t_s), tz=timezone.utc)
    return f"{_DAYS[d.weekday()]} {_MONTHS[d.month - 1]} {d.day:2d} {d:%H:%M:%S} {d.year}"


def _mt(state_or_mt) -> str:
    return f"{int(state_or_mt):d}"


def _shown_t(t_s: float) -> float:
    """The time a line is stamped with: Curr Time prints whole seconds, ages are relative to it."""
    return float(math.floor(t_s))


def _position_line(label: str, fix: Fix | None, now_s: float) -> str:
    if fix is None:
        lat = lon = f"{NO_VALUE:.3f}"
        age = f"{NEVER:>10}"
    else:
        lat, lon = format_ddmm(fix.lat, 3), format_ddmm(fix.lon, 3)
        age = f"{max(0.0, now_s - fix.t_s):10g}"     # %g, 6 digits, as the firmware
    return f"{label:<13} {lat:>9} N {lon:>9} E measured {age} secs ago"


def _number(value: float) -> str:
    return f"{value:.15g}"


def sensor_line(s: SensorReading) -> str:
    age = NEVER if s.age_s is None else f"{s.age_s:g}"
    return f"   sensor:{s.name}({s.unit})={_number(s.value)}".ljust(44) + f"{age:>13} secs ago"


def ddmm_value(deg: float) -> float:
    """A position as the DDMM number a `(lat)`/`(lon)` sensor holds (4 decimals of minutes)."""
    return float(format_ddmm(deg, 4))


def _status_block(s: DialogState) -> list[str]:
    now = _shown_t(s.t_s)
    lines = [
        f"Vehicle Name: {s.vehicle}",
        f"Curr Time: {curr_time_text(s.t_s)} MT:{int(s.mission_time_s):8d}",
        _position_line("DR  Location:", s.dr, now),
        _position_line("GPS TooFar:", None, now),
        _position_line("GPS Invalid :", s.gps_invalid, now),
        _position_line("GPS Location:", s.gps, now),
    ]
    lines += [sensor_line(r) for r in sorted(s.sensors, key=lambda r: r.name)]
    return lines


def connect_text(s: DialogState) -> bytes:
    """Carrier detect and the short status block the glider prints on connecting."""
    mt = _mt(s.mission_time_s)
    lines = [f"Connection Event: Carrier Detect found.{mt}    Iridium console active and ready..."]
    lines += _status_block(s)
    lines += [f"{mt}    No login script found for processing.", "", "", "", ""]
    return (CRLF.join(lines) + CRLF).encode("ascii")


def dialog_text(s: DialogState) -> bytes:
    """One repeat of the surface dialog (the glider prints it every printout cycle)."""
    lines = [
        f"Glider {s.vehicle} at surface.",
        f"Because:{s.because}",
        f"MissionName:{s.mission_name} MissionNum:{s.mission_num}",
    ]
    lines += _status_block(s)
    lines += [
        "devices:(t/m/s) errs:   0/   0/   0 warn:   0/   0/   0 odd:   0/   0/   0",
        "ABORT HISTORY: total since reset: 0",
        "",
        "   Hit Control-R to RESUME the mission, i.e. dive!",
        "   Hit Control-C to END    the mission, i.e. GliderDos",
        "   Hit Control-E to extend surface time by 5 minutes.",
        "   Hit Control-W to get device warning reports.",
        "   Hit Control-F to re-read yo, goto_l, surface, sample, drift_ mafiles.",
        "   Hit H <n> <0:1> to Hangup and call back in <n> minutes at 0-primary 1-alternate number.",
        "   Hit S [-f={rf}|{irid] [-num=<n>] [-t=<s>] [filespec ...] to send log files",
        "   Hit ! <GliderDos cmd>  to execute <GliderDos cmd>",
        "   Hit Control-T to consci to science computer when comms ready:",
        "                                               ... communications ready for consci.",
        "",
        "Water Velocity Calculations COMPLETE",
    ]
    if s.waypoint is not None:
        lat, lon = s.waypoint
        rng = "" if s.waypoint_range_m is None else f"{s.waypoint_range_m:.0f}"
        brg = "" if s.waypoint_bearing_deg is None else f"{s.waypoint_bearing_deg:.0f}"
        age_min = int(max(0.0, s.waypoint_age_s or 0.0) // 60)
        lines.append(
            f"Waypoint: ({format_ddmm(lat, 4)},{format_ddmm(lon, 4)}) Range: {rng}m, "
            f"Bearing: {brg}deg, Age: {age_min // 60}:{age_min % 60:02d}h:m"
        )
    if s.time_until_dive_s is not None:
        lines.append(f"Time until diving is: {max(0, int(s.time_until_dive_s))} secs")
    lines += ["", "--------------------------------", "", "", "", ""]
    return (CRLF.join(lines) + CRLF).encode("ascii")


def transfer_text(vehicle: str, mission_time_s: float, files: list[tuple[str, int, str]]) -> bytes:
    """The dockserver sending `files` [(name, size, archived as)] to the glider, as SFMC logs it.

    The glider's zModem receipt of each file, then SFMC's own block: every file `sending
    >F< Sent` first, then each archived (under `archive/`) and deleted from `to-glider/`.
    """
    mt = _mt(mission_time_s)
    out = f"{mt}    Receiving {len(files)} file(s) from the dockserver{CRLF}START{CRLF}**B00000000000000{CRLF}"
    for name, size, _ in files:
        out += f"Starting zModem transfer of {name} to/from {vehicle} size is {size}\n"
        for done in list(range(1024, size, 1024)) + [size]:
            out += f"Total Bytes sent/received: {done}\n"
        out += f"zModem transfer DONE for file {name}\n"
    folder = f"{SFMC_GLIDERS}/{vehicle}"
    block = ['', '<dockserver command="!dockzr *.*">']
    block += [f"sending >{name}< Sent" for name, _, _ in files]
    for name, _, archived_as in files:
        block += [f"archiving >{folder}/to-glider/{name}< as >{folder}/archive/{archived_as}< Successful",
                  f"deleting >{folder}/to-glider/{name}< Successful"]
    block.append("</dockserver>")
    return (out + CRLF.join(block) + CRLF).encode("ascii", "replace")


@dataclass(frozen=True)
class GotoEcho:
    """What a goto_list behavior prints reading its file at a Control-F, and the list it builds."""

    file_name: str
    b_args: tuple[tuple[str, str, float], ...]     # (name, unit, value): those the file sets, in its order
    waypoints: tuple[tuple[float, float], ...]     # (lat, lon), decimal degrees, as read from the file
    lmc_m: tuple[tuple[float, float], ...]         # the same in the glider's local mission coordinates (m)
    picked: int                                    # the waypoint it heads for first
    picked_how: str                                # why, as printed: `CLOSEST`, `NEXT`, `User specified`
    behavior: str = GOTO_BEHAVIOR


def picked_how(initial_wpt: int) -> str:
    """The firmware's word for how `initial_wpt` picks (-1: gsim's glider model takes the one after the
    last achieved, the first when none; sunfish's firmware said CLOSEST in 18 of its 25 -1 echoes)."""
    return {-2: "CLOSEST", -1: "NEXT"}.get(initial_wpt, "User specified")


def goto_echo_lines(mission_time_s: float, echo: GotoEcho) -> list[str]:
    """The echo, as sunfish's firmware prints it: b_args, the file's rows (longitude first, DDMM to
    4 decimals), the pick, then print_waypoint_list()'s table (latitude first, 3 decimals, LMC metres)."""
    mt, b = _mt(mission_time_s), echo.behavior
    legs = next((value for name, _, value in echo.b_args if name == "num_legs_to_run"), -1)
    lines = [f"{mt}    behavior {b}: Reading b_args from {echo.file_name}"]
    lines += [f"{mt}    behavior {b}: {name}({unit})={float(value):f}" for name, unit, value in echo.b_args]
    lines.append(f"{mt}    behavior {b}: Reading waypoints from file:")
    lines += [f"{mt}    behavior {b}: {i:4d} lon: {format_ddmm(lon, 4)}   lat: {format_ddmm(lat, 4)}"
              for i, (lat, lon) in enumerate(echo.waypoints)]
    lines += [f"{mt}    behavior {b}: STATE UnInited -> Waiting for Activation",
              f"{mt}    behavior {b}: STATE Waiting for Activation -> Active",
              f"{mt}    behavior {b}: SUBSTATE 1 ->2 : Building waypoint list",
              f"{mt}    behavior {b}: pick_initial_wpt(): {echo.picked_how}"
              f"{' waypoint selected' if echo.picked_how != 'User specified' else ''} wpt#{echo.picked}",
              "print_waypoint_list():",
              f"   num_wpts_listed = {len(echo.waypoints)}",
              f"   num_wpts_to_run = {int(legs)}",
              f"   initial_wpt = #{echo.picked}",
              "   # lat lon lmc_x lmc_y"]
    lines += [f"   #{i}{format_ddmm(lat, 3):>11}{format_ddmm(lon, 3):>11}{round(x):>21d}{round(y):>21d}"
              for i, ((lat, lon), (x, y)) in enumerate(zip(echo.waypoints, echo.lmc_m))]
    lines.append(f"{mt}    behavior {b}: SUBSTATE 2 ->3 : Steering")
    return lines


def goto_refused_lines(mission_time_s: float, file_name: str, why: str, behavior: str = GOTO_BEHAVIOR) -> list[str]:
    """A goto file the glider could not read: it says so and flies on with the list it had."""
    mt = _mt(mission_time_s)
    return [f"{mt}    behavior {behavior}: Reading b_args from {file_name}",
            f"{mt}    ERROR behavior {behavior}: {why}; file rejected, keeping the previous waypoint list"]


def reread_text(mission_time_s: float, lines: list[str]) -> bytes:
    """Control-F: the glider re-reads its .ma files; `lines` are what it prints doing so (whole lines)."""
    mt = _mt(mission_time_s)
    out = [f"\x06{mt}    behavior surface_2: User typed Control-F, MAFILES will be re-read"] + list(lines)
    return (CRLF.join(out) + CRLF).encode("ascii", "replace")


def note_line(mission_time_s: float, text: str) -> str:
    """One line of the glider's own chatter, stamped with the mission time."""
    return f"{_mt(mission_time_s)}    {text}"


def resume_text(mission_time_s: float) -> bytes:
    """Control-R: resume the mission (dive), then the call ends."""
    mt = _mt(mission_time_s)
    lines = [
        f"\x12{mt}    behavior surface_2: User typed Control-R, resuming",
        "", "", "   I heard a Control-R", "   RESUMING MISSION", "",
        f"{mt}    behavior surface_2: SUBSTATE 7 ->10 : Waiting for final gps fix",
        "surface_2: Waiting for final GPS fix.",
        f"{mt}    disabling Iridium console...",
        "Connection Event: Carrier Detect lost.",
    ]
    return (CRLF.join(lines) + CRLF).encode("ascii")


def hangup_text(mission_time_s: float, call_back_min: float) -> bytes:
    """No mission to resume (the waypoint list is done): hang up, drift, call back later."""
    mt = _mt(mission_time_s)
    lines = [
        f"{mt}    goto_list: waypoint list completed, holding at the surface",
        f"{mt}    Hangup and call back in {call_back_min:.0f} minutes",
        f"{mt}    disabling Iridium console...",
        "Connection Event: Carrier Detect lost.",
    ]
    return (CRLF.join(lines) + CRLF).encode("ascii")
