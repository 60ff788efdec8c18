"""One word for how a glider's waypoints are planned, `planner: naive | track | astar`, and the old spellings still read.

A file written for an older GENIoS (the glider's `controller: genios|naive`), a pilot's script
(`genios simulate --controller naive`) and a journal whose plans say "genios" keep working; what
is old is said in one line naming where it is and what it is now.
"""
from __future__ import annotations

import json
import sqlite3
from datetime import datetime, timezone
from pathlib import Path

import pytest

from engine.config import load_config
from engine.errors import ConfigError
from engine.control.snapshot import build_snapshot
from engine.journal.store import Journal
from genios_tui.render.panes import status_rows
from tests.in_process import genios
from tests_paths import CONFIG_DIR

MOORING = CONFIG_DIR / "sim-grays-reef-mooring.yaml"
LINE = CONFIG_DIR / "sim-grays-reef-line.yaml"
OLD_JOURNAL = Path(__file__).parent / "data" / "journal_before_planner.sql"
SHIPPED_MISSION = ", radius_m: 500, planner: track}"


def _written(tmp_path: Path, mission_end: str, extra: str | None) -> tuple[Path, int]:
    """The shipped mooring with its mission's end and a line after the mission; (file, the mission's line + 1)."""
    text = (MOORING.read_text().replace("../state/sim-grays-reef-mooring", str(tmp_path / "state"))
            .replace("../state/demo-ocean", str(MOORING.parent.parent / "state" / "demo-ocean")))  # shared, made once
    assert text.count(SHIPPED_MISSION) == 1
    text = text.replace(SHIPPED_MISSION, mission_end + ("\n    " + extra if extra else ""))
    path = tmp_path / "old.yaml"
    path.write_text(text)
    return path, next(i for i, x in enumerate(text.splitlines()) if x.startswith("    mission: {")) + 2


@pytest.mark.parametrize("mission_end, old, planner, advice", [
    ("}", "naive", "naive", "write mission.planner: naive instead"),
    ("}", "genios", "track", "remove it (track is the default)"),
    (", planner: astar}", "genios", "astar", "remove it (mission.planner already says so)"),
    (", planner: naive}", "naive", "naive", "remove it (mission.planner already says so)"),
])
def test_the_old_controller_key_loads_as_the_planner_with_one_line_naming_file_and_line(tmp_path, mission_end, old,
                                                                                        planner, advice):
    path, line = _written(tmp_path, mission_end, f"controller: {old}")
    assert load_config(path).glider(None).mission.planner == planner
    done = genios("config", "check", "--config", str(path))
    assert done.returncode == 0 and done.stdout == f"{path}: ok (1 glider: usf-sam)\n"
    assert done.stderr == (f"{path}:{line}: gliders[0].controller: {old} is the old spelling of mission.planner: "
                           f"{planner}; {advice}\n")


def test_every_command_that_reads_the_file_says_it_and_the_file_in_todays_spelling_says_nothing(tmp_path):
    path, line = _written(tmp_path, "}", "controller: naive")
    status = genios("engine", "status", "--config", str(path))
    assert status.returncode == 0 and status.stderr.startswith(f"{path}:{line}: gliders[0].controller: naive is ")
    assert genios("config", "check", "--config", str(MOORING)).stderr == ""


@pytest.mark.parametrize("mission_end, old, given", [
    (", planner: astar}", "naive", "astar"),
    (", planner: track}", "naive", "track"),
    (", planner: naive}", "genios", "naive"),
])
def test_a_controller_and_a_planner_that_disagree_are_refused_in_one_line(tmp_path, mission_end, old, given):
    path, line = _written(tmp_path, mission_end, f"controller: {old}")
    done = genios("config", "check", "--config", str(path))
    assert done.returncode == 2 and done.stdout == ""
    assert done.stderr == (f"genios config: {path}:{line}: gliders[0].controller: {old} disagrees with "
                           f"mission.planner: {given} (controller is its old spelling): remove controller\n")


# every pair a file can give: (controller, mission.planner) -> the planner flown, or None: refused
EVERY_PAIR = {
    (None, None): "track", (None, "naive"): "naive", (None, "track"): "track", (None, "astar"): "astar",
    ("naive", None): "naive", ("naive", "naive"): "naive", ("naive", "track"): None, ("naive", "astar"): None,
    ("genios", None): "track", ("genios", "naive"): None, ("genios", "track"): "track", ("genios", "astar"): "astar",
}


@pytest.mark.parametrize("controller, given", sorted(EVERY_PAIR, key=str))
def test_every_pair_of_old_and_new_key_loads_as_one_planner_or_is_refused(tmp_path, controller, given):
    path, line = _written(tmp_path, f", planner: {given}}}" if given else "}",
                          f"controller: {controller}" if controller else None)
    expected = EVERY_PAIR[controller, given]
    if expected is None:
        with pytest.raises(ConfigError) as refused:
            load_config(path)
        assert str(refused.value).count("\n") == 0 and str(refused.value).startswith(f"{path}:{line}: ")
        return
    config = load_config(path)
    assert config.glider(None).mission.planner == expected
    assert len(config.notes) == (controller is not None)


def test_an_old_controller_word_that_never_existed_is_refused_with_the_new_words(tmp_path):
    path, line = _written(tmp_path, "}", "controller: astar")
    done = genios("config", "check", "--config", str(path))
    assert done.returncode == 2
    assert done.stderr == (f"genios config: {path}:{line}: gliders[0].controller: 'astar' is not genios or naive "
                           "(controller is the old spelling of mission.planner: write mission.planner: naive | track "
                           "| astar)\n")


def _old_journal(tmp_path: Path) -> Path:
    """The journal an engine from before the rename wrote (tests/engine/data/journal_before_planner.sql)."""
    path = tmp_path / "state" / "journal.sqlite"
    path.parent.mkdir(parents=True)
    db = sqlite3.connect(path)
    db.executescript(OLD_JOURNAL.read_text())
    db.close()
    return path


def test_a_journal_written_before_the_rename_opens_and_its_genios_plans_read_as_track(tmp_path):
    path = _old_journal(tmp_path)
    db = sqlite3.connect(path)
    assert {r[0] for r in db.execute("SELECT controller FROM plans")} == {"genios"}   # as the old engine wrote it
    db.close()
    state = ("--config", str(MOORING), "--state-dir", str(path.parent))
    listed = genios("plan", "list", *state)
    assert listed.returncode == 0, listed.stderr
    assert [line.split()[3] for line in listed.stdout.splitlines()] == ["track", "track"]
    assert [p["planner"] for p in json.loads(genios("plan", "list", *state, "--json").stdout)] == ["track", "track"]
    status = genios("engine", "status", *state)
    assert "  last plan: #2 delivered, planner track (the glider took it: " in status.stdout
    # the TUI's glider pane, from the snapshot the control socket sends
    config = load_config(MOORING, state_dir=path.parent)
    snapshot = build_snapshot(config, now=datetime(2023, 3, 10, 6, tzinfo=timezone.utc), last_event_id=0)
    g = snapshot["gliders"][0]
    assert g["plan"]["planner"] == "track"
    assert any("".join(text for text, _ in row).startswith("plan     #2 delivered (track) the glider took it")
               for row in status_rows(g, datetime(2023, 3, 10, 6, tzinfo=timezone.utc)))
    # the engine opens it to write (migrating what it must) and it still reads the same
    journal = Journal(path)
    try:
        assert [p.planner for p in journal.plans("usf-sam")] == ["track", "track"]
    finally:
        journal.close()


def _simulated(tmp_path: Path, name: str, *planner: str):
    """`genios simulate` of 9 h of the shipped line: (its JSON, every plan's planner in its journal, stderr).

    The line, not the mooring: a mooring's transit flies naive until a surfacing has measured the forecast
    (engine.gplan.choice.plan_transit), so 9 h of it would be naive's whatever the planner. A line's first
    dive is naive's too, before the glider has a current estimate."""
    done = genios("simulate", "--config", str(LINE), "--hours", "9", "--json",
                  "--state-dir", str(tmp_path / name), *planner)
    assert done.returncode == 0, done.stderr
    journal = Journal(tmp_path / name / "state" / "journal.sqlite", create=False, readonly=True)
    try:
        planners = [p.planner for p in journal.plans("usf-sam")]
    finally:
        journal.close()
    return json.loads(done.stdout), planners, done.stderr


def test_simulate_planner_naive_flies_naive_and_the_old_controller_naive_still_does_with_a_note(tmp_path):
    new, old = _simulated(tmp_path, "new", "--planner", "naive"), _simulated(tmp_path, "old", "--controller", "naive")
    configured = _simulated(tmp_path, "configured")
    assert new[0]["planner"] == "naive" and new[1] and set(new[1]) == {"naive"}
    assert configured[0]["planner"] == "track" and configured[1][0] == "naive" and set(configured[1][1:]) == {"track"}
    assert configured[0]["surfacings"][1:] != new[0]["surfacings"][1:]   # the planner changed where it went
    assert old[0]["surfacings"] == new[0]["surfacings"] and old[1] == new[1]
    assert old[2].splitlines()[-1] == ("genios simulate --controller naive is now --planner naive "
                                       "(the old option still works)")
    assert "--controller" not in new[2] and "--controller" not in configured[2]


def test_simulate_refuses_an_old_controller_that_disagrees_with_the_planner(tmp_path):
    done = genios("simulate", "--config", str(MOORING), "--hours", "5", "--planner", "astar", "--controller", "naive")
    assert done.returncode == 2 and done.stdout == ""
    assert done.stderr == ("genios simulate: --controller naive disagrees with --planner astar (--controller is its "
                           "old spelling): give --planner only\n")
