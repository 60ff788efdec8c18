"""The goto_list echo and SFMC's transfer block, whole, garbled, lost, cut and chunked.

The lines are the real ones of sunfish_20220101T145107 (Jan 2022), edited the way an
Iridium link garbles them; the real logs themselves are in test_goto_echo_real_logs.py.
"""
from __future__ import annotations

from datetime import datetime, timezone

import pytest
from hypothesis import given, settings, strategies as st

from engine.slocum.dialog import DialogParser, parse_log_bytes
from engine.slocum.dialog_loads import goto_loaded_to_json, transfer_to_json
from engine.slocum.positions import ddmm_to_deg

NAME = "sunfish_20220101T145107_network_net_0.log"
UTC = timezone.utc

DIALOG = [
    "Vehicle Name: sunfish",
    "Curr Time: Sat Jan  1 14:52:34 2022 MT: 1360041",
    "DR  Location:  5031.103 N -4650.170 E measured    304.542 secs ago",
    "GPS Location:  5031.103 N -4650.170 E measured    304.542 secs ago",
    "   sensor:c_wpt_lat(lat)=5035.76                 254420 secs ago",
    "   sensor:c_wpt_lon(lon)=-4647.95                254420 secs ago",
]
TRANSFER = [
    "Starting zModem transfer of goto_l20.ma to/from sunfish size is 485",
    "Total Bytes sent/received: 485",
    "zModem transfer DONE for file goto_l20.ma",
    '<dockserver command="!dockzr *.*">',
    "sending >goto_l20.ma< Sent",
    "archiving >/var/opt/sfmc-dockserver/stations/default/gliders/sunfish/to-glider/goto_l20.ma< as "
    ">/var/opt/sfmc-dockserver/stations/default/gliders/sunfish/archive/20220101T145129_goto_l20.ma< Successful",
    "deleting >/var/opt/sfmc-dockserver/stations/default/gliders/sunfish/to-glider/goto_l20.ma< Successful",
    "</dockserver>",
]
B_ARGS = [
    "1360107  7 behavior goto_list_6: Reading b_args from goto_l20.ma",
    "1360107    behavior goto_list_6: num_legs_to_run(nodim)=-2.000000",
    "1360107    behavior goto_list_6: start_when(enum)=0.000000",
    "1360107    behavior goto_list_6: list_stop_when(enum)=7.000000",
    "1360107    behavior goto_list_6: list_when_wpt_dist(m)=5000.000000",
    "1360107    behavior goto_list_6: initial_wpt(enum)=-1.000000",
    "1360107    behavior goto_list_6: num_waypoints(nodim)=4.000000",
]
ROWS = [
    "1360107    behavior goto_list_6: Reading waypoints from file:",
    "1360107    behavior goto_list_6:    0 lon: -4647.9500   lat: 5035.7600",
    "1360107    behavior goto_list_6:    1 lon: -4653.9500   lat: 5120.3800",
    "1360107    behavior goto_list_6:    2 lon: -4701.6100   lat: 5158.6200",
    "1360107    behavior goto_list_6:    3 lon: -4740.4700   lat: 5245.5100",
    "1360107    behavior goto_list_6: STATE UnInited -> Waiting for Activation",
    "1360107    behavior goto_list_6: STATE Waiting for Activation -> Active",
    "1360107    behavior goto_list_6: SUBSTATE 0 UnInited->1 : waiting for LMC to be established",
    "1360107    behavior goto_list_6: SUBSTATE 1 ->2 : Building waypoint list",
]
PICK = ["1360107    behavior goto_list_6: pick_initial_wpt(): CLOSEST waypoint selected wpt#0"]
TABLE = [
    "print_waypoint_list():",
    "   num_wpts_listed = 4",
    "   num_wpts_to_run = -2",
    "   initial_wpt = #0",
    "   # lat lon lmc_x lmc_y",
    "   #0   5035.760  -4647.950               194944               172263",
    "   #1   5120.380  -4653.950               210164               254551",
    "   #2   5158.620  -4701.610               220638               326031",
    "   #3   5245.510  -4740.470               202701               425187",
]
AFTER = [
    "1360107    behavior goto_list_6: SUBSTATE 2 ->3 : Steering",
    "1360107    behavior goto_wpt_601: STATE UnInited -> Active",
    "1360107    Waypoint: lat lon lmc_x lmc_y",
    "1360107            5035.760  -4647.950               194944               172263",
]
ECHO = B_ARGS + ROWS + PICK + TABLE + AFTER
WAYPOINTS = [(ddmm_to_deg(lat), ddmm_to_deg(lon)) for lat, lon in (
    (5035.76, -4647.95), (5120.38, -4653.95), (5158.62, -4701.61), (5245.51, -4740.47))]


def log(*parts: list[str], eol: str = "\r\n", end: str = "\r\n") -> bytes:
    lines = [line for part in parts for line in part]
    return (eol.join(lines) + end).encode()


def line_of(lines: list[str], text: str) -> int:
    return next(i for i, line in enumerate(lines, start=1) if text in line)


def parse(*parts: list[str], **kw):
    return parse_log_bytes(log(*parts, **kw), NAME)


def close(points, expected, tol: float) -> bool:
    return len(points) == len(expected) and all(
        abs(a - b) <= tol for p, q in zip(points, expected) for a, b in zip(p, q))


def messages(got) -> list[str]:
    return [str(w) for w in got.warnings]


# ---------------------------------------------------------------- whole

def test_the_whole_echo_after_its_fix():
    got = parse(DIALOG, TRANSFER, ECHO)
    assert got.warnings == []
    [g] = got.goto_loaded
    assert g.complete and g.problems == ()
    assert (g.file_name, g.behavior, g.line) == ("goto_l20.ma", "goto_list_6", len(DIALOG + TRANSFER) + 1)
    assert list(g.waypoints) == WAYPOINTS
    assert (g.initial_wpt, g.initial_wpt_how, g.waypoints_from) == (0, "CLOSEST", "file")
    assert g.arg("num_legs_to_run") == -2 and g.b_args["list_when_wpt_dist"].unit == "m"
    [s] = got.surfacings
    assert (g.fix.fix_time, g.fix.lat, g.fix.lon, g.fix.vehicle) == (s.fix_time, s.lat, s.lon, "sunfish")
    [t] = got.transfers
    assert (t.name, t.sent, t.archived_as, t.deleted, t.zmodem_bytes, t.zmodem_done) == (
        "goto_l20.ma", True, "20220101T145129_goto_l20.ma", True, 485, True)
    assert t.archived_at == datetime(2022, 1, 1, 14, 51, 29, tzinfo=UTC) and t.fix == g.fix


def test_json_of_both_records():
    got = parse(DIALOG, TRANSFER, ECHO)
    g = goto_loaded_to_json(got.goto_loaded[0])
    assert g["b_args"]["num_legs_to_run"] == {"value": -2, "unit": "nodim"}
    assert g["waypoints"][0] == {"lat": pytest.approx(50.596), "lon": pytest.approx(-46.799166667)}
    assert (g["complete"], g["problems"], g["initial_wpt"]) == (True, [], 0)
    assert g["fix"]["fix_time"] == "2022-01-01T14:47:29.458000Z"
    t = transfer_to_json(got.transfers[0])
    assert (t["name"], t["sent"], t["archived_at"]) == ("goto_l20.ma", True, "2022-01-01T14:51:29Z")


def test_line_ends_do_not_matter():
    reference = parse(DIALOG, TRANSFER, ECHO)
    for eol in ("\n", "\r", "\n\r"):
        got = parse(DIALOG, TRANSFER, ECHO, eol=eol, end=eol)
        assert [g.waypoints for g in got.goto_loaded] == [g.waypoints for g in reference.goto_loaded]
        assert [t.archived_as for t in got.transfers] == ["20220101T145129_goto_l20.ma"]


def test_the_echo_is_handed_out_once_its_table_is_whole():
    parser = DialogParser(NAME)
    data = log(DIALOG, B_ARGS, ROWS, PICK, TABLE[:-1])
    assert parser.feed(data).goto_loaded == []
    [g] = parser.feed((TABLE[-1] + "\r\n").encode()).goto_loaded
    assert g.complete and g.initial_wpt == 0
    assert parser.feed(log(AFTER)).goto_loaded == [] and parser.finish().goto_loaded == []


def test_without_its_table_the_echo_waits_for_the_next_echo_or_the_end():
    # A mission start that ends before the glider steers: nothing more of the echo comes.
    parser = DialogParser(NAME)
    assert parser.feed(log(DIALOG, B_ARGS, ROWS, ["1360108    behavior yo_5: Reading b_args from yo20.ma"])
                       ).goto_loaded == []
    [g] = parser.feed(log(B_ARGS)).goto_loaded             # the next echo ends the first
    assert g.complete and g.initial_wpt is None and len(g.waypoints) == 4
    [h] = parser.finish().goto_loaded
    assert not h.complete and h.waypoints == () and "0 of 4 waypoint rows read" in h.problems[0]


# ---------------------------------------------------------------- garbled, lost, disagreeing

def test_a_garbled_waypoint_row_is_taken_from_print_waypoint_list_with_a_warning():
    rows = list(ROWS)
    rows[3] = "1360107    behavior goto_list_6:    2 lon: -47@1.6100   lat: 5158.6200"
    lines = DIALOG + B_ARGS + rows + PICK + TABLE + AFTER
    got = parse(lines)
    [g] = got.goto_loaded
    assert g.complete and g.waypoints_from == "print_waypoint_list"
    assert close(g.waypoints, WAYPOINTS, 1e-9)         # these positions have no 4th decimal
    assert messages(got) == [f"{NAME}:{line_of(lines, '2 lon: -47@1')}: goto_list_6 waypoint 2 longitude "
                             "'-47@1.6100' is not a number"]


def test_a_garbled_waypoint_row_without_a_table_is_an_incomplete_echo_never_a_shorter_list():
    rows = list(ROWS)
    rows[3] = "1360107    behavior goto_list_6:    2 lon: -4701.6100   lat: 5158.6200x"
    lines = DIALOG + B_ARGS + rows
    got = parse(lines)
    [g] = got.goto_loaded
    assert not g.complete and len(g.waypoints) == 3
    assert any("3 of 4 waypoint rows read (missing 2)" in p for p in g.problems)
    echo_line = line_of(lines, "Reading b_args")
    assert [w.line for w in got.warnings] == [line_of(lines, "5158.6200x"), echo_line]
    assert got.warnings[1].message.startswith("goto_list echo of goto_l20.ma (goto_list_6) incomplete: ")


def test_a_row_lost_without_a_trace_is_caught_by_the_count():
    rows = [r for r in ROWS if "   1 lon:" not in r]
    got = parse(DIALOG, B_ARGS, rows, ["1360108    behavior yo_5: Reading b_args from yo20.ma"])
    [g] = got.goto_loaded
    assert not g.complete and "3 of 4 waypoint rows read (missing 1)" in g.problems
    [w] = got.warnings
    assert "incomplete" in w.message and w.line == len(DIALOG) + 1


def test_a_garbled_table_does_not_spoil_a_whole_file_echo():
    table = list(TABLE)
    table[6] = "   #1   5120.3?0  -4653.950               210164               254551"
    got = parse(DIALOG, B_ARGS, ROWS, PICK, table, AFTER)
    [g] = got.goto_loaded
    assert g.complete and g.waypoints_from == "file" and list(g.waypoints) == WAYPOINTS
    assert g.initial_wpt == 0
    [w] = got.warnings
    assert "print_waypoint_list() #1 latitude" in w.message


def test_a_table_that_disagrees_with_the_file_is_incomplete():
    table = list(TABLE)
    table[7] = "   #2   5158.620  -4711.610               220638               326031"   # a flipped digit
    got = parse(DIALOG, B_ARGS, ROWS, PICK, table, AFTER)
    [g] = got.goto_loaded
    assert not g.complete and "disagrees" in g.problems[0] and "#2" in g.problems[0]
    assert [w.line for w in got.warnings] == [len(DIALOG) + 1]


def test_a_pick_and_a_table_that_disagree_are_incomplete():
    table = [line.replace("initial_wpt = #0", "initial_wpt = #3") for line in TABLE]
    [g] = parse(DIALOG, B_ARGS, ROWS, PICK, table, AFTER).goto_loaded
    assert not g.complete and g.problems == ("pick_initial_wpt() chose #0, print_waypoint_list() says #3",)


def test_a_garbled_b_arg_is_incomplete():
    b_args = [line.replace("num_legs_to_run(nodim)=-2.000000", "num_legs_to_run(nodim)=-2.00#000")
              for line in B_ARGS]
    got = parse(DIALOG, b_args, ROWS, PICK, TABLE, AFTER)
    [g] = got.goto_loaded
    assert not g.complete and "num_legs_to_run" not in g.b_args
    assert len(got.warnings) == 2 and "b_arg num_legs_to_run" in got.warnings[0].message


def test_an_unreadable_num_waypoints_leaves_the_table_to_give_the_list_but_incomplete():
    b_args = [line for line in B_ARGS if "num_waypoints" not in line]
    [g] = parse(DIALOG, b_args, ROWS, PICK, TABLE, AFTER).goto_loaded
    assert not g.complete and g.problems == ("no num_waypoints b_arg read",)
    assert g.waypoints_from == "print_waypoint_list" and len(g.waypoints) == 4


def test_an_echo_whose_first_line_was_lost():
    got = parse(DIALOG, B_ARGS[1:], ROWS, PICK, TABLE, AFTER)
    [g] = got.goto_loaded
    assert not g.complete and g.file_name is None and len(g.waypoints) == 4
    assert "Reading b_args from" in g.problems[0]


def test_print_waypoint_list_without_the_b_arg_block():
    got = parse(DIALOG, PICK, TABLE, AFTER)
    [g] = got.goto_loaded
    assert (g.file_name, g.b_args, g.complete) == (None, {}, False)
    assert g.waypoints_from == "print_waypoint_list" and len(g.waypoints) == 4
    assert (g.behavior, g.initial_wpt, g.initial_wpt_how) == ("goto_list_6", 0, "CLOSEST")
    assert close(g.waypoints, WAYPOINTS, 0.0005 / 60)  # 3 decimals of minutes in the table
    [w] = got.warnings
    assert "an unknown file" in w.message


def test_a_goto_file_the_glider_could_not_open():
    lines = ["12.49    behavior goto_list_6: Reading b_args from goto_l20.ma",
             "12.50    ERROR behavior goto_list_6: beh_read_bargs_from_file(): Error opening c:/mafiles/goto_l20.ma",
             "12.51    behavior goto_list_6: STATE UnInited -> ERROR"]
    got = parse(DIALOG, lines)
    [g] = got.goto_loaded
    assert not g.complete and "the glider could not open c:/mafiles/goto_l20.ma" in g.problems
    assert g.mission_time_s == 12.49 and g.waypoints == ()


def test_a_log_cut_inside_a_row_does_not_read_the_number_cut_short():
    lines = DIALOG + B_ARGS + ROWS[:4] + ["1360107    behavior goto_list_6:    3 lon: -4740.4700   lat: 52"]
    got = parse(lines, end="")
    [g] = got.goto_loaded
    assert not g.complete and len(g.waypoints) == 3
    assert [w.message for w in got.warnings][0] == "line cut short at the end of the log: not read"
    assert got.warnings[0].line == len(lines)


# ---------------------------------------------------------------- SFMC's block

def test_a_block_cut_short_still_reports_what_it_read():
    got = parse(DIALOG, TRANSFER[:5])
    [t] = got.transfers
    assert t.sent and t.archived_as is None and not t.deleted and got.warnings == []


def test_a_garbled_block_start_keeps_the_files():
    transfer = [line if not line.startswith("<dockserver") else '<dockser#er command="!dockzr' for line in TRANSFER]
    [t] = parse(DIALOG, transfer).transfers
    assert t.command is None and t.sent and t.archived_as == "20220101T145129_goto_l20.ma"


def test_what_sfmc_could_not_do_is_said():
    transfer = [line.replace("< Sent", "< Failed").replace("20220101T145129_goto", "2022010xT145129_goto")
                for line in TRANSFER]
    got = parse(DIALOG, transfer)
    [t] = got.transfers
    assert not t.sent and t.status == "Failed"
    assert t.archived_as == "2022010xT145129_goto_l20.ma" and t.archived_at is None
    assert ["is not <YYYYMMDDTHHMMSS>_<name>" in w.message for w in got.warnings] == [True]


def test_an_archive_line_whose_sending_line_was_lost():
    transfer = [line for line in TRANSFER if not line.startswith("sending")]
    got = parse(DIALOG, transfer)
    [t] = got.transfers
    assert t.status is None and not t.sent and t.archived_as == "20220101T145129_goto_l20.ma"
    assert "with no `sending >goto_l20.ma<` line" in got.warnings[0].message


def test_nothing_queued_is_no_transfer():
    block = ['<dockserver command="!dockzr *.*">', "not found>*.*<",
             "[dockzr | dockszr] [?][-v N][-nosmartdir][-f rf | irid][-cd dir][-noremove] [-archive]",
             "</dockserver>"]
    got = parse(DIALOG, block)
    assert got.transfers == [] and got.warnings == []


# ---------------------------------------------------------------- properties

_LINES = DIALOG + TRANSFER + ECHO + [
    "MAFILES will be re-read.", "Connection Event: Carrier Detect lost.",
    "1360108    behavior yo_5: Reading b_args from yo20.ma", "1360108    behavior yo_5: start_when(enum)=2.000000",
    "12.50    ERROR behavior goto_list_6: beh_read_bargs_from_file(): Error opening c:/mafiles/goto_l20.ma",
    "not found>*.*<", ":OOD:digifin_mgr_ctrl:OUT OF DEADBAND: M_FIN:-0.0289 C_FIN:0.0000",
]
_NOISE = st.text(alphabet=st.sampled_from(list("0123456789 .:-#<>=()_lonatwpbehavior\t\x00\ufffd")), max_size=30)
_LINE = st.one_of(st.sampled_from(_LINES), _NOISE,
                  st.builds(lambda a, i, b: a[:i] + b + a[i + len(b):], st.sampled_from(_LINES),
                            st.integers(0, 90), _NOISE),
                  st.builds(lambda a, i: a[:i], st.sampled_from(_LINES), st.integers(0, 90)))
_EOL = st.sampled_from(["\r\n", "\n", "\r", ""])


def _records(parsed):
    """What a parser (or a whole-log parse) handed out, to compare the two."""
    return parsed.goto_loaded, parsed.transfers, parsed.warnings, parsed.surfacings


def _fed_in_pieces(data: bytes, cuts) -> DialogParser:
    """The parser after `data` arrived cut at `cuts` (a log growing between polls), finished."""
    parser = DialogParser(NAME)
    last = 0
    for c in sorted(min(c, len(data)) for c in cuts) + [len(data)]:
        parser.feed(data[last:c])
        last = c
    parser.finish()
    return parser


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(_LINE, _EOL), max_size=80), st.lists(st.integers(0, 8000), max_size=12))
def test_any_garbling_and_any_split_give_the_same_records_and_never_a_whole_looking_short_list(lines, cuts):
    data = "".join(line + eol for line, eol in lines).encode("utf-8")
    reference = parse_log_bytes(data, NAME)
    assert not [w for w in reference.warnings if "parser error" in w.message]
    parser = _fed_in_pieces(data, cuts)
    assert _records(parser) == _records(reference)
    warned = {(w.log_file, w.line) for w in reference.warnings if "incomplete" in w.message}
    for g in reference.goto_loaded:
        if g.complete:
            assert g.problems == () and g.file_name is not None
            assert len(g.waypoints) == g.arg("num_waypoints")
            assert g.initial_wpt is None or 0 <= g.initial_wpt < len(g.waypoints)
        else:
            assert g.problems and (NAME, g.line) in warned


@settings(max_examples=200, deadline=None)
@given(st.binary(max_size=4000), st.lists(st.integers(0, 4000), max_size=8))
def test_any_bytes_never_raise(data, cuts):
    parser = _fed_in_pieces(data, cuts)
    assert not [w for w in parser.warnings if "parser error" in w.message]


# Iridium's ways with a line: a character that is no digit, sign or point (those can make
# another valid number, which only the table's cross-check could catch), a lost line end
# (two lines run together), a lost line, the log cut mid-line.
_INSERT = st.sampled_from(list("@?~\x00#\ufffd") + [" "])


@st.composite
def _iridium(draw):
    lines = list(DIALOG + TRANSFER + ECHO)
    for _ in range(draw(st.integers(0, 4))):
        i = draw(st.integers(0, len(lines) - 1))
        how = draw(st.sampled_from(["char", "merge", "drop"]))
        if how == "char":
            at = draw(st.integers(0, len(lines[i])))
            lines[i] = lines[i][:at] + draw(_INSERT) + lines[i][at:]
        elif how == "merge" and i + 1 < len(lines):
            lines[i:i + 2] = [lines[i] + lines[i + 1]]
        elif how == "drop":
            del lines[i]
    data = ("\r\n".join(lines) + "\r\n").encode("utf-8")
    return data[:draw(st.integers(0, len(data)))] if draw(st.booleans()) else data


@settings(max_examples=400, deadline=None)
@given(_iridium(), st.lists(st.integers(0, 6000), max_size=6))
def test_a_garbled_echo_is_either_the_true_list_or_says_it_is_incomplete(data, cuts):
    reference = parse_log_bytes(data, NAME)
    parser = _fed_in_pieces(data, cuts)
    assert _records(parser) == _records(reference)
    true_b_args = parse(B_ARGS + ROWS).goto_loaded[0].b_args
    for g in reference.goto_loaded:
        if not g.complete:
            assert g.problems and any(w.line == g.line and "incomplete" in w.message for w in reference.warnings)
            continue
        # Whole-looking means true: the four waypoints (the table's to its 3 decimals), the
        # b_args as echoed (a b_arg line lost outright cannot be told from one the file
        # does not set), the pick.
        tol = 1e-12 if g.waypoints_from == "file" else 0.0005 / 60 + 1e-12
        assert close(g.waypoints, WAYPOINTS, tol)
        assert g.file_name == "goto_l20.ma" and g.behavior == "goto_list_6"
        assert all(true_b_args[name] == b for name, b in g.b_args.items())
        assert "num_waypoints" in g.b_args
        assert g.initial_wpt in (None, 0)
    for t in reference.transfers:
        if t.archived_at is not None:
            assert t.archived_at == datetime(2022, 1, 1, 14, 51, 29, tzinfo=UTC)
