"""The simulator's dialog text has the shapes of real SFMC logs, down to the column."""
from __future__ import annotations

import re
from datetime import datetime, timezone

import pytest
from hypothesis import given, settings, strategies as st

from engine.gsim import dialog_writer as dw
from engine.slocum.dialog import parse_log_bytes
from engine.slocum.positions import ddmm_to_deg

SENSOR_RE = re.compile(r"^   sensor:(\w+)\(([^)]*)\)=(\S+)\s+(\S+) secs ago$")
POSITION_RE = re.compile(r"^(DR  Location:|GPS Invalid :|GPS Location:)\s+(\S+) N\s+(\S+) E measured\s+(\S+) secs ago$")


def _real_lines(dialog_logs):
    for path in sorted(dialog_logs.glob("*.log")):
        for line in path.read_bytes().decode("ascii").splitlines():
            yield line


def _real_matches(dialog_logs, pattern):
    """(line, its groups) for every line of the real logs that `pattern` matches."""
    for line in _real_lines(dialog_logs):
        m = pattern.match(line)
        if m:
            yield line, m.groups()


def test_sensor_lines_are_printed_exactly_as_the_glider_prints_them(dialog_logs):
    seen = 0
    for line, (name, unit, value, age) in _real_matches(dialog_logs, SENSOR_RE):
        reading = dw.SensorReading(name, unit, float(value), None if age == "1e+308" else float(age))
        assert dw.sensor_line(reading) == line
        seen += 1
    assert seen > 200


def test_position_lines_match_the_real_columns(dialog_logs):
    seen = 0
    for line, (label, lat, lon, age) in _real_matches(dialog_logs, POSITION_RE):
        fix = dw.Fix(ddmm_to_deg(float(lat), limit=90), ddmm_to_deg(float(lon)), 1000.0 - float(age))
        assert dw._position_line(label, fix, 1000.0) == line
        seen += 1
    assert seen > 20
    too_far = next(line for line in _real_lines(dialog_logs) if line.startswith("GPS TooFar:"))
    assert dw._position_line("GPS TooFar:", None, 0.0) == too_far


def test_curr_time_uses_english_names_and_asctime_padding():
    t = datetime(2025, 1, 26, 7, 22, 1, 900000, tzinfo=timezone.utc).timestamp()
    assert dw.curr_time_text(t) == "Sun Jan 26 07:22:01 2025"
    assert dw.curr_time_text(datetime(2023, 3, 5, 0, 0, 9, tzinfo=timezone.utc).timestamp()) == "Sun Mar  5 00:00:09 2023"


def test_log_and_archive_names_carry_the_utc_stamp():
    t = datetime(2025, 1, 26, 7, 21, 55, 400000, tzinfo=timezone.utc).timestamp()
    assert dw.log_file_name("unit_1033", t) == "unit_1033_20250126T072155_network_net_0.log"
    assert dw.archive_name("goto_l10.ma", t) == "20250126T072155_goto_l10.ma"


def _state(lat, lon, t_s, fix_age_s):
    return dw.DialogState(
        vehicle="usf-sam", t_s=t_s, mission_time_s=t_s - 1678406400.0, mission_name="genios.mi",
        mission_num="usf-sam-2023-069-0-3 (0001.0003)", because="test [behavior surface_2 start_when = 9.0]",
        gps=dw.Fix(lat, lon, t_s - fix_age_s), dr=dw.Fix(lat, lon, t_s - fix_age_s), gps_invalid=None,
        sensors=(dw.SensorReading("m_water_vx", "m/s", 0.0123, 4.0),), waypoint=(31.3, -80.1333),
        waypoint_range_m=70000.0, waypoint_bearing_deg=99.4, waypoint_age_s=3600.0, time_until_dive_s=300.0)


@given(lat=st.floats(-89.9, 89.9), lon=st.floats(-179.9, 179.9), age=st.floats(1.0, 600.0))
@settings(max_examples=80, deadline=None)
def test_any_position_and_age_parse_back(lat, lon, age):
    t = 1678406400.0 + 5 * 86400 + 0.75
    data = dw.connect_text(_state(lat, lon, t, age)) + dw.dialog_text(_state(lat, lon, t + 60, age + 60))
    parsed = parse_log_bytes(data, "usf-sam_20230315T000000_network_net_0.log")
    assert parsed.warnings == []
    (s,) = parsed.surfacings
    assert s.lat == pytest.approx(lat, abs=0.0005 / 60 + 1e-12)
    assert s.lon == pytest.approx(lon, abs=0.0005 / 60 + 1e-12)
    assert abs(s.fix_time.timestamp() - (t - age)) < 0.002
    assert s.waypoint.lat == pytest.approx(31.3) and s.waypoint.lon == pytest.approx(-80.1333)


def test_transfer_and_reread_lines_are_what_the_parser_counts():
    data = (dw.transfer_text("usf-sam", 100.0, [("goto_l10.ma", 2500), ("yo10.ma", 12)])
            + dw.reread_text(101.0, ["behavior goto_list: read goto_l10.ma"]))
    parsed = parse_log_bytes(data, "usf-sam_20230315T000000_network_net_0.log")
    assert [f.name for f in parsed.files_sent] == ["goto_l10.ma", "yo10.ma"]
    assert len(parsed.mafiles_reread) == 1
    assert b"Total Bytes sent/received: 2500\n" in data
