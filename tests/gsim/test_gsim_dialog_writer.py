"""The simulator's dialog text has the shapes of real SFMC logs, down to the column."""
from __future__ import annotations

import re
from datetime import datetime, timezone
from pathlib import Path

import pytest
from hypothesis import example, given, settings, strategies as st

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
    data = (dw.transfer_text("usf-sam", 100.0, [("goto_l10.ma", 2500, "20230315T000140_goto_l10.ma"),
                                                ("yo10.ma", 12, "20230315T000140_yo10.ma")])
            + dw.reread_text(101.0, [dw.note_line(101.0, "yo10.ma: stored")]))
    parsed = parse_log_bytes(data, "usf-sam_20230315T000000_network_net_0.log")
    assert parsed.warnings == []
    assert [f.name for f in parsed.files_sent] == ["goto_l10.ma", "yo10.ma"]
    assert len(parsed.mafiles_reread) == 1
    assert b"Total Bytes sent/received: 2500\n" in data
    # SFMC's own block says what it sent and what it archived it as, as in the real logs.
    assert [(t.name, t.status, t.command, t.archived_as) for t in parsed.transfers] == [
        ("goto_l10.ma", "Sent", "!dockzr *.*", "20230315T000140_goto_l10.ma"),
        ("yo10.ma", "Sent", "!dockzr *.*", "20230315T000140_yo10.ma")]
    assert parsed.transfers[0].archived_at == datetime(2023, 3, 15, 0, 1, 40, tzinfo=timezone.utc)


_DDMM = st.floats(-0.0, 59.9999).map(lambda m: round(m, 4))


@st.composite
def _echoes(draw):
    """Any list a goto file can give the glider: 1-10 waypoints on the file's 1e-4-minute grid."""
    n = draw(st.integers(1, 10))
    points = []
    for _ in range(n):
        lat_d, lon_d = draw(st.integers(-79, 79)), draw(st.integers(-179, 179))
        lat = ddmm_to_deg(float(f"{lat_d * 100 + (1 if lat_d >= 0 else -1) * draw(_DDMM):.4f}"))
        lon = ddmm_to_deg(float(f"{lon_d * 100 + (1 if lon_d >= 0 else -1) * draw(_DDMM):.4f}"))
        points.append((lat, lon))
    initial = draw(st.integers(-2, n - 1))
    b_args = [("num_legs_to_run", "nodim", draw(st.sampled_from([-2, -1, 1, 3]))), ("start_when", "enum", 0),
              ("list_stop_when", "enum", 7), ("initial_wpt", "enum", initial), ("num_waypoints", "nodim", n)]
    if draw(st.booleans()):       # a file may leave list_when_wpt_dist to the behavior's default
        b_args.append(("list_when_wpt_dist", "m", draw(st.sampled_from([10.0, 100.0, 500.0, 5000.0]))))
    lmc = [(draw(st.floats(-5e5, 5e5)), draw(st.floats(-5e5, 5e5))) for _ in range(n)]
    picked = initial if initial >= 0 else draw(st.integers(0, n - 1))
    return dw.GotoEcho("goto_l10.ma", tuple(b_args), tuple(points), tuple(lmc), picked, dw.picked_how(initial))


@given(echo=_echoes(), mt=st.floats(0, 1e7))
@example(echo=dw.GotoEcho("goto_l10.ma", (("num_waypoints", "nodim", 1),), ((50 + 59.9999 / 60, -(46 + 59.9996 / 60)),),
                          ((0.0, 0.0),), 0, "User specified"), mt=0.0)      # the table carries to a whole degree
@settings(max_examples=120, deadline=None)
def test_any_goto_echo_reads_back_as_the_list_loaded(echo, mt):
    data = dw.reread_text(mt, dw.goto_echo_lines(mt, echo))
    parsed = parse_log_bytes(data, "usf-sam_20230315T000000_network_net_0.log")
    assert parsed.warnings == []
    (loaded,) = parsed.goto_loaded
    assert loaded.complete, loaded.problems
    assert loaded.file_name == "goto_l10.ma" and loaded.behavior == dw.GOTO_BEHAVIOR
    assert loaded.waypoints_from == "file"
    assert [c for w in loaded.waypoints for c in w] == pytest.approx([c for w in echo.waypoints for c in w], abs=1e-12)
    assert {name: (unit, value) for name, unit, value in echo.b_args} == {
        name: (a.unit, a.value) for name, a in loaded.b_args.items()}
    assert loaded.initial_wpt == echo.picked
    assert loaded.initial_wpt_how == echo.picked_how


def test_a_refused_goto_file_is_no_list_loaded():
    data = dw.reread_text(50.0, dw.goto_refused_lines(50.0, "goto_l10.ma", "goto_l10.ma line 3: no <end:b_arg>"))
    (loaded,) = parse_log_bytes(data, "usf-sam_20230315T000000_network_net_0.log").goto_loaded
    assert not loaded.complete and loaded.waypoints == ()


def _echo_lines(log: Path) -> list[str]:
    """The first goto_list echo of a real log: from `Reading b_args` to `Steering`, the cycle number dropped."""
    lines = log.read_bytes().decode("ascii").splitlines()
    start = next(i for i, line in enumerate(lines) if "goto_list_6: Reading b_args" in line)
    end = next(i for i in range(start, len(lines)) if "goto_list_6: SUBSTATE 2 ->3 : Steering" in lines[i])
    return [re.sub(r"^(\d+)  \d+ behavior", r"\1    behavior", line) for line in lines[start:end + 1]]


def test_the_echo_is_the_one_sunfish_printed_line_for_line(shared_data):
    """gsim's echo of sunfish's own goto_l20.ma (2022-01-01) against the log: every line it prints is the
    real one, in the real order, and every line the parser reads of the real echo is among them."""
    log = shared_data / "slocum/deployments/sunfish_2022_01-02/sunfish_20220101T145107_network_net_0.log"
    real = _echo_lines(log)
    (loaded,) = [g for g in parse_log_bytes(log.read_bytes(), log.name).goto_loaded if g.complete][:1]
    table = [line.split() for line in real if line.startswith("   #") and not line.startswith("   # ")]
    echo = dw.GotoEcho(loaded.file_name, tuple((a.name, a.unit, a.value) for a in loaded.b_args.values()),
                       loaded.waypoints, tuple((float(row[3]), float(row[4])) for row in table),
                       loaded.initial_wpt, loaded.initial_wpt_how)
    ours = dw.goto_echo_lines(loaded.mission_time_s, echo)
    assert [line for line in real if line in ours] == ours
    read = [line for line in real if re.search(r"b_args|\(\w*\)=| lon: |pick_initial|^print_|^   (num|initial|#)",
                                                line)]
    assert len(read) == 1 + len(loaded.b_args) + len(loaded.waypoints) + 1 + 1 + 4 + len(loaded.waypoints)
    assert set(read) <= set(ours)
