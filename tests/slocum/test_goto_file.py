"""Goto files: the real SFMC files, every refusal, and round trips of what GENIoS writes."""
from __future__ import annotations

import dataclasses
import os
import re
from datetime import datetime, timedelta, timezone
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from engine.slocum.goto import (
    GOTO_FILE_NAME, MAX_WAYPOINTS, BArg, GotoFile, GotoFileError, GotoWaypoint,
    format_goto, make_goto, parse_goto, read_goto, write_goto,
)

# ------------------------------------------------------------------ the real files


def _assert_waypoints(goto: GotoFile, expected: list[tuple[float, float]]) -> None:
    assert [(w.lat, w.lon) for w in goto.waypoints] == [
        (pytest.approx(lat, abs=1e-9), pytest.approx(lon, abs=1e-9)) for lat, lon in expected
    ]


# From the rows of glyder_goto_l00_good.ma, lon first: `138.10  6244.05` is
# lat 62 deg 44.05', lon 1 deg 38.10'; `054.00` is 0 deg 54'.
NOSE_2025 = [
    (62 + 44.05 / 60, 1 + 38.10 / 60),
    (62.4, 0.9),
    (62 + 4.18 / 60, 1 + 26.06 / 60),
    (61 + 34.49 / 60, 2 + 17.01 / 60),
    (61.25, 2.75),
    (61.1, 3.6),
]


def test_sfmc_file_from_oregon_reads_its_waypoints(goto_files):
    goto = read_goto(goto_files / "sfmc-api-python_goto_l90.ma")
    _assert_waypoints(goto, [
        (44.655, -124.102),                        # -12406.12  4439.3
        (44.656, -(125 + 7.75 / 60)),              # -12507.75  4439.36
        (44 + 38.8 / 60, -124.837),                # -12450.22  4438.8
        (44 + 38.71 / 60, -(124 + 32.65 / 60)),    # -12432.65  4438.71
    ])
    assert goto.num_waypoints == 4
    assert goto.arg("num_legs_to_run") == -1
    assert goto.arg("initial_wpt") == -1
    assert goto.arg("list_when_wpt_dist") is None  # absent in this file: the glider's default
    assert goto.arg("list_when_wpt_dist", 10) == 10
    assert goto.header_comments == ("Written by SFMC on UTC: 2026-03-26T23:40:15.434929", "goto_l90.ma")
    assert goto.warnings == ()


def test_hand_edited_file_with_padding_tabs_and_comments(goto_files):
    goto = read_goto(goto_files / "glyder_goto_l00_good.ma")
    _assert_waypoints(goto, NOSE_2025)
    assert [w.comment for w in goto.waypoints][2:] == [
        "guide 1 to wpt 2", "guide 2 to wpt 2", "MAIN wpt 2 enter channel", "MAIN wpt 3 inside channel",
    ]
    dist = [b for b in goto.b_args if b.name == "list_when_wpt_dist"][0]
    assert (dist.unit, dist.value) == ("m", 100)
    # the indented comment line under it continues its comment
    assert dist.comment == "! min = 10.0\nused if list_stop_when == 7"
    assert goto.arg("start_when") == 0 and goto.arg("list_stop_when") == 7
    assert goto.warnings == ()


def test_short_file_is_refused_naming_its_line(goto_files):
    path = goto_files / "glyder_goto_l00_short.ma"
    with pytest.raises(GotoFileError) as caught:
        read_goto(path)
    message = str(caught.value)
    assert message.startswith(f"{path}:20: ")  # line 20 is <end:waypoints>, after 4 rows
    assert "4 waypoint rows" in message and "says 6" in message and "line 11" in message
    assert "\n" not in message


def test_long_file_is_read_with_a_warning_and_without_the_extra_row(goto_files):
    path = goto_files / "glyder_goto_l00_long.ma"
    goto = read_goto(path)
    _assert_waypoints(goto, NOSE_2025)  # `436.00 6116.00 # Extra waypoint` is not among them
    assert len(goto.warnings) == 1
    assert goto.warnings[0].startswith(f"{path}:22: ")
    assert "beyond num_waypoints 6" in goto.warnings[0]


@pytest.mark.parametrize("name", ["glyder_goto_l00_good.ma", "glyder_goto_l00_long.ma",
                                  "sfmc-api-python_goto_l90.ma"])
def test_real_files_survive_our_writer(goto_files, name):
    goto = read_goto(goto_files / name)
    text = format_goto(goto)
    assert parse_goto(text) == goto
    assert format_goto(parse_goto(text)) == text


def test_every_truncation_of_the_real_files_parses_or_is_refused(goto_files):
    for path in sorted(goto_files.glob("*.ma")):
        text = path.read_text()
        for end in range(len(text) + 1):
            try:
                parse_goto(text[:end], source="cut")
            except GotoFileError as exc:
                assert str(exc).startswith("cut:") and "\n" not in str(exc)


# ------------------------------------------------------------------ refusals

GOOD = """\
behavior_name=goto_list
# Written by SFMC on UTC: 2026-03-26T23:40:15.434929
<start:b_arg>
\tb_arg: num_legs_to_run(nodim) -1
\tb_arg: start_when(enum) 0 # BAW_IMMEDIATELY
\tb_arg: list_stop_when(enum) 7
\tb_arg: initial_wpt(enum) -2
\tb_arg: num_waypoints(nodim) 2
\tb_arg: list_when_wpt_dist(m) 100
<end:b_arg>
<start:waypoints>
-12406.12\t4439.3
-12507.75\t4439.36
<end:waypoints>
"""
GOOD_LINES = GOOD.splitlines()


def _with(line_number: int, new: str | None) -> str:
    """GOOD with line `line_number` (1-based) replaced by `new`, or removed if None."""
    lines = list(GOOD_LINES)
    if new is None:
        del lines[line_number - 1]
    else:
        lines[line_number - 1] = new
    return "\n".join(lines) + "\n"


def test_the_template_is_good():
    goto = parse_goto(GOOD)
    _assert_waypoints(goto, [(44.655, -124.102), (44.656, -(125 + 7.75 / 60))])


@pytest.mark.parametrize("text, line, words", [
    (_with(8, "\tb_arg: num_waypoints(nodim) 3"), 14, "2 waypoint rows but num_waypoints (line 8) says 3"),
    (_with(8, "\tb_arg: num_waypoints(nodim) 0"), 8, "num_waypoints 0 is outside 1..8"),
    (_with(8, "\tb_arg: num_waypoints(nodim) 9"), 8, "num_waypoints 9 is outside 1..8"),
    (_with(8, "\tb_arg: num_waypoints(nodim) 1.5"), 8, "whole number"),
    (_with(8, None), 9, "no num_waypoints"),
    (_with(4, "\tb_arg: num_legs_to_run(nodim) 0"), 4, "num_legs_to_run 0 is illegal"),
    (_with(4, "\tb_arg: num_legs_to_run(nodim) -3"), 4, "num_legs_to_run -3 is illegal"),
    (_with(7, "\tb_arg: initial_wpt(enum) 2"), 7, "initial_wpt 2"),
    (_with(9, "\tb_arg: list_when_wpt_dist(m) 5"), 9, "below the firmware minimum of 10 m"),
    (_with(9, "\tb_arg: list_when_wpt_dist(m) abc"), 9, "'abc' is not a finite number"),
    (_with(9, "\tb_arg: list_when_wpt_dist(m) nan"), 9, "not a finite number"),
    (_with(9, "\tb_arg: list_when_wpt_dist(m) 1e999"), 9, "not a finite number"),
    (_with(9, "\tb_arg: list_when_wpt_dist 100"), 9, "is not 'b_arg: name(unit) value'"),
    (_with(9, "\tb_arg: initial_wpt(enum) 0"), 9, "initial_wpt given twice (first on line 7)"),
    (_with(12, "-12406.12\t4460.0"), 12, "60.0000 minutes"),
    (_with(12, "-12475.5\t4439.3"), 12, "longitude -12475.5"),
    (_with(12, "-12406.12\t9100.0"), 12, "latitude 9100.0"),
    (_with(12, "-18100.0\t4439.3"), 12, "longitude -18100.0"),
    (_with(12, "-12406.12\t44x39.3"), 12, "latitude '44x39.3' is not a DDMM number"),
    (_with(12, "nan\t4439.3"), 12, "longitude 'nan' is not a DDMM number"),
    (_with(12, "-1.2e4\t4439.3"), 12, "not a DDMM number"),
    (_with(12, "-12406.12"), 12, "is not 'lon lat' (longitude first)"),
    (_with(12, "-12406.12 4439.3 12.0"), 12, "is not 'lon lat'"),
    (_with(1, "behavior_name=yo_list"), 1, "behavior 'yo_list' is not goto_list"),
    (_with(1, None), 1, "no behavior_name=goto_list line"),
    (_with(2, "behavior_name=goto_list"), 2, "a second behavior_name line"),
    (_with(2, "mission: x.mi"), 2, "unexpected line"),
    (_with(3, None), 3, "b_arg line before <start:b_arg> (missing <start:b_arg>)"),
    (_with(10, None), 10, "<start:waypoints> where <end:b_arg> was expected"),
    (_with(11, None), 11, "waypoint row before <start:waypoints> (missing <start:waypoints>)"),
    (_with(11, "junk"), 11, "unexpected line 'junk' between <end:b_arg> and <start:waypoints>"),
    (_with(14, None), 13, "file ends without <end:waypoints>"),
    (GOOD + "<start:b_arg>\n", 15, "after <end:waypoints>"),
    (GOOD + "-12406.12\t4439.3\n", 15, "unexpected line"),
    ("", 1, "file ends without <start:b_arg>"),
    # Where another reader would see other lines or fields than this parser does.
    (_with(12, "-12406.12\t4439.3 # first\r-7000.0\t2000.0"), 12, "character '\\r' inside the line"),
    (GOOD.replace("\n", "\r"), 1, "character '\\r' inside the line"),
    (_with(12, "-12406.12\t4439.3 # \u2028-7000.0\t2000.0"), 12, "character '\\u2028' inside the line"),
    (_with(12, "-12406.12\x0b4439.3"), 12, "character '\\x0b' inside the line"),
    (_with(12, "-12406.12\x1c4439.3"), 12, "character '\\x1c' inside the line"),
    (_with(12, "-12406.12\u00a04439.3"), 12, "character '\\xa0' outside a comment"),
    (_with(12, "\u3000-12406.12\t4439.3"), 12, "character '\\u3000' outside a comment"),
    (_with(8, "\tb_arg: num_waypoints(nodim)\u20032"), 8, "character '\\u2003' outside a comment"),
])
def test_refusals_name_the_line(text, line, words):
    with pytest.raises(GotoFileError) as caught:
        parse_goto(text, source="goto_l10.ma")
    message = str(caught.value)
    assert message.startswith(f"goto_l10.ma:{line}: "), message
    assert words in message, message
    assert "\n" not in message
    assert caught.value.line == line


# ------------------------------------------------------------------ tolerated variants


def test_capitals_crlf_bom_spaces_and_comments_are_read():
    text = (
        "\ufeff" + GOOD.replace("behavior_name=goto_list", "Behavior_name = Goto_list")
        .replace("-12406.12\t4439.3", "  -12406.12      4439.3   # first, spaces")
        .replace("<start:waypoints>\n", "<start:waypoints>\n# a whole-line comment\n\n")
        .replace("\n", "\r\n")
    )
    goto = parse_goto(text)
    assert goto.behavior_name == "Goto_list"
    _assert_waypoints(goto, [(44.655, -124.102), (44.656, -(125 + 7.75 / 60))])
    assert goto.waypoints[0].comment == "first, spaces"
    assert parse_goto(format_goto(goto)) == goto


def test_unknown_b_arg_is_kept_with_a_warning():
    goto = parse_goto(_with(9, "\tb_arg: list_when_wpt_dsit(m) 100"), source="g.ma")
    assert goto.arg("list_when_wpt_dsit") == 100
    assert goto.warnings == ("g.ma:9: b_arg list_when_wpt_dsit is not a goto_list argument",)


def test_warnings_do_not_affect_equality():
    goto = parse_goto(GOOD)
    assert dataclasses.replace(goto, warnings=("x",)) == goto


def test_non_utf8_file_is_refused_naming_the_line(tmp_path):
    path = tmp_path / GOTO_FILE_NAME
    path.write_bytes(GOOD.encode().replace(b"-12507.75", b"-125\xff07.75"))
    with pytest.raises(GotoFileError, match="^" + re.escape(f"{path}:13: ")):
        read_goto(path)


# ------------------------------------------------------------------ writing


def test_rounding_carries_into_the_degrees():
    text = format_goto(make_goto([(44.9999999, -124.9999999)]))
    assert "-12500.0000\t4500.0000\n" in text
    assert "4460" not in text and "12460" not in text


def test_written_layout_is_sfmcs():
    when = datetime(2026, 3, 26, 18, 40, 15, 434929, tzinfo=timezone(timedelta(hours=-5)))
    goto = make_goto([(44.655, -124.102), (-33.5, 151.25)], num_legs_to_run=-2, initial_wpt=-1,
                     list_when_wpt_dist_m=50, comment="plan 7", written_at=when)
    assert format_goto(goto).splitlines() == [
        "behavior_name=goto_list",
        "# Written by GENIoS on UTC: 2026-03-26T23:40:15.434929",
        "# plan 7",
        "",
        "<start:b_arg>",
        "\tb_arg: num_legs_to_run(nodim) -2",
        "\tb_arg: start_when(enum) 0 # BAW_IMMEDIATELY",
        "\tb_arg: list_stop_when(enum) 7 # BAW_WHEN_WPT_DIST",
        "\tb_arg: initial_wpt(enum) -1 # One after last achieved",
        "\tb_arg: num_waypoints(nodim) 2",
        "\tb_arg: list_when_wpt_dist(m) 50",
        "<end:b_arg>",
        "<start:waypoints>",
        "-12406.1200\t4439.3000",
        "15115.0000\t-3330.0000",
        "<end:waypoints>",
    ]


@pytest.mark.parametrize("kwargs, words", [
    (dict(waypoints=[]), "0 waypoints"),
    (dict(waypoints=[(1.0, 1.0)] * (MAX_WAYPOINTS + 1)), "9 waypoints"),
    (dict(waypoints=[(1.0, 1.0), (91.0, 1.0)]), "waypoint 2: latitude 91.0"),
    (dict(waypoints=[(1.0, 181.0)]), "waypoint 1: longitude 181.0"),
    (dict(waypoints=[(float("nan"), 1.0)]), "waypoint 1: latitude nan"),
    (dict(waypoints=[(1.0, 1.0)], num_legs_to_run=0), "num_legs_to_run 0 is illegal"),
    (dict(waypoints=[(1.0, 1.0)], initial_wpt=1), "initial_wpt 1"),
    (dict(waypoints=[(1.0, 1.0)], list_when_wpt_dist_m=9.5), "below the firmware minimum"),
    (dict(waypoints=[(1.0, 1.0)], list_when_wpt_dist_m=float("inf")), "not a finite number"),
    (dict(waypoints=[(1.0, 1.0)], written_at=datetime(2026, 1, 1)), "timezone-aware"),
    (dict(waypoints=[(1.0, 1.0)], comment="tab\there"), "printable ASCII"),
])
def test_make_goto_refuses_what_the_glider_must_not_get(kwargs, words):
    with pytest.raises(ValueError, match=words.replace("(", r"\(")):
        make_goto(**kwargs)


def test_format_refuses_a_num_waypoints_that_disagrees():
    goto = make_goto([(1.0, 1.0), (2.0, 2.0)])
    with pytest.raises(ValueError, match="does not match 1 waypoints"):
        format_goto(dataclasses.replace(goto, waypoints=goto.waypoints[:1]))


def test_write_goto_replaces_the_file_atomically(tmp_path):
    path = tmp_path / GOTO_FILE_NAME
    path.write_text("old plan\n")
    goto = make_goto([(61.25, 2.75), (61.1, 3.6)], initial_wpt=-2)
    assert write_goto(path, goto) == path
    assert read_goto(path) == goto
    assert os.listdir(tmp_path) == [GOTO_FILE_NAME]  # no temp file left behind
    assert path.stat().st_mode & 0o777 == 0o644


def test_write_goto_stages_where_it_is_told(tmp_path):
    stage = tmp_path / "stage"
    stage.mkdir()
    goto = make_goto([(61.25, 2.75)])
    write_goto(tmp_path / GOTO_FILE_NAME, goto, staging_dir=stage)
    assert read_goto(tmp_path / GOTO_FILE_NAME) == goto and os.listdir(stage) == []


def test_write_goto_leaves_the_old_file_when_formatting_fails(tmp_path):
    path = tmp_path / GOTO_FILE_NAME
    path.write_text("old plan\n")
    bad = GotoFile(b_args=(BArg("num_waypoints", "nodim", 1),), waypoints=(GotoWaypoint(float("nan"), 0.0),))
    with pytest.raises(ValueError):
        write_goto(path, bad)
    assert path.read_text() == "old plan\n"
    assert os.listdir(tmp_path) == [GOTO_FILE_NAME]


# ------------------------------------------------------------------ properties

latitudes = st.floats(min_value=-90, max_value=90, allow_nan=False)
longitudes = st.floats(min_value=-180, max_value=180, allow_nan=False)


@st.composite
def goto_args(draw):
    points = draw(st.lists(st.tuples(latitudes, longitudes), min_size=1, max_size=MAX_WAYPOINTS))
    return points, dict(
        num_legs_to_run=draw(st.sampled_from([-2, -1]) | st.integers(1, 10_000)),
        initial_wpt=draw(st.integers(-2, len(points) - 1)),
        list_when_wpt_dist_m=draw(st.integers(10, 5000) | st.floats(10, 1e6, allow_nan=False)),
        start_when=draw(st.integers(0, 8)),
        list_stop_when=draw(st.integers(0, 8)),
        comment=draw(st.none() | st.text(st.characters(min_codepoint=32, max_codepoint=126), max_size=40)),
        written_at=draw(st.none() | st.datetimes(timezones=st.just(timezone.utc))),
    )


@settings(max_examples=300, deadline=None)
@given(goto_args())
def test_what_we_write_reads_back_exactly(case):
    points, kwargs = case
    goto = make_goto(points, **kwargs)
    text = format_goto(goto)
    assert parse_goto(text) == goto
    assert parse_goto(text).warnings == ()
    assert format_goto(parse_goto(text)) == text
    for (lat, lon), wpt in zip(points, goto.waypoints):  # quantised by at most half a 0.0001'
        assert abs(wpt.lat - lat) <= 0.5e-4 / 60 + 1e-12
        assert abs(wpt.lon - lon) <= 0.5e-4 / 60 + 1e-12


LINE_BREAKS = "\n\r\x0b\x0c\x1c\x1d\x1e\x85\u2028\u2029"  # what str.splitlines() breaks at
one_line = st.text(st.characters(blacklist_categories=("Cs",), blacklist_characters=LINE_BREAKS),
                   max_size=20).map(str.strip)


@settings(max_examples=150, deadline=None)
@given(goto_args(), st.data())
def test_comments_anywhere_survive_the_round_trip(case, data):
    points, kwargs = case
    goto = make_goto(points, **kwargs)
    goto = dataclasses.replace(
        goto,
        header_comments=tuple(data.draw(st.lists(one_line, max_size=3))),
        b_args=tuple(dataclasses.replace(b, comment="\n".join(data.draw(st.lists(one_line, max_size=3))))
                     for b in goto.b_args),
        waypoints=tuple(dataclasses.replace(w, comment=data.draw(one_line)) for w in goto.waypoints),
    )
    assert parse_goto(format_goto(goto)) == goto


@pytest.mark.parametrize("brk", list(LINE_BREAKS))
def test_format_refuses_a_comment_another_reader_would_split(brk):
    goto = make_goto([(44.655, -124.102)])
    with pytest.raises(ValueError, match="must be one line"):
        format_goto(dataclasses.replace(goto, waypoints=(dataclasses.replace(
            goto.waypoints[0], comment=f"a{brk}-7000.0000 2000.0000"),)))


GOOD_VOCABULARY = GOOD_LINES + ["", "# x", "\tb_arg: num_waypoints(nodim) 7", "138.10  6244.05 # c",
                                "054.00\t6224.00", "-0 -0", "9000 18000", "1e308", "\r", "\ufeff"]


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.text() | st.lists(st.sampled_from(GOOD_VOCABULARY) | st.text(max_size=12), max_size=25)
       .map("\n".join))
def test_parse_never_raises_anything_but_goto_file_error(text):
    try:
        goto = parse_goto(text, source="fuzz")
    except GotoFileError as exc:
        assert str(exc).startswith("fuzz:") and "\n" not in str(exc)
    else:
        assert 1 <= goto.num_waypoints <= MAX_WAYPOINTS
        assert all(abs(w.lat) <= 90 and abs(w.lon) <= 180 for w in goto.waypoints)
