"""What the glider prints after its sensor block: device trouble counts and the abort history.

The real unit_1033 logs print `devices:(t/m/s) errs: ... warn: ... odd: ...` and
`ABORT HISTORY: total since reset: 0` after every dialog; a glider that aborted prints
the last abort's cause, details, time, segment and mission on further `ABORT HISTORY:`
lines (the shape Teledyne's manuals and pilots' tools show). Both belong to the
surfacing of the dialog they follow.
"""
from __future__ import annotations

import json
from datetime import datetime, timezone

from hypothesis import given, strategies as st

from engine.slocum import dialog_lines as dl
from engine.slocum.dialog import parse_log_bytes, parse_log_files, surfacing_to_json
from tests.slocum.test_dialog_parser import dialog, encode, line_of, log_lines, only, parse

UTC = timezone.utc
ABORT_BLOCK = [
    "ABORT HISTORY: total since reset: 2",
    "ABORT HISTORY: last abort cause: MS_ABORT_OVERDEPTH",
    "ABORT HISTORY: last abort details: behavior abend: overdepth(m) 32.1 > 30",
    "ABORT HISTORY: last abort time: 2023-03-13T12:41:07",
    "ABORT HISTORY: last abort segment: usf-sam-2023-072-0-4 (0072.0004)",
    "ABORT HISTORY: last abort mission: GRAYS.MI",
]


def aborted_dialog(block=ABORT_BLOCK, devices="devices:(t/m/s) errs:   1/   1/   1 warn:   3/   2/   0 odd:   9/   4/   1",
                   **kw) -> list[str]:
    lines = dialog(**kw)
    at = lines.index("ABORT HISTORY: total since reset: 0")
    lines[at - 1] = devices
    return lines[:at] + list(block) + lines[at + 1:]


def test_the_real_logs_give_device_counts_and_no_abort(dialog_logs):
    paths = sorted(dialog_logs.glob("unit_1033_*.log"))
    first, second = parse_log_files(paths).surfacings
    # devices:(t/m/s) errs:   0/   0/   0 warn:  34/   6/   1 odd: 277/  72/   4   (first log)
    assert first.devices.errors == (0, 0, 0)
    assert first.devices.warnings == (34, 6, 1)
    assert first.devices.oddities == (277, 72, 4)
    # devices:(t/m/s) errs:   0/   0/   0 warn:  34/   6/   0 odd: 281/  76/   4   (second log)
    assert second.devices.warnings == (34, 6, 0) and second.devices.oddities == (281, 76, 4)
    for s in (first, second):
        assert s.abort_history.total == 0 and s.abort_history.cause is None
    assert not [w for w in parse_log_files(paths).warnings if "devices" in w.message or "ABORT" in w.message]


def test_an_abort_block_gives_cause_details_time_segment_and_mission():
    s = only(parse(log_lines(aborted_dialog())))
    h = s.abort_history
    assert h.total == 2 and h.cause == "MS_ABORT_OVERDEPTH"
    assert h.details == "behavior abend: overdepth(m) 32.1 > 30"
    assert h.time == datetime(2023, 3, 13, 12, 41, 7, tzinfo=UTC)
    assert (h.segment, h.mission) == ("usf-sam-2023-072-0-4 (0072.0004)", "GRAYS.MI")
    assert s.devices.errors == (1, 1, 1)


def test_the_old_compact_abort_time_and_blank_details():
    block = ["ABORT HISTORY: total since reset: 3", "ABORT HISTORY: last abort cause: MS_NOINPUT",
             "ABORT HISTORY: last abort details:", "ABORT HISTORY: last abort time: 20050322T14:27:37"]
    h = only(parse(log_lines(aborted_dialog(block)))).abort_history
    assert h.total == 3 and h.cause == "MS_NOINPUT" and h.details is None
    assert h.time == datetime(2005, 3, 22, 14, 27, 37, tzinfo=UTC)


def test_repeated_dialogs_keep_the_block_until_it_is_printed_again():
    lines = log_lines(aborted_dialog(), aborted_dialog(header=False, curr="Mon Mar 13 14:06:09 2023", age="90.500"))
    s = only(parse(lines))
    assert s.dialogs == 2 and s.abort_history.cause == "MS_ABORT_OVERDEPTH"
    # Cut just after the second dialog's total line: the first dialog's cause still stands.
    second_total = line_of(lines, "total since reset: 2", line_of(lines, "Vehicle Name", 5))
    cut = parse_log_bytes(encode(lines[:second_total]), "usf-sam_20230313T140530_network_net_0.log")
    assert only(cut).abort_history.cause == "MS_ABORT_OVERDEPTH"


def test_a_later_dialog_with_a_new_abort_replaces_the_block():
    block = ["ABORT HISTORY: total since reset: 3", "ABORT HISTORY: last abort cause: MS_ABORT_LEAK"]
    lines = log_lines(aborted_dialog(), aborted_dialog(block, header=False, curr="Mon Mar 13 14:06:09 2023",
                                                       age="90.500"))
    h = only(parse(lines)).abort_history
    assert (h.total, h.cause, h.details) == (3, "MS_ABORT_LEAK", None)


def test_garbled_lines_are_skipped_with_a_warning_naming_the_line():
    lines = aborted_dialog(devices="devices:(t/m/s) errs:   1/   x/   1 warn:   3/   2/   0 odd:   9/   4/   1")
    lines[lines.index("ABORT HISTORY: last abort time: 2023-03-13T12:41:07")] = \
        "ABORT HISTORY: last abort time: 2023-13-13T12:41:07"
    lines.insert(lines.index("ABORT HISTORY: last abort cause: MS_ABORT_OVERDEPTH"), "ABORT HISTORY: tot@l since")
    got = parse(log_lines(lines))
    s = only(got)
    assert s.devices is None                  # the dialog's only devices: line was garbled
    assert s.abort_history.total == 2 and s.abort_history.time is None and s.abort_history.cause
    messages = {w.line: w.message for w in got.warnings}
    full = log_lines(lines)
    assert messages[line_of(full, "devices:")] == "unreadable devices: line"
    assert messages[line_of(full, "tot@l")] == "unreadable ABORT HISTORY line"
    assert "is not a time" in messages[line_of(full, "2023-13-13")]


def test_lines_before_any_fix_are_ignored_quietly():
    got = parse(["devices:(t/m/s) errs:   0/   0/   0 warn:   0/   0/   0 odd:   0/   0/   0",
                 "ABORT HISTORY: total since reset: 4"] + log_lines(dialog()))
    assert only(got).abort_history.total == 0 and not got.warnings


def test_json_carries_devices_and_abort_history():
    j = json.loads(json.dumps(surfacing_to_json(only(parse(log_lines(aborted_dialog()))))))
    assert j["devices"] == {"errors": [1, 1, 1], "warnings": [3, 2, 0], "oddities": [9, 4, 1]}
    assert j["abort_history"] == {"total": 2, "cause": "MS_ABORT_OVERDEPTH",
                                  "details": "behavior abend: overdepth(m) 32.1 > 30",
                                  "time": "2023-03-13T12:41:07Z", "segment": "usf-sam-2023-072-0-4 (0072.0004)",
                                  "mission": "GRAYS.MI"}
    plain = json.loads(json.dumps(surfacing_to_json(only(parse(log_lines(dialog(header=True)))))))
    assert plain["abort_history"]["total"] == 0 and plain["devices"]["errors"] == [0, 0, 0]


_COUNT = st.integers(0, 10 ** 7)


@given(st.lists(_COUNT, min_size=9, max_size=9), st.sampled_from([" ", "   ", "\t"]))
def test_devices_counts_round_trip_in_the_firmware_layout(n, gap):
    text = (f"devices:(t/m/s) errs:{gap}{n[0]:4d}/{n[1]:4d}/{n[2]:4d} warn:{gap}{n[3]:4d}/{n[4]:4d}/{n[5]:4d}"
            f" odd:{gap}{n[6]:4d}/{n[7]:4d}/{n[8]:4d}")
    assert dl.parse_devices(text) == (tuple(n[0:3]), tuple(n[3:6]), tuple(n[6:9]))


@given(st.text(max_size=60))
def test_abort_history_lines_never_raise_anything_but_garbled(tail):
    for head in ("ABORT HISTORY: ", "ABORT HISTORY: last abort time: ", "ABORT HISTORY: total since reset: "):
        try:
            field, _ = dl.parse_abort_history(head + tail)
        except dl.GarbledLine:
            continue
        assert field in ("total", "cause", "details", "time", "segment", "mission")
