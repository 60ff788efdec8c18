"""`genios goto read|write` as a pilot runs it."""
from __future__ import annotations

import json
import os

import pytest

from engine.cli import main
from engine.slocum.goto import GOTO_FILE_NAME, parse_goto, read_goto


def test_read_json_gives_decimal_degrees(goto_files, capsys):
    assert main(["goto", "read", str(goto_files / "sfmc-api-python_goto_l90.ma"), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["b_args"] == {"num_legs_to_run": -1, "start_when": 0, "list_stop_when": 7,
                             "initial_wpt": -1, "num_waypoints": 4}
    first = out["waypoints"][0]
    assert (first["lat"], first["lon"]) == (pytest.approx(44.655), pytest.approx(-124.102))  # -12406.12 4439.3
    assert len(out["waypoints"]) == 4
    assert out["warnings"] == []


def test_read_json_lists_the_ignored_row(goto_files, capsys):
    assert main(["goto", "read", "--json", str(goto_files / "glyder_goto_l00_long.ma")]) == 0
    out = json.loads(capsys.readouterr().out)
    assert len(out["waypoints"]) == 6
    assert out["waypoints"][1] == {"lat": pytest.approx(62.4), "lon": pytest.approx(0.9)}  # 054.00 6224.00
    assert len(out["warnings"]) == 1 and ":22: " in out["warnings"][0]


def test_read_listing_numbers_waypoints_in_decimal_and_ddmm(goto_files, capsys):
    assert main(["goto", "read", str(goto_files / "glyder_goto_l00_good.ma")]) == 0
    out = capsys.readouterr().out
    rows = [line.split() for line in out.splitlines() if line.strip().startswith(("1 (0)", "6 (5)"))]
    assert rows[0][:4] == ["1", "(0)", "62.734167", "1.635000"]
    assert rows[0][5:7] == ["138.1000", "6244.0500"]
    assert rows[1][:4] == ["6", "(5)", "61.100000", "3.600000"]
    assert "MAIN wpt 3 inside channel" in out


def test_read_refuses_the_short_file_in_one_line(goto_files, capsys):
    path = goto_files / "glyder_goto_l00_short.ma"
    assert main(["goto", "read", str(path)]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    lines = captured.err.splitlines()
    assert len(lines) == 1
    assert f"{path}:20: 4 waypoint rows but num_waypoints (line 11) says 6" in lines[0]


def test_read_missing_file_is_one_line(tmp_path, capsys):
    assert main(["goto", "read", str(tmp_path / "nope.ma")]) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1 and "nope.ma" in err


def test_write_prints_a_file_that_reads_back(capsys):
    assert main(["goto", "write", "--waypoint", "44.655,-124.102", "--waypoint=-33.5,151.25",
                 "--legs", "-2", "--initial-wpt", "-1", "--radius-m", "50", "--comment", "test plan"]) == 0
    text = capsys.readouterr().out
    goto = parse_goto(text)
    assert [(w.lat, w.lon) for w in goto.waypoints] == [(pytest.approx(44.655), pytest.approx(-124.102)),
                                                        (-33.5, 151.25)]
    assert goto.arg("num_legs_to_run") == -2
    assert goto.arg("initial_wpt") == -1
    assert goto.arg("list_when_wpt_dist") == 50
    assert goto.arg("num_waypoints") == 2
    assert "-12406.1200\t4439.3000\n" in text  # longitude first
    assert goto.header_comments[0].startswith("Written by GENIoS on UTC: 20")
    assert goto.header_comments[1] == "test plan"


def test_write_to_a_file(tmp_path, capsys):
    path = tmp_path / GOTO_FILE_NAME
    path.write_text("the previous plan\n")
    assert main(["goto", "write", "--waypoint", "61.25,2.75", "-o", str(path)]) == 0
    assert capsys.readouterr().out == ""
    goto = read_goto(path)
    assert [(w.lat, w.lon) for w in goto.waypoints] == [(61.25, 2.75)]
    assert goto.arg("initial_wpt") == 0 and goto.arg("num_legs_to_run") == -1
    assert goto.arg("list_when_wpt_dist") == 100
    assert os.listdir(tmp_path) == [GOTO_FILE_NAME]


@pytest.mark.parametrize("args, words", [
    (["--waypoint", "44.6"], "'44.6' is not LAT,LON"),
    (["--waypoint", "44.6,north"], "'44.6,north' is not LAT,LON"),
    (["--waypoint", "1,2,3"], "is not LAT,LON"),
    (["--waypoint", "91,2"], "waypoint 1: latitude 91.0"),
    (["--waypoint", "1,2", "--waypoint", "1,nan"], "waypoint 2: longitude nan"),
    (["--waypoint", "1,2"] * 9, "9 waypoints"),
    (["--waypoint", "1,2", "--radius-m", "9.9"], "--radius-m: 9.9 must be at least 10"),
    (["--waypoint", "1,2", "--radius-m", "nan"], "--radius-m: 'nan' is not a finite number"),
    (["--waypoint", "-33.5"], "--waypoint '-33.5' is not LAT,LON"),
    (["--waypoint", "1,2", "--legs", "0"], "num_legs_to_run 0 is illegal"),
    (["--waypoint", "1,2", "--initial-wpt", "3"], "initial_wpt 3"),
])
def test_write_refusals_are_one_line(args, words, tmp_path, capsys):
    path = tmp_path / GOTO_FILE_NAME
    assert main(["goto", "write", *args, "-o", str(path)]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    lines = captured.err.splitlines()
    assert len(lines) == 1 and words in lines[0], captured.err
    assert not path.exists()


def test_write_into_to_glider_never_stages_there(tmp_path, monkeypatch):
    # The dockserver sends whatever is in to-glider during a surfacing, partial files included.
    from pathlib import Path

    to_glider = tmp_path / "unit_1033" / "to-glider"
    to_glider.mkdir(parents=True)
    seen = []
    real_replace = os.replace

    def spy(src, dst):
        seen.append((Path(src).parent.resolve(), sorted(os.listdir(to_glider))))
        return real_replace(src, dst)

    monkeypatch.setattr(os, "replace", spy)
    for _ in range(2):  # a new file, then replacing it
        assert main(["goto", "write", "--waypoint", "61.25,2.75", "-o", str(to_glider / GOTO_FILE_NAME)]) == 0
    staging = (tmp_path / "unit_1033" / ".genios-staging").resolve()
    assert seen == [(staging, []), (staging, [GOTO_FILE_NAME])]
    assert os.listdir(to_glider) == [GOTO_FILE_NAME] and read_goto(to_glider / GOTO_FILE_NAME).waypoints
    assert os.listdir(tmp_path / "unit_1033" / ".genios-staging") == []


@pytest.mark.parametrize("kind", ["symlink", "fifo", "folder", "device"])
def test_write_never_replaces_something_that_is_not_a_file(tmp_path, capsys, kind):
    target = tmp_path / GOTO_FILE_NAME
    real = tmp_path / "elsewhere.ma"
    real.write_text("keep me\n")
    if kind == "symlink":
        target.symlink_to(real)
    elif kind == "fifo":
        os.mkfifo(target)
    elif kind == "folder":
        target.mkdir()
    else:
        target = type(tmp_path)("/dev/null")
    assert main(["goto", "write", "--waypoint", "61.25,2.75", "-o", str(target)]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and "refusing to replace it" in err[0]
    assert real.read_text() == "keep me\n"
    if kind == "symlink":
        assert target.is_symlink()
