"""The dialog-log parser on the two real SFMC logs of glider unit_1033 (NoSE 2025).

Expected values are read by hand off the log text (see the comments), not taken
from the parser.
"""
from __future__ import annotations

import re
from datetime import datetime, timedelta, timezone

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from engine.slocum.dialog import DialogParser, LogParse, parse_log_bytes, parse_log_files

FIRST = "unit_1033_20250126T072155_network_net_0.log"
SECOND = "unit_1033_20250126T115841_network_net_0.log"
UTC = timezone.utc


def utc(*args) -> datetime:
    return datetime(*args, tzinfo=UTC)


def lines_of(data: bytes) -> list[str]:
    """The file's lines as the parser counts them (CR, LF and CRLF each end one)."""
    return re.split(r"\r\n|\r|\n", data.decode("utf-8", "replace"))


def whole(parser: DialogParser) -> LogParse:
    return LogParse(parser.surfacings, list(parser.files_sent), list(parser.mafiles_reread),
                    list(parser.warnings))


@pytest.fixture(scope="module")
def first(dialog_logs) -> bytes:
    return (dialog_logs / FIRST).read_bytes()


@pytest.fixture(scope="module")
def second(dialog_logs) -> bytes:
    return (dialog_logs / SECOND).read_bytes()


def test_first_log_is_one_surfacing_of_three_dialogs(first):
    got = parse_log_bytes(first, FIRST)
    assert got.warnings == []
    assert len(got.surfacings) == 1
    s = got.surfacings[0]
    assert s.vehicle == "unit_1033"
    assert s.dialogs == 3
    # GPS Location:  6127.509 N   228.117 E measured     40.692 secs ago
    assert s.lat == pytest.approx(61 + 27.509 / 60, abs=1e-9)        # 61.458483
    assert s.lon == pytest.approx(2 + 28.117 / 60, abs=1e-9)         # 2.468617
    # Curr Time: Sun Jan 26 07:21:40 2025, minus 40.692 s
    assert s.fix_time == utc(2025, 1, 26, 7, 21, 40) - timedelta(seconds=40.692)
    assert s.curr_time == utc(2025, 1, 26, 7, 21, 40)
    assert s.mission_time_s == 263958
    assert s.line == 2                       # `Vehicle Name:` right after Carrier Detect found
    assert (s.dr_lat, s.dr_lon) == pytest.approx((61 + 27.509 / 60, 2 + 28.117 / 60))
    # The first dialog has no header: these come from the second one.
    assert s.because == "pitch not commanded [behavior surface_4 start_when = 2.0]"
    assert s.mission_name == "ew33.mi"
    assert s.mission_num == "unit_1033-2025-022-0-33 (0103.0033)"
    # Waypoint: (6115.0000,245.0000) Range: 27673m, Bearing: 149deg -- latitude first
    assert s.waypoint is not None
    assert (s.waypoint.lat, s.waypoint.lon) == pytest.approx((61.25, 2.75))
    assert (s.waypoint.range_m, s.waypoint.bearing_deg) == (27673, 149)
    assert s.waypoint.age == "14:52h:m"      # the latest of the two Waypoint lines
    assert s.connection_start == utc(2025, 1, 26, 7, 21, 55)   # the file-name stamp
    assert s.connection_end is None          # no `Carrier Detect lost` in this file


def test_first_log_sensors_hold_the_last_dialog_values(first):
    s = parse_log_bytes(first, FIRST).surfacings[0]
    vx = s.sensors["m_water_vx"]
    assert (vx.value, vx.unit, vx.age_s) == (-0.009871313501054, "m/s", 241.152)
    assert s.sensor_value("m_water_vy") == -0.093245422226446
    assert s.depth_averaged_current == (-0.009871313501054, -0.093245422226446)
    battery = s.sensors["m_battery"]          # 15.064 -> 15.048 -> 15.031 over the dialogs
    assert (battery.value, battery.unit, battery.age_s) == (15.0313540466493, "volts", 0.329)
    # (lat)/(lon) units are DDMM: 6115 is 61 deg 15' = 61.25, 6134.49 is 61 deg 34.49'
    wpt = s.sensors["c_wpt_lat"]
    assert (wpt.value, wpt.unit) == (pytest.approx(61.25), "lat")
    assert s.sensor_value("c_wpt_lon") == pytest.approx(2.75)
    assert s.sensor_value("x_last_wpt_lat") == pytest.approx(61 + 34.49 / 60)
    assert s.sensor_value("x_last_wpt_lon") == pytest.approx(2 + 17.01 / 60)
    assert s.sensors["m_why_started"].age_s is None          # 1e+308 secs ago: never
    assert s.sensor_value("u_low_power_cycle_time") == -1
    assert len(s.sensors) == 32


def test_first_log_reports_the_zmodem_transfers_on_their_lines(first):
    got = parse_log_bytes(first, FIRST)
    assert [f.name for f in got.files_sent] == [
        "01030033.tcd", "01030032.tcd", "01030033.scd", "01030032.scd"]
    lines = lines_of(first)
    for f in got.files_sent:
        assert f.log_file == FIRST
        assert lines[f.line - 1] == f"zModem transfer DONE for file {f.name}"
    # Only the Control-F menu mentions mafiles: an offer, not a re-read.
    assert got.mafiles_reread == []


def test_second_log_is_one_surfacing_of_five_dialogs(second):
    got = parse_log_bytes(second, SECOND)
    assert got.warnings == [] and got.files_sent == [] and got.mafiles_reread == []
    [s] = got.surfacings
    assert s.dialogs == 5
    # GPS Location:  6124.806 N   231.474 E measured     40.737 secs ago, at 11:58:25
    assert (s.lat, s.lon) == pytest.approx((61 + 24.806 / 60, 2 + 31.474 / 60), abs=1e-9)
    assert s.fix_time == utc(2025, 1, 26, 11, 58, 25) - timedelta(seconds=40.737)
    assert s.mission_num == "unit_1033-2025-022-0-35 (0103.0035)"
    assert (s.waypoint.range_m, s.waypoint.bearing_deg) == (21840, 149)
    assert s.sensor_value("m_battery") == 15.0222613645855      # fifth dialog
    assert s.sensor_value("m_water_vx") == -0.000539945181913
    assert s.connection_start == utc(2025, 1, 26, 11, 58, 41)


def test_both_logs_are_two_surfacings_in_time_order(dialog_logs):
    got = parse_log_files([dialog_logs / SECOND, dialog_logs / FIRST])
    assert [s.log_file for s in got.surfacings] == [FIRST, SECOND]
    assert [s.dialogs for s in got.surfacings] == [3, 5]
    assert len(got.files_sent) == 4


def test_a_reconnect_in_a_second_file_is_the_same_surfacing(first, tmp_path):
    # Cut the first log at its third dialog's header, as if the call dropped and
    # the glider called back: the second file repeats the same fix.
    cut = first.index(b"Glider unit_1033 at surface.", first.index(b"SUBSTATE 7 ->7"))
    a = tmp_path / "unit_1033_20250126T072155_network_net_0.log"
    b = tmp_path / "unit_1033_20250126T072410_network_net_0.log"
    a.write_bytes(first[:cut])
    b.write_bytes(first[cut:] + b"Connection Event: Carrier Detect lost.\r\n")
    got = parse_log_files([b, a])
    [s] = got.surfacings
    assert s.dialogs == 3
    assert s.log_file == a.name and s.line == 2                     # the earliest report
    assert s.connection_start == utc(2025, 1, 26, 7, 21, 55)
    assert s.connection_end == utc(2025, 1, 26, 7, 24, 57)         # latest Curr Time seen
    assert s.mission_num == "unit_1033-2025-022-0-33 (0103.0033)"
    assert s.sensor_value("m_battery") == 15.0313540466493          # from the later file


def test_surfacing_is_reported_as_soon_as_its_sensor_block_is_read(first):
    # Feed line by line as the dockserver writes: the surfacing must come out
    # with the line after the first dialog's sensors, long before the file ends.
    chunks = re.split(rb"(?<=\r\n)|(?<=\n)(?<!\r\n)", first)
    parser = DialogParser(FIRST)
    emitted_at, updates = None, []
    for i, chunk in enumerate(chunks):
        update = parser.feed(chunk)
        updates.append(update)
        if update.surfacings and emitted_at is None:
            emitted_at = i
    expected = next(i for i, c in enumerate(chunks) if c.startswith(b"263958    No login script"))
    assert emitted_at == expected
    [early] = updates[emitted_at].surfacings
    assert early.dialogs == 1 and early.because is None          # the header comes later
    assert early.sensor_value("m_battery") == 15.0642643455672   # first dialog's value
    assert early.lat == pytest.approx(61 + 27.509 / 60)
    # Later dialogs re-emit the same surfacing, updated.
    counts = [u.surfacings[0].dialogs for u in updates if u.surfacings]
    assert counts[0] == 1 and counts[-1] == 3 and counts == sorted(counts)
    parser.finish()
    assert whole(parser) == parse_log_bytes(first, FIRST)


@pytest.mark.parametrize("size", [1, 7, 64, 1000])
def test_small_chunks_give_the_one_shot_result(first, second, size):
    for name, data in ((FIRST, first), (SECOND, second)):
        parser = DialogParser(name)
        for k in range(0, len(data), size):
            parser.feed(data[k:k + size])
        parser.finish()
        assert parser.bytes_consumed == len(data)
        assert whole(parser) == parse_log_bytes(data, name)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(cuts=st.lists(st.integers(min_value=0, max_value=20_200), max_size=30))
def test_arbitrary_split_points_give_the_one_shot_result(second, cuts):
    data = second
    points = sorted({min(c, len(data)) for c in cuts})
    parser = DialogParser(SECOND)
    last = 0
    for p in points + [len(data)]:
        parser.feed(data[last:p])
        last = p
    parser.finish()
    assert whole(parser) == parse_log_bytes(data, SECOND)


def _line_values(data: bytes) -> dict[str, set[float]]:
    """Every value each sensor shows on a whole line of the file, converted by hand."""
    out: dict[str, set[float]] = {}
    for name, unit, text in re.findall(r"sensor:(\w+)\(([^)]*)\)=(\S+)\s+\S+ secs ago",
                                       data.decode()):
        v = float(text)
        if unit in ("lat", "lon"):                       # DDMM: 6134.49 = 61 deg 34.49'
            v = (abs(v) // 100 + abs(v) % 100 / 60) * (1 if v >= 0 else -1)
        out.setdefault(name, set()).add(round(v, 9))
    return out


def _check_every_truncation(data: bytes, name: str, fix, fix_time: datetime):
    """Every prefix data[:k] parses: no parser error, never a wrong fix or a cut value.

    Walking one parser byte by byte and finishing a copy at each offset is parsing
    data[:k] fed in two chunks, which the split tests pin to the one-shot result,
    at a fraction of the cost; every 97th offset is also compared with
    parse_log_bytes(data[:k]) itself. Returns (first offset with the fix, dialogs).
    """
    values = _line_values(data)
    base = DialogParser(name)
    seen_fix_at, last_dialogs = None, 0
    for k in range(len(data) + 1):
        probe = base.copy()
        probe.finish()
        got = whole(probe)
        assert not [w for w in got.warnings if "parser error" in w.message], k
        assert len(got.surfacings) <= 1, k
        if got.surfacings:
            s = got.surfacings[0]
            if seen_fix_at is None:
                seen_fix_at = k
            assert (s.lat, s.lon) == fix, k
            assert abs((s.fix_time - fix_time).total_seconds()) < 1.0, k
            assert s.dialogs >= last_dialogs, k
            last_dialogs = s.dialogs
            for sensor in s.sensors.values():
                assert round(sensor.value, 9) in values[sensor.name], (k, sensor)
        if k % 97 == 0:
            assert got == parse_log_bytes(data[:k], name), k
        if k < len(data):
            base.feed(data[k:k + 1])
    return seen_fix_at, last_dialogs


def test_every_truncation_of_the_first_log(first):
    fix = (61 + 27.509 / 60, 2 + 28.117 / 60)
    fix_time = utc(2025, 1, 26, 7, 21, 40) - timedelta(seconds=40.692)
    seen_at, dialogs = _check_every_truncation(first, FIRST, pytest.approx(fix, abs=1e-9), fix_time)
    # The fix counts from the moment its GPS Location line is whole.
    gps_end = first.index(b"40.692 secs ago") + len(b"40.692 secs ago")
    assert seen_at == gps_end
    assert dialogs == 3


def test_every_truncation_of_the_second_log(second):
    fix = (61 + 24.806 / 60, 2 + 31.474 / 60)
    fix_time = utc(2025, 1, 26, 11, 58, 25) - timedelta(seconds=40.737)
    seen_at, dialogs = _check_every_truncation(second, SECOND, pytest.approx(fix, abs=1e-9), fix_time)
    assert seen_at == second.index(b"40.737 secs ago") + len(b"40.737 secs ago")
    assert dialogs == 5


def test_the_real_logs_device_counts_and_abort_history(first):
    # Lines 86-87 of the first log: "devices:(t/m/s) errs:   0/   0/   0 warn:  34/   6/   1 odd: ..."
    # and "ABORT HISTORY: total since reset: 0".
    s = parse_log_bytes(first, FIRST).surfacings[0]
    assert (s.devices.errors, s.devices.warnings, s.abort_history.total) == ((0, 0, 0), (34, 6, 1), 0)
