"""The dialog-log parser on synthetic logs: hemispheres, line ends, garbling, events.

The logs are built line by line here in the real SFMC shapes, so each expected
line number is the index of a line this file wrote.
"""
from __future__ import annotations

import json
from datetime import datetime, timedelta, timezone

import pytest
from hypothesis import given, settings, strategies as st

from engine.slocum.dialog import (
    DialogParser, LogParse, connection_start_from_name, parse_log_bytes, parse_log_files,
    same_fix, surfacing_to_json,
)
from engine.slocum.surfacing import Surfacing

UTC = timezone.utc
NAME = "usf-sam_20230313T140530_network_net_0.log"
CURR = "Mon Mar 13 14:05:09 2023"
T0 = datetime(2023, 3, 13, 14, 5, 9, tzinfo=UTC)
SENSORS = (
    "   sensor:c_wpt_lat(lat)=3110                       1200.5 secs ago",
    "   sensor:c_wpt_lon(lon)=-8000                      1200.5 secs ago",
    "   sensor:m_battery(volts)=14.9                      12.25 secs ago",
    "   sensor:m_water_vx(m/s)=0.12                       44.702 secs ago",
    "   sensor:m_water_vy(m/s)=-0.05                      44.706 secs ago",
    "   sensor:m_why_started(enum)=6                      1e+308 secs ago",
)
MENU_F = "   Hit Control-F to re-read yo, goto_l, surface, sample, drift_ mafiles."


def dialog(*, vehicle="usf-sam", curr=CURR, mt=5000, lat="3118.000", lon="-8008.000",
           age="30.500", header=True, mission_num="usf-sam-2023-072-0-5 (0072.0005)",
           sensors=SENSORS, waypoint="Waypoint: (3110.0000,-8000.0000) Range: 24780m, "
           "Bearing: 146deg, Age: 0:12h:m") -> list[str]:
    lines = []
    if header:
        lines += [f"Glider {vehicle} at surface.",
                  "Because:hover timeout [behavior surface_2 start_when = 12.0]",
                  f"MissionName:grays.mi MissionNum:{mission_num}"]
    lines += [
        f"Vehicle Name: {vehicle}",
        f"Curr Time: {curr} MT:{mt:8d}",
        f"DR  Location:  {lat} N {lon} E measured     29.900 secs ago",
        "GPS TooFar:   69696969.000 N 69696969.000 E measured     1e+308 secs ago",
        f"GPS Invalid :  {lat} N {lon} E measured    101.100 secs ago",
        f"GPS Location:  {lat} N {lon} E measured     {age} secs ago",
        *sensors,
        "devices:(t/m/s) errs:   0/   0/   0 warn:   0/   0/   0 odd:   0/   0/   0",
        "ABORT HISTORY: total since reset: 0",
        "",
        "   Hit Control-R to RESUME the mission, i.e. dive!",
        MENU_F,
        "Water Velocity Calculations COMPLETE",
    ]
    if waypoint:
        lines.append(waypoint)
    return lines + ["Time until diving is: 235 secs", ""]


def log_lines(*dialogs: list[str]) -> list[str]:
    out = ["Connection Event: Carrier Detect found.5000    Iridium console active and ready..."]
    for d in dialogs:
        out += d
    return out


def encode(lines: list[str], eol: str = "\r\n") -> bytes:
    return (eol.join(lines) + eol).encode()


def parse(lines: list[str], eol: str = "\r\n", **kw) -> LogParse:
    return parse_log_bytes(encode(lines, eol), NAME, **kw)


def line_of(lines: list[str], text: str, start: int = 0) -> int:
    """1-based number of the first line at or after `start` (0-based) containing `text`."""
    return next(i for i in range(start, len(lines)) if text in lines[i]) + 1


def only(got: LogParse) -> Surfacing:
    assert len(got.surfacings) == 1, got.surfacings
    return got.surfacings[0]


# ---------------------------------------------------------------- positions and values

def test_a_dialog_gives_its_fix_header_sensors_and_waypoint():
    lines = log_lines(dialog())
    s = only(parse(lines))
    assert s.vehicle == "usf-sam"
    assert s.lat == pytest.approx(31 + 18 / 60)            # 3118.000 N = 31.3
    assert s.lon == pytest.approx(-(80 + 8 / 60))          # -8008.000 E is 80 deg 08' W
    assert s.fix_time == T0 - timedelta(seconds=30.5)
    assert s.curr_time == T0 and s.mission_time_s == 5000
    assert s.because == "hover timeout [behavior surface_2 start_when = 12.0]"
    assert (s.mission_name, s.mission_num) == ("grays.mi", "usf-sam-2023-072-0-5 (0072.0005)")
    assert s.sensor_value("c_wpt_lat") == pytest.approx(31 + 10 / 60)
    assert s.sensor_value("c_wpt_lon") == pytest.approx(-80.0)
    assert s.sensors["c_wpt_lon"].unit == "lon"
    assert s.depth_averaged_current == (0.12, -0.05)
    assert s.sensors["m_battery"].age_s == 12.25
    assert s.sensors["m_why_started"].age_s is None
    assert (s.waypoint.lat, s.waypoint.lon) == pytest.approx((31 + 10 / 60, -80.0))
    assert (s.waypoint.range_m, s.waypoint.bearing_deg, s.waypoint.age) == (24780, 146, "0:12h:m")
    assert s.line == line_of(lines, "Vehicle Name:")
    assert s.connection_start == datetime(2023, 3, 13, 14, 5, 30, tzinfo=UTC)


def test_southern_and_western_hemispheres_keep_their_signs():
    sensors = ("   sensor:c_wpt_lat(lat)=-3350.25     10.0 secs ago",
               "   sensor:c_wpt_lon(lon)=-7030.5      10.0 secs ago")
    wp = "Waypoint: (-3350.2500,-7030.5000) Range: 900m, Bearing: 10deg, Age: 0:01h:m"
    s = only(parse(log_lines(dialog(lat="-3342.500", lon="-7012.250", sensors=sensors,
                                    waypoint=wp))))
    assert s.lat == pytest.approx(-(33 + 42.5 / 60))
    assert s.lon == pytest.approx(-(70 + 12.25 / 60))
    assert (s.dr_lat, s.dr_lon) == pytest.approx((s.lat, s.lon))
    assert s.sensor_value("c_wpt_lat") == pytest.approx(-(33 + 50.25 / 60))
    assert s.sensor_value("c_wpt_lon") == pytest.approx(-(70 + 30.5 / 60))
    assert (s.waypoint.lat, s.waypoint.lon) == pytest.approx((-(33 + 50.25 / 60), -(70 + 30.5 / 60)))


def test_positions_under_one_degree_keep_their_sign():
    s = only(parse(log_lines(dialog(lat="-0.500", lon="-45.000"))))
    assert s.lat == pytest.approx(-0.5 / 60)               # 0 deg 0.5' S
    assert s.lon == pytest.approx(-45 / 60)                # 0 deg 45' W, not zero padded


def test_no_value_and_never_mean_no_fix_without_a_warning():
    for kw in ({"lat": "69696969.000", "lon": "69696969.000"}, {"age": "1e+308"}):
        got = parse(log_lines(dialog(**kw)))
        assert got.surfacings == [] and got.warnings == []
    sensors = ("   sensor:m_water_vx(m/s)=69696969     3.0 secs ago",)
    s = only(parse(log_lines(dialog(sensors=sensors))))
    assert s.sensors["m_water_vx"].value is None and s.depth_averaged_current is None


# ---------------------------------------------------------------- line ends and chunks

@pytest.mark.parametrize("eol", ["\r\n", "\n", "\r"])
def test_crlf_lf_and_cr_alone_parse_alike(eol):
    lines = log_lines(dialog(), dialog(curr="Mon Mar 13 14:06:10 2023", age="91.700"))
    got = parse(lines, eol)
    reference = parse(lines, "\r\n")
    s = only(got)
    assert s.dialogs == 2 and s.line == line_of(lines, "Vehicle Name:")
    assert [surfacing_to_json(x) for x in got.surfacings] == \
        [surfacing_to_json(x) for x in reference.surfacings]


def test_mixed_line_ends_in_one_file():
    lines = log_lines(dialog(), dialog(curr="Mon Mar 13 14:06:10 2023", age="91.700"))
    ends = ["\r\n", "\n", "\r"]
    data = "".join(line + ends[i % 3] for i, line in enumerate(lines)).encode()
    got = parse_log_bytes(data, NAME)
    s = only(got)
    assert s.dialogs == 2 and s.line == line_of(lines, "Vehicle Name:")
    assert got == parse(lines)


def test_lf_then_cr_is_two_line_ends():
    # zmodem chatter in the real logs has `...size\n\rSCI: ...`: an empty line between.
    data = b"Total Bytes sent/received: 363\n\rzModem transfer DONE for file goto_l10.ma\n"
    got = parse_log_bytes(data, NAME)
    assert [(f.name, f.line) for f in got.files_sent] == [("goto_l10.ma", 3)]


def test_a_line_split_across_feeds_parses_as_if_whole():
    lines = log_lines(dialog(), ["zModem transfer DONE for file goto_l10.ma"])
    data = encode(lines)
    reference = parse_log_bytes(data, NAME)
    gps = data.index(b"GPS Location:")
    gps_end = data.index(b"\r\n", gps) + 2
    for cut in range(gps - 2, gps_end + 2):      # every split of the fix line, CR|LF included
        parser = DialogParser(NAME)
        parser.feed(data[:cut])
        parser.feed(b"")                         # an empty read changes nothing
        parser.feed(data[cut:])
        parser.finish()
        assert (parser.surfacings, parser.warnings) == (reference.surfacings, reference.warnings)
        # A CRLF split between its CR and LF is still one line end: later lines keep their numbers.
        assert [f.line for f in parser.files_sent] == [len(lines)]


def test_bom_and_a_first_line_dialog():
    lines = dialog(header=False)
    got = parse_log_bytes(b"\xef\xbb\xbf" + encode(lines), NAME)
    s = only(got)
    assert s.line == 1 and s.vehicle == "usf-sam"


# ---------------------------------------------------------------- when a surfacing comes out

def test_a_surfacing_is_reported_once_its_sensor_block_ends():
    lines = log_lines(dialog())
    last_sensor = line_of(lines, "m_why_started")
    parser = DialogParser(NAME)
    assert parser.feed(encode(lines[:last_sensor])).surfacings == []
    update = parser.feed(encode(lines[last_sensor:last_sensor + 1]))    # `devices:`
    [s] = update.surfacings
    assert s.dialogs == 1 and len(s.sensors) == len(SENSORS)
    # The waypoint arrives later and re-emits it.
    rest = parser.feed(encode(lines[last_sensor + 1:]))
    [again] = rest.surfacings
    assert again.waypoint is not None and s.waypoint is None
    assert parser.finish().surfacings == []


def test_finish_reports_a_dialog_cut_at_the_end_of_the_file():
    lines = log_lines(dialog())
    cut = line_of(lines, "m_battery")
    parser = DialogParser(NAME)
    assert parser.feed(encode(lines[:cut])).surfacings == []
    [s] = parser.finish().surfacings
    assert s.sensor_value("m_battery") == 14.9 and "m_water_vx" not in s.sensors


def test_an_update_lists_only_what_changed():
    first = dialog()
    second = dialog(curr="Mon Mar 13 18:01:00 2023", lat="3117.000", age="20.000")
    parser = DialogParser(NAME)
    [a] = parser.feed(encode(log_lines(first))).surfacings
    [b] = parser.feed(encode(second)).surfacings
    assert (a.lat, b.lat) == pytest.approx((31 + 18 / 60, 31 + 17 / 60))
    assert parser.surfacings == [a, b]


# ---------------------------------------------------------------- merging repeats

def test_repeats_of_one_fix_merge_and_fill_the_missing_header():
    first = dialog(header=False)
    second = dialog(curr="Mon Mar 13 14:06:10 2023", age="91.700",
                    sensors=("   sensor:m_battery(volts)=14.7     2.0 secs ago",))
    third = dialog(curr="Mon Mar 13 14:07:10 2023", age="151.300", sensors=(),
                   mission_num="usf-sam-2023-072-0-6 (0072.0006)", waypoint=None)
    lines = log_lines(first, second, third)
    s = only(parse(lines))
    assert s.dialogs == 3
    assert s.fix_time == T0 - timedelta(seconds=30.5)          # the first dialog's
    assert s.because.startswith("hover timeout")                # from the second
    assert s.mission_num == "usf-sam-2023-072-0-5 (0072.0005)"  # first one that had it
    assert s.sensor_value("m_battery") == 14.7                  # latest value
    assert s.sensor_value("m_water_vx") == 0.12                 # kept from the first
    assert s.line == line_of(lines, "Vehicle Name:")


def test_two_fixes_in_one_file_are_two_surfacings():
    first = dialog()
    second = dialog(curr="Mon Mar 13 14:09:40 2023", lat="3118.000", age="10.000")
    got = parse(log_lines(first, second))
    assert len(got.surfacings) == 2                 # same place, a new fix 4.5 min later
    assert got.surfacings[1].fix_time == T0 + timedelta(seconds=271 - 10)
    assert [s.dialogs for s in got.surfacings] == [1, 1]


def test_a_noise_line_inside_the_sensor_block_does_not_lose_the_rest():
    sensors = SENSORS[:2] + ("+++ATH0 \x07\x07 NO CARRIER?",) + SENSORS[2:]
    s = only(parse(log_lines(dialog(sensors=sensors))))
    assert s.sensor_value("m_battery") == 14.9 and s.depth_averaged_current == (0.12, -0.05)


def test_vehicle_from_the_header_or_the_file_name():
    lines = [x for x in log_lines(dialog()) if not x.startswith("Vehicle Name")]
    assert only(parse(lines)).vehicle == "usf-sam"                 # `Glider usf-sam at surface.`
    lines = [x for x in log_lines(dialog(header=False)) if not x.startswith("Vehicle Name")]
    assert only(parse(lines)).vehicle == "usf-sam"                 # usf-sam_2023..._net_0.log


def test_carrier_detect_lost_ends_the_connection_at_the_latest_curr_time():
    lines = log_lines(dialog(), dialog(curr="Mon Mar 13 14:06:10 2023", age="91.700"))
    lines += ["Connection Event: Carrier Detect lost."]
    s = only(parse(lines))
    assert s.connection_end == datetime(2023, 3, 13, 14, 6, 10, tzinfo=UTC)
    assert only(parse(lines[:-1])).connection_end is None


# ---------------------------------------------------------------- garbled input

GARBLED = [
    ("GPS Location:", "GPS Location:  3175.000 N -8008.000 E measured     30.500 secs ago",
     "minutes"),
    ("GPS Location:", "GPS Location:  9130.000 N -8008.000 E measured     30.500 secs ago",
     "limit 90"),
    ("GPS Location:", "GPS Location:  3118.000 N 18130.000 E measured     30.500 secs ago",
     "limit 180"),
    ("GPS Location:", "GPS Location:  nan N -8008.000 E measured     30.500 secs ago", "finite"),
    ("GPS Location:", "GPS Location:  3118.000 N -8008.000 E measured     -3.000 secs ago",
     "not a possible age"),
    ("GPS Location:", "GPS Location:  31#8.0@0 N -8008.000 E measured     30.500 secs ago",
     "not a number"),
    ("Curr Time:", "Curr Time: Mon Mxr 13 14:05:09 2023 MT:    5000", "not a month"),
    ("Curr Time:", "Curr Time: Mon Feb 30 14:05:09 2023 MT:    5000", "not a date"),
    # Python's float() and \\d read these; the glider never writes them, so they are noise:
    # '31_8.000' would silently be 318.000 (3 deg 18'), the digit under the '_' lost.
    ("GPS Location:", "GPS Location:  31_8.000 N -8008.000 E measured     30.500 secs ago",
     "not a number"),
    ("GPS Location:", "GPS Location:  3118.000 N -8008.000 E measured     3_0.500 secs ago",
     "not a number"),
    ("GPS Location:", "GPS Location:  31\u0661\u0668.000 N -8008.000 E measured     30.500 secs ago",
     "not a number"),
    ("Curr Time:", "Curr Time: Mon Mar 13 14:05:0\u0669 2023 MT:    5000", "unreadable Curr Time"),
]


@pytest.mark.parametrize("prefix,bad,message", GARBLED)
def test_a_garbled_fix_line_is_skipped_with_a_warning_naming_it(prefix, bad, message):
    first = [bad if x.startswith(prefix) else x for x in dialog()]
    second = dialog(curr="Mon Mar 13 14:06:10 2023", age="91.700")
    lines = log_lines(first, second)
    got = parse(lines)
    bad_line = lines.index(bad) + 1
    assert [w.line for w in got.warnings if message in w.message] == [bad_line], got.warnings
    assert all(str(w).startswith(f"{NAME}:") for w in got.warnings)
    s = only(got)                                   # the second dialog still gives the fix
    assert s.dialogs == 1 and s.lat == pytest.approx(31.3)
    assert s.fix_time == datetime(2023, 3, 13, 14, 6, 10, tzinfo=UTC) - timedelta(seconds=91.7)


@pytest.mark.parametrize("bad,message", [
    ("   sensor:m_water_vx(m/s)=0.1x2          44.702 secs ago", "not a value"),
    ("   sensor:m_water_vx(m/s)=nan            44.702 secs ago", "finite"),
    ("   sensor:m_water_vx(m/s)=0.12           -4.702 secs ago", "not a possible age"),
    ("   sensor:m_water_vx(m/s)=0.12           44.702 secs a", "unreadable sensor line"),
    ("   sensor:c_wpt_lat(lat)=3175            10.0 secs ago", "minutes"),
    ("   sensor:m_water_vx(m/s)=0.1_2          44.702 secs ago", "not a value"),
    ("   sensor:m_water_vx(m/s)=0.12           4_4.702 secs ago", "not a value"),
    ("   sensor:m_water_vx(m/s)=0.\u0661\u0662         44.702 secs ago", "not a value"),
])
def test_a_garbled_sensor_line_is_skipped_and_the_others_kept(bad, message):
    sensors = [bad if x.split("(")[0] == bad.split("(")[0] else x for x in SENSORS]
    lines = log_lines(dialog(sensors=sensors))
    got = parse(lines)
    [w] = got.warnings
    assert w.line == lines.index(bad) + 1 and message in w.message and w.log_file == NAME
    s = only(got)
    assert bad.split(":")[1].split("(")[0] not in s.sensors
    assert s.sensor_value("m_battery") == 14.9


def test_a_curr_time_in_the_future_is_refused_when_now_is_known():
    lines = log_lines(dialog(curr="Fri Mar 17 14:05:09 2023"))
    now = datetime(2023, 3, 13, 15, 0, tzinfo=UTC)
    got = parse(lines, now=now)
    assert got.surfacings == []
    assert [w.line for w in got.warnings if "future" in w.message] == [line_of(lines, "Curr Time")]
    assert len(parse(lines).surfacings) == 1                  # no clock, no judgement


@pytest.mark.parametrize("cut_at,kept", [("GPS Location:", 0), ("m_water_vx", 1)])
def test_a_truncated_log_gives_what_it_holds(cut_at, kept):
    lines = log_lines(dialog())
    data = encode(lines)
    i = data.index(cut_at.encode())
    got = parse_log_bytes(data[:i + 20], NAME)               # cut inside that line
    assert len(got.surfacings) == kept
    [w] = got.warnings
    assert w.line == line_of(lines, cut_at) and "unreadable" in w.message
    if kept:
        assert got.surfacings[0].sensor_value("m_battery") == 14.9


# ---------------------------------------------------------------- events

def test_files_sent_and_mafiles_reread_but_not_the_menu():
    lines = log_lines(dialog()) + [
        "Starting zModem transfer of goto_l10.ma to/from usf-sam size is 410",
        "zModem transfer DONE for file goto_l10.ma",
        "5090    ZMODEM TRANSFER COMPLETE: yo10.ma.",
        "\x065100    behavior surface_2: User typed Control-F, MAFILES will be re-read",
        MENU_F,
        "Hit Control-F to re-read yo, goto_l, surface, sample, drift_ mafiles.",
        "SCI: Sent 2 file(s):",
    ]
    got = parse(lines)
    assert [(f.name, f.line) for f in got.files_sent] == [
        ("goto_l10.ma", line_of(lines, "transfer DONE")),
        ("yo10.ma", line_of(lines, "TRANSFER COMPLETE"))]
    assert [m.line for m in got.mafiles_reread] == [line_of(lines, "MAFILES will")]
    assert all(f.log_file == NAME for f in got.files_sent)


def test_events_come_out_in_the_update_that_read_them():
    parser = DialogParser(NAME)
    u = parser.feed(b"zModem transfer DONE for file goto_l10.ma\r\nMAFILES will be re-re")
    assert [f.name for f in u.files_sent] == ["goto_l10.ma"] and u.mafiles_reread == []
    assert len(parser.feed(b"ad\r\n").mafiles_reread) == 1


# ---------------------------------------------------------------- identity, names, JSON

def _fix(**kw) -> Surfacing:
    base = dict(vehicle="usf-sam", fix_time=T0, lat=31.3, lon=-80.1333, log_file=NAME)
    return Surfacing(**{**base, **kw})


def test_same_fix_rule():
    a = _fix()
    assert same_fix(a, _fix(fix_time=T0 + timedelta(seconds=0.9), log_file="other.log"))
    assert same_fix(a, _fix(lat=31.3 + 5e-7))
    assert not same_fix(a, _fix(lat=31.3 + 2e-5))               # 2 m away: another fix
    assert not same_fix(a, _fix(fix_time=T0 + timedelta(seconds=30)))
    assert not same_fix(a, _fix(vehicle="usf-bass"))
    assert same_fix(_fix(lon=180.0), _fix(lon=-180.0))


@pytest.mark.parametrize("name,start", [
    ("unit_1033_20250126T072155_network_net_0.log", datetime(2025, 1, 26, 7, 21, 55, tzinfo=UTC)),
    ("usf-sam_20230313T140530_modem_tty_dgrp_pt_0.log", datetime(2023, 3, 13, 14, 5, 30, tzinfo=UTC)),
    ("/var/opt/gmc/gliders/usf-sam/logs/usf-sam_network_20230313T140530.log",
     datetime(2023, 3, 13, 14, 5, 30, tzinfo=UTC)),
    ("usf-sam_modem_20230313T140530.log", datetime(2023, 3, 13, 14, 5, 30, tzinfo=UTC)),
    ("usf-sam_20231399T140530_network_net_0.log", None),
    ("dialog.log", None),
    ("usf-sam_20230313T140530_network_net_0.txt", None),
])
def test_connection_start_from_the_file_name(name, start):
    assert connection_start_from_name(name) == start


def test_json_shape():
    s = only(parse(log_lines(dialog())))
    j = json.loads(json.dumps(surfacing_to_json(s)))
    assert j["fix_time"] == "2023-03-13T14:04:38.500000Z"
    assert j["curr_time"] == "2023-03-13T14:05:09Z"
    assert (j["lat"], j["lon"]) == pytest.approx((31.3, -(80 + 8 / 60)))
    assert j["sensors"]["m_water_vx"] == {"value": 0.12, "unit": "m/s", "age_s": 44.702}
    assert j["sensors"]["m_why_started"]["age_s"] is None
    assert j["waypoint"] == {"lat": pytest.approx(31 + 10 / 60), "lon": pytest.approx(-80.0),
                             "range_m": 24780, "bearing_deg": 146, "age": "0:12h:m"}
    assert j["connection_start"] == "2023-03-13T14:05:30Z" and j["connection_end"] is None
    assert (j["dialogs"], j["log_file"], j["vehicle"]) == (1, NAME, "usf-sam")
    for key in ("dr_lat", "dr_lon", "mission_name", "mission_num", "because", "mission_time_s"):
        assert key in j


def test_parse_log_files_merges_a_reconnect(tmp_path):
    a = tmp_path / "usf-sam_20230313T140530_network_net_0.log"
    b = tmp_path / "usf-sam_20230313T140700_network_net_0.log"
    a.write_bytes(encode(log_lines(dialog()) + ["Connection Event: Carrier Detect lost."]))
    b.write_bytes(encode(log_lines(dialog(curr="Mon Mar 13 14:07:20 2023", age="161.300"))))
    [s] = parse_log_files([b, a]).surfacings
    assert s.dialogs == 2 and s.log_file == a.name
    assert s.connection_start == datetime(2023, 3, 13, 14, 5, 30, tzinfo=UTC)
    assert s.connection_end is None                 # the later connection is still open
    with pytest.raises(OSError):
        parse_log_files([tmp_path / "missing.log"])


# ---------------------------------------------------------------- properties

def _whole(parser: DialogParser) -> LogParse:
    return LogParse(parser.surfacings, list(parser.files_sent), list(parser.mafiles_reread),
                    list(parser.warnings))


@settings(max_examples=300, deadline=None)
@given(st.binary(max_size=3000), st.lists(st.integers(min_value=0, max_value=3000), max_size=8))
def test_any_bytes_never_raise(data, cuts):
    parser = DialogParser(NAME, now=T0)
    last = 0
    for c in sorted(cuts) + [len(data)]:
        c = min(c, len(data))
        assert isinstance(parser.feed(data[last:c]), object)
        last = max(last, c)
    parser.finish()
    assert parser.bytes_consumed == len(data)
    assert not [w for w in parser.warnings if "parser error" in w.message]


_REAL_LINES = log_lines(
    dialog(), dialog(lat="-3342.500", lon="-7012.250", curr="Tue Mar 14 01:00:00 2023")) + [
    "zModem transfer DONE for file goto_l10.ma", "MAFILES will be re-read", MENU_F,
    "Connection Event: Carrier Detect lost.", "Curr Time: Sun Jan 26 07:22:01 2025 MT:  263979",
    "   sensor:m_lat(lat)=6127.509 1e+308 secs ago", "GPS Location:  1e400 N 5 E measured 1 secs ago",
    "devices:(t/m/s) errs:   1/   1/   0 warn:  34/   6/   1 odd: 277/  72/   4",
    "ABORT HISTORY: total since reset: 2", "ABORT HISTORY: last abort cause: MS_ABORT_OVERDEPTH",
    "ABORT HISTORY: last abort time: 2023-03-13T12:41:07", "ABORT HISTORY: last abort details: x: y",
]
_NOISE = st.text(alphabet=st.sampled_from(list("0123456789 .:-+eENSsecago()=\t\x00\ufffd\x85\x0c")),
                 max_size=40)
_LINE = st.one_of(st.sampled_from(_REAL_LINES), _NOISE,
                  st.builds(lambda a, i, b: a[:i] + b + a[i:], st.sampled_from(_REAL_LINES),
                            st.integers(0, 80), _NOISE))
_EOL = st.sampled_from(["\r\n", "\n", "\r", "\n\r", ""])


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(_LINE, _EOL), max_size=60), st.lists(st.integers(0, 5000), max_size=10),
       st.booleans())
def test_split_points_never_change_the_result(lines, cuts, bom):
    data = ("\ufeff" if bom else "") + "".join(line + eol for line, eol in lines)
    data = data.encode("utf-8")
    reference = parse_log_bytes(data, NAME, now=T0 + timedelta(days=800))
    assert not [w for w in reference.warnings if "parser error" in w.message]
    parser = DialogParser(NAME, now=T0 + timedelta(days=800))
    last = 0
    for c in sorted(min(c, len(data)) for c in cuts) + [len(data)]:
        parser.feed(data[last:c])
        last = c
    parser.finish()
    assert _whole(parser) == reference


# ---------------------------------------------------------------- device errors and aborts

def test_the_devices_and_abort_history_lines_belong_to_the_surfacing_just_read():
    lines = log_lines(dialog())
    i = line_of(lines, "devices:") - 1
    lines[i] = "devices:(t/m/s) errs:   3/   1/   0 warn:  34/   6/   1 odd: 277/  72/   4"
    lines[i + 1] = "ABORT HISTORY: total since reset: 2"
    s = only(parse(lines))
    assert (s.devices.errors, s.devices.warnings, s.abort_history.total) == ((3, 1, 0), (34, 6, 1), 2)
    assert s.waypoint.range_m == 24780          # the waypoint line after them still counts


def test_a_devices_line_cut_short_is_a_warning_and_nothing_else_is_lost():
    lines = log_lines(dialog())
    i = line_of(lines, "devices:") - 1
    lines[i] = "devices:(t/m/s) errs:   3/   1/"
    got = parse(lines)
    s = only(got)
    assert s.devices is None and s.abort_history.total == 0
    assert [(w.line, w.message) for w in got.warnings] == [(i + 1, "unreadable devices: line")]
