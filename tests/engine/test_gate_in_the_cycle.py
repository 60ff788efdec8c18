"""What the gate's decisions look like from the dockserver: files written, withdrawn, never sent."""
from __future__ import annotations

import json
import logging
from datetime import datetime, timedelta, timezone

import yaml

from engine.cli import main
from engine.config import load_config
from engine.run.loop import Engine
from engine.journal.store import Journal


def run(*args) -> int:
    return main(list(args))


def journal(site) -> Journal:
    return Journal(site.state / "journal.sqlite")


def test_a_manual_plan_still_queued_when_the_glider_surfaces_again_is_withdrawn(site, real_logs, capsys):
    site.write_config(mode="manual")
    site.drop_log(real_logs[0])
    assert run("engine", "run", "--once", "--config", str(site.config)) == 0
    assert run("plan", "approve", "--config", str(site.config)) == 0   # approved late: the glider had dived
    assert "uploaded and verified" in capsys.readouterr().out
    stale = site.goto.read_text()

    site.drop_log(real_logs[1])                  # it surfaces again; the old plan is still in to-glider
    assert run("engine", "run", "--once", "--config", str(site.config)) == 0
    assert not site.goto.exists()                # withdrawn before the glider takes it
    j = journal(site)
    first, second = j.plans("unit_1033")
    assert first.goto_text == stale and first.state == "withdrawn"
    assert "surfaced again" in first.reason
    assert second.state == "proposed"           # the new plan waits for the pilot, as manual mode says
    assert [d["plan_id"] for d in j.decisions("unit_1033", "plan withdrawn")] == [first.id]
    j.close()


def test_approving_an_outdated_or_unknown_plan_is_refused_in_one_line(site, real_logs, capsys):
    site.write_config(mode="manual")
    site.drop_log(real_logs[0])
    assert run("engine", "run", "--once", "--config", str(site.config)) == 0
    site.drop_log(real_logs[1])
    assert run("engine", "run", "--once", "--config", str(site.config)) == 0
    capsys.readouterr()
    assert run("plan", "approve", "--config", str(site.config), "--plan", "1") == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and "plan #1 is superseded" in err[0] and "newer surfacing" in err[0]
    for plan in ("999", "99999999999999999999999"):          # unknown, and too large for SQLite
        assert run("plan", "approve", "--config", str(site.config), "--plan", plan) == 2
        err = capsys.readouterr().err.splitlines()
        assert len(err) == 1 and "Traceback" not in err[0]
    assert not site.goto.exists()


def test_dry_run_records_what_it_would_have_sent(site, real_logs):
    site.write_config(mode="dry_run")
    site.drop_log(real_logs[0])
    assert run("engine", "run", "--once", "--config", str(site.config)) == 0
    assert list(site.goto.parent.iterdir()) == []                     # nothing on the dockserver
    recorded = site.state / "dry-run" / "unit_1033" / "goto_l10.ma"
    j = journal(site)
    [plan] = j.plans("unit_1033")
    assert plan.state == "withheld" and "would have uploaded" in plan.reason
    assert recorded.read_text() == plan.goto_text                      # byte for byte what autonomy would send
    assert [d["kind"] for d in j.decisions("unit_1033") if d["plan_id"] == plan.id] == [
        "plan proposed", "planner choice", "plan uploading", "plan withheld"]   # the autonomous path, last write
    # diverted (a mooring's transit says which planner flies it and why: engine.gplan.choice.plan_transit)
    j.close()


def test_a_fix_from_long_ago_is_recorded_never_planned_from(site, real_logs, capsys):
    site.write_config(mode="autonomous")
    site.drop_log(real_logs[0], relive=False)    # January 2025: far older than max_fix_age_h
    assert run("engine", "run", "--once", "--config", str(site.config)) == 0
    assert "days old, more than max_fix_age_h 6" in capsys.readouterr().err
    assert not site.goto.exists()
    j = journal(site)
    [s] = j.surfacings("unit_1033")
    assert "never planned from" in s.rejected and j.plans("unit_1033") == []
    j.close()
    assert run("engine", "status", "--config", str(site.config)) == 0
    out = capsys.readouterr().out
    assert "last surfacing: none yet" in out and "rejected fix: 2025-01-26T07:20:59" in out


def test_a_held_plan_that_grew_too_old_is_never_uploaded(site, real_logs):
    site.write_config(mode="manual")
    site.drop_log(real_logs[1])
    now = [datetime.now(timezone.utc)]
    engine = Engine(load_config(site.config), clock=lambda: now[0]).open()
    try:
        engine.run_once()
        [plan] = engine.journal.plans("unit_1033")
        assert plan.state == "proposed"
        now[0] += timedelta(hours=7)                         # the pilot approves after a long night
        engine.journal.set_plan_state(plan.id, "approved", "approved by pilot", now[0])
        engine.run_once()
        plan = engine.journal.plan(plan.id)
        assert plan.state == "withheld" and "more than max_fix_age_h 6" in plan.reason
        assert not site.goto.exists()
    finally:
        engine.close()


def _two_gliders(site, tmp_path):
    """unit_1033 with its folders, and ghost whose dockserver folder does not exist."""
    site.write_config(mode="autonomous")
    data = yaml.safe_load(site.config.read_text())
    ghost = dict(data["gliders"][0], name="ghost", dockserver={"path": str(tmp_path / "nowhere")})
    data["gliders"].append(ghost)
    site.config.write_text(yaml.safe_dump(data, sort_keys=False))


def test_a_missing_dockserver_folder_degrades_its_glider_and_the_other_flies_on(site, real_logs, tmp_path, capfd):
    _two_gliders(site, tmp_path)
    site.drop_log(real_logs[0])
    assert run("engine", "run", "--once", "--config", str(site.config)) == 1   # ran, and found a problem
    err = capfd.readouterr().err
    assert "Traceback" not in err
    [line] = [x for x in err.splitlines() if "ghost" in x]
    assert "dockserver" in line and "nowhere" in line and "degraded" in line
    assert site.goto.exists()                                                  # unit_1033 was flown
    assert run("engine", "status", "--config", str(site.config), "--json") == 0
    gliders = {g["name"]: g for g in json.loads(capfd.readouterr().out)["gliders"]}
    assert gliders["ghost"]["outage"]["kind"] == "dockserver"
    assert "nowhere" in gliders["ghost"]["outage"]["error"]
    assert gliders["unit_1033"]["outage"] is None


def test_an_outage_is_said_once_when_it_starts_and_once_when_it_clears(site, real_logs, tmp_path, caplog):
    site.write_config(mode="autonomous")
    folder = site.ds / "unit_1033"
    folder.rename(tmp_path / "away")                         # the dockserver's folder is gone
    now = [datetime.now(timezone.utc)]
    engine = Engine(load_config(site.config), clock=lambda: now[0]).open()
    try:
        with caplog.at_level(logging.INFO, logger="genios"):
            for _ in range(6):
                [report] = engine.run_once()
                assert report.error
                now[0] += timedelta(seconds=10)
            (tmp_path / "away").rename(folder)               # back again
            site.drop_log(real_logs[0])
            [report] = engine.run_once()
        assert report.error is None and report.uploads
        lines = [r.getMessage() for r in caplog.records if "dockserver" in r.getMessage()]
        assert len(lines) == 2, lines                        # not 6 errors: one start, one end
        assert "degraded" in lines[0]
        assert "dockserver recovered after 6 failed cycles (1 min)" in lines[1]
        [outage] = engine.journal.outages("unit_1033")
        assert outage["cycles"] == 6 and outage["ended_at"] is not None
        kinds = [d["kind"] for d in engine.journal.decisions("unit_1033") if "dockserver" in d["kind"]]
        assert kinds == ["dockserver outage", "dockserver recovered"]    # one row each, not one per cycle
    finally:
        engine.close()
