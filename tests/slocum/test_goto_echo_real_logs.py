"""What the glider loaded and what SFMC sent it, read from the whole real sunfish deployment.

196 SFMC logs of Slocum `sunfish`, Jan-Feb 2022 (see the data README). Expected values
are read by hand off the log text (quoted in the comments), not taken from the parser.
"""
from __future__ import annotations

import re
from datetime import datetime, timedelta, timezone
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from engine.slocum.archive_name import parse_archive_name
from engine.slocum.dialog import DialogParser, LogParse, parse_log_bytes, parse_log_files, same_fix
from engine.slocum.positions import ddmm_to_deg
from engine.slocum.surfacing import same_fix_at

UTC = timezone.utc
FIRST_ECHO = "sunfish_20220101T145107_network_net_0.log"
THREE_ECHOES = "sunfish_20220126T142921_network_net_0.log"
MISSION_START = "sunfish_20220115T144108_network_net_0.log"
ZMODEM_ONLY = "sunfish_20220217T001738_network_net_0.log"
CUT_AFTER_TABLE = "sunfish_20220125T165111_network_net_0.log"


@pytest.fixture(scope="module")
def deployment(shared_data) -> Path:
    return shared_data / "slocum" / "deployments" / "sunfish_2022_01-02"


@pytest.fixture(scope="module")
def logs(deployment) -> list[Path]:
    paths = sorted(deployment.glob("*.log"))
    assert len(paths) == 196
    return paths


@pytest.fixture(scope="module")
def parsed(logs) -> LogParse:
    return parse_log_files(logs)


def lines_of(data: bytes) -> list[str]:
    """The file's lines as the parser counts them (CR, LF and CRLF each end one)."""
    return re.split(r"\r\n|\r|\n", data.decode("utf-8", "replace"))


def deg(ddmm: str, limit: float = 180.0) -> float:
    return ddmm_to_deg(float(ddmm), limit=limit)


def flat(points) -> list[float]:
    return [x for p in points for x in p]


# ---------------------------------------------------------------- counts

def test_the_deployment_holds_29_goto_echoes_all_read_whole(parsed):
    # grep -c 'behavior goto_list_6: Reading b_args from goto_l20.ma' over the 196 logs: 29, in 24 logs.
    echoes = parsed.goto_loaded
    assert len(echoes) == 29
    assert len({g.log_file for g in echoes}) == 24
    assert all(g.complete and g.problems == () for g in echoes)
    assert {g.file_name for g in echoes} == {"goto_l20.ma"}
    assert {g.behavior for g in echoes} == {"goto_list_6"}
    assert all(g.waypoints_from == "file" and len(g.waypoints) == g.arg("num_waypoints") for g in echoes)
    # 28 go on to pick_initial_wpt() and print_waypoint_list(); the mission start does not.
    assert [g.log_file for g in echoes if g.initial_wpt is None] == [MISSION_START]
    # 11 files set no list_when_wpt_dist: the glider echoes only what the file sets.
    assert sum(g.arg("list_when_wpt_dist") is None for g in echoes) == 11
    # `initial_wpt(enum)=-1.000000` in 26, 4 in one, 5 in two (2022-01-26).
    assert sorted(g.arg("initial_wpt") for g in echoes) == [-1] * 26 + [4, 5, 5]
    # None of it is garbled: reading it warns about nothing (the 28 warnings are sensor lines).
    assert not [w for w in parsed.warnings if "goto" in w.message or "SFMC" in w.message
                or "archive" in w.message or "print_waypoint" in w.message]


def test_the_deployment_holds_55_sfmc_transfers_every_archive_name_parses(parsed, logs):
    # grep -c 'sending >.*< Sent': 55 (goto_l20.ma 15 times), each archived and deleted.
    transfers = parsed.transfers
    assert len(transfers) == 55
    assert sum(t.name == "goto_l20.ma" for t in transfers) == 15
    assert sum(t.name.endswith(".mi") for t in transfers) == 8
    assert all(t.sent and t.status == "Sent" and t.deleted for t in transfers)
    assert all(t.zmodem_done and t.zmodem_bytes for t in transfers)
    for t in transfers:
        stamp, name = parse_archive_name(t.archived_as)
        assert name == t.name and stamp == t.archived_at
        # SFMC archives while the glider is on the line: after the connection began, within the hour.
        assert timedelta(0) <= t.archived_at - t.connection_start < timedelta(hours=1)
    assert len({(t.log_file, t.command) for t in transfers}) >= 20
    assert {t.command for t in transfers} == {
        "!dockzr *.*", "!dockzr *.ma", "!dockzr -archive *.ma", "!dockzr *.mi", "dockzr *.*",
        "dockzr *.mi", "dockzr -archive *.mi"}


def test_each_record_belongs_to_a_surfacing_of_the_deployment(parsed):
    for record in [*parsed.goto_loaded, *parsed.transfers]:
        fix = record.fix
        assert fix is not None and fix.vehicle == "sunfish", record
        assert any(same_fix_at(s.fix_time.timestamp(), s.lat, s.lon, fix.fix_time.timestamp(), fix.lat, fix.lon)
                   for s in parsed.surfacings), record


# ---------------------------------------------------------------- the first echo, by hand

def test_the_first_echo_exactly(deployment, parsed):
    data = (deployment / FIRST_ECHO).read_bytes()
    lines = lines_of(data)
    g = parsed.goto_loaded[0]
    assert (g.log_file, g.line) == (FIRST_ECHO, 194)
    assert lines[193].startswith("1360107  7 behavior goto_list_6: Reading b_args from goto_l20.ma")
    assert g.file_name == "goto_l20.ma" and g.behavior == "goto_list_6"
    assert g.mission_time_s == 1360107
    # num_legs_to_run(nodim)=-2.000000 ... num_waypoints(nodim)=4.000000, in the echo's order
    assert [(b.name, b.unit, b.value) for b in g.b_args.values()] == [
        ("num_legs_to_run", "nodim", -2), ("start_when", "enum", 0), ("list_stop_when", "enum", 7),
        ("list_when_wpt_dist", "m", 5000), ("initial_wpt", "enum", -1), ("num_waypoints", "nodim", 4)]
    assert g.arg("num_legs_to_run") == -2 and g.arg("list_when_wpt_dist") == 5000
    # `   0 lon: -4647.9500   lat: 5035.7600` ... (longitude first in the echo)
    assert flat(g.waypoints) == pytest.approx([
        50 + 35.76 / 60, -(46 + 47.95 / 60), 51 + 20.38 / 60, -(46 + 53.95 / 60),
        51 + 58.62 / 60, -(47 + 1.61 / 60), 52 + 45.51 / 60, -(47 + 40.47 / 60)], abs=1e-12)
    # `pick_initial_wpt(): CLOSEST waypoint selected wpt#0`, `initial_wpt = #0`
    assert (g.initial_wpt, g.initial_wpt_how) == (0, "CLOSEST")
    assert g.complete and g.waypoints_from == "file"
    # It follows the dialog of the fix `GPS Location:  5031.103 N -4650.170 E` of 14:47:29.
    [s] = [s for s in parsed.surfacings if s.log_file == FIRST_ECHO]
    assert (g.fix.fix_time, g.fix.lat, g.fix.lon) == (s.fix_time, s.lat, s.lon)
    assert (s.lat, s.lon) == pytest.approx((deg("5031.103", 90), deg("-4650.170")))


def test_the_first_transfer_exactly(parsed):
    t = parsed.transfers[0]
    # Starting zModem transfer of goto_l20.ma to/from sunfish size is 485
    # <dockserver command="!dockzr *.*">
    # sending >goto_l20.ma< Sent
    # archiving >.../to-glider/goto_l20.ma< as >.../archive/20220101T145129_goto_l20.ma< Successful
    assert (t.log_file, t.line, t.name, t.status, t.command) == (FIRST_ECHO, 50, "goto_l20.ma", "Sent", "!dockzr *.*")
    assert (t.zmodem_bytes, t.zmodem_done, t.deleted) == (485, True, True)
    assert t.archived_as == "20220101T145129_goto_l20.ma"
    assert t.archived_at == datetime(2022, 1, 1, 14, 51, 29, tzinfo=UTC)
    assert t.connection_start == datetime(2022, 1, 1, 14, 51, 7, tzinfo=UTC)
    assert t.fix == parsed.goto_loaded[0].fix       # the same surfacing: sent, then loaded


# ---------------------------------------------------------------- the variants

def test_three_echoes_in_one_connection_one_per_ctrl_f(deployment):
    got = parse_log_bytes((deployment / THREE_ECHOES).read_bytes(), THREE_ECHOES)
    assert [(g.line, g.initial_wpt, g.initial_wpt_how, g.arg("initial_wpt")) for g in got.goto_loaded] == [
        (249, 4, "User specified", 4), (589, 5, "User specified", 5), (881, 5, "User specified", 5)]
    assert all(len(g.waypoints) == 10 and g.complete for g in got.goto_loaded)
    # goto_l20.ma went twice (two archive stamps), then three sample files in one block.
    assert [(t.name, t.archived_as) for t in got.transfers] == [
        ("goto_l20.ma", "20220126T142938_goto_l20.ma"), ("goto_l20.ma", "20220126T143149_goto_l20.ma"),
        ("sample49.ma", "20220126T143332_sample49.ma"), ("sample50.ma", "20220126T143332_sample50.ma"),
        ("sample51.ma", "20220126T143332_sample51.ma")]


def test_the_echo_at_a_mission_start_that_aborted_before_steering(deployment):
    got = parse_log_bytes((deployment / MISSION_START).read_bytes(), MISSION_START)
    [g] = got.goto_loaded
    # ` 12.49    behavior goto_list_6: Reading b_args from goto_l20.ma`, then yo_5 and surface_*
    # read theirs and MS_ABORT_BEH_ERROR ends the mission: no pick, no print_waypoint_list().
    assert (g.line, g.mission_time_s) == (330, 12.49)
    assert g.complete and g.initial_wpt is None and g.initial_wpt_how is None
    assert flat(g.waypoints) == pytest.approx([deg("5410.5100", 90), deg("-4953.9300"),
                                               deg("5457.8900", 90), deg("-5030.5600")], abs=1e-12)
    [t] = got.transfers
    assert (t.name, t.command, t.archived_as) == ("regm22.mi", "dockzr *.mi", "20220115T144255_regm22.mi")


def test_a_zmodem_transfer_the_connection_dropped_before_sfmc_reported_is_only_a_file_sent(deployment):
    # `zModem transfer DONE for file goto_l20.ma` is the log's last line; no <dockserver> block.
    got = parse_log_bytes((deployment / ZMODEM_ONLY).read_bytes(), ZMODEM_ONLY)
    assert [f.name for f in got.files_sent] == ["goto_l20.ma"]
    assert got.transfers == [] and got.goto_loaded == []


def test_a_log_cut_mid_line_right_after_the_table(deployment):
    data = (deployment / CUT_AFTER_TABLE).read_bytes()
    assert data.endswith(b"behavior goto_wpt_605: S")
    got = parse_log_bytes(data, CUT_AFTER_TABLE)
    [g] = got.goto_loaded
    assert g.complete and g.initial_wpt == 4 and g.initial_wpt_how == "NEXT" and len(g.waypoints) == 8


# ---------------------------------------------------------------- against what the glider reports

def first_reports(paths: list[Path]) -> list:
    """Each surfacing as first reported, line by line: its first dialog's sensors.

    A connection's later dialogs may follow a Ctrl-F, and so report the waypoint of the
    list just loaded rather than of the dive just flown.
    """
    out = []
    for path in paths:
        parser = DialogParser(path.name)
        for line in path.read_bytes().splitlines(keepends=True):
            for s in parser.feed(line).surfacings:
                if not any(same_fix(s, o) for o in out):
                    out.append(s)
        for s in parser.finish().surfacings:
            if not any(same_fix(s, o) for o in out):
                out.append(s)
    return sorted(out, key=lambda s: s.fix_time)


def test_the_waypoint_the_glider_steers_to_is_one_of_the_list_it_loaded_last(logs, parsed):
    echoes = sorted(parsed.goto_loaded, key=lambda g: (g.fix.fix_time, g.log_file, g.line))
    checked, agree, misses = 0, 0, []
    for s in first_reports(logs):
        lat, lon = s.sensor_value("c_wpt_lat"), s.sensor_value("c_wpt_lon")
        loaded = [g for g in echoes if g.fix.fix_time < s.fix_time - timedelta(seconds=5)]
        if not loaded or lat is None or lon is None:
            continue                     # before the first echo: the list from December is unknown
        checked += 1
        if any(abs(lat - a) < 1e-9 and abs(lon - b) < 1e-9 for a, b in loaded[-1].waypoints):
            agree += 1
        else:
            misses.append(s.fix_time)
    # 129 of 131: the two misses follow the mission start of 2022-01-19 21:20, whose
    # connection ended at `load_mission()` before the glider echoed its goto file.
    assert (checked, agree) == (131, 129)
    assert [t.strftime("%Y-%m-%d %H:%M") for t in misses] == ["2022-01-21 03:08", "2022-01-21 13:10"]


# ---------------------------------------------------------------- cut and chunked

@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.lists(st.integers(min_value=1, max_value=4000), min_size=1, max_size=40))
def test_an_incremental_feed_gives_the_whole_file_records(deployment, sizes):
    name = THREE_ECHOES
    data = (deployment / name).read_bytes()
    reference = parse_log_bytes(data, name)
    parser = DialogParser(name)
    got_loaded, got_transfers, got_warnings = [], [], []
    at, i = 0, 0
    while at < len(data):
        step = sizes[i % len(sizes)]
        u = parser.feed(data[at:at + step])
        at, i = at + step, i + 1
        got_loaded += u.goto_loaded
        got_transfers += u.transfers
        got_warnings += u.warnings
    u = parser.finish()
    got_loaded += u.goto_loaded
    got_transfers += u.transfers
    got_warnings += u.warnings
    assert got_loaded == reference.goto_loaded and len(got_loaded) == 3
    assert got_transfers == reference.transfers and len(got_transfers) == 5
    assert got_warnings == reference.warnings


def test_every_truncation_of_a_real_echo_never_raises_and_never_passes_for_whole(deployment):
    """The first log cut at each of its 19478 bytes, as a dropped connection would leave it.

    Fed a byte at a time, `copy().finish()` is that cut log's whole-file parse (checked
    against `parse_log_bytes` on every 97th cut) at a fraction of the cost.
    """
    data = (deployment / FIRST_ECHO).read_bytes()
    full = parse_log_bytes(data, FIRST_ECHO)
    [echo], [sent] = full.goto_loaded, full.transfers
    block_end = data.index(b"</dockserver>") + len(b"</dockserver>")
    echo_start = data.index(b"1360107  7 behavior goto_list_6: Reading b_args")
    echo_line_end = data.index(b"\r", echo_start) + 1
    rows_end = data.index(b"\r", data.index(b"3 lon: -4740.4700   lat: 5245.5100")) + 1
    echo_end = data.index(b"SUBSTATE 2 ->3 : Steering")
    parser = DialogParser(FIRST_ECHO)
    for cut in range(len(data) + 1):
        got = parser.copy()
        got.finish()
        if cut % 97 == 0:
            truncated = parse_log_bytes(data[:cut], FIRST_ECHO)
            assert (truncated.goto_loaded, truncated.transfers, truncated.warnings) == (
                got.goto_loaded, got.transfers, got.warnings)
        for g in got.goto_loaded:
            assert g.line == echo.line
            if g.complete:
                assert g.waypoints == echo.waypoints and dict(g.b_args) == dict(echo.b_args)
                assert g.initial_wpt in (None, echo.initial_wpt)
            else:
                assert g.problems
                assert any((w.log_file, w.line) == (FIRST_ECHO, g.line) and "incomplete" in w.message
                           for w in got.warnings)
        assert len(got.goto_loaded) == (cut >= echo_line_end)   # once its `Reading b_args` line is whole
        if echo_line_end <= cut < rows_end:
            assert not got.goto_loaded[0].complete                 # cut before its last waypoint row
        if cut > echo_end:
            assert got.goto_loaded == [echo]
        for t in got.transfers:          # a block cut short still reports what it read
            assert (t.name, t.line, t.status) == (sent.name, sent.line, sent.status)
            assert t.archived_as in (None, sent.archived_as)
        if cut >= block_end:
            assert got.transfers == [sent]
        parser.feed(data[cut:cut + 1])
