"""The real dialog log of unit_1033 going through the real engine, in each mode."""
from __future__ import annotations

import json

import pytest

from engine.cli import main
from engine.geo import bearing_deg, distance_m
from engine.checks.safety import SafetyRules, check_goto_text, point_in_polygon
from engine.slocum.goto import read_goto
from engine.journal.store import Journal

FIX = (61 + 27.509 / 60, 2 + 28.117 / 60)   # GPS Location 6127.509 N 228.117 E
TARGET = (61.25, 2.75)


def run(*args) -> int:
    return main(list(args))


def journal(site):
    return Journal(site.state / "journal.sqlite")


def test_autonomous_uploads_a_valid_goto_file_once(site, real_logs, capsys):
    site.write_config(mode="autonomous")
    site.drop_log(real_logs[0])
    assert run("engine", "run", "--once", "--config", str(site.config)) == 0

    goto = read_goto(site.goto)
    assert 1 <= len(goto.waypoints) <= 8
    first = goto.waypoints[0]
    to_target = float(bearing_deg(*FIX, *TARGET))          # 147 deg
    # In a still-water forecast the first leg flies straight for the target...
    j = journal(site)
    [plan] = j.plans("unit_1033")
    assert plan.details["legs"][0]["heading_deg"] == pytest.approx(to_target, abs=1.0)
    j.close()
    # ...so its waypoint sits a little off that bearing: the glider dead-reckons with its own
    # current estimate (m_water_vy -0.093 m/s in this log) and steers for the waypoint from there.
    assert float(bearing_deg(*FIX, first.lat, first.lon)) == pytest.approx(to_target, abs=5.0)
    assert float(distance_m(*FIX, first.lat, first.lon)) <= 30_000
    verdict = check_goto_text(site.goto.read_text(), last_fix=FIX,
                              rules=SafetyRules(operating_area=((60.5, 1.0), (62.5, 1.0), (62.5, 4.5), (60.5, 4.5))))
    assert verdict.ok, verdict.problems

    before = site.goto.stat()
    assert run("engine", "run", "--once", "--config", str(site.config)) == 0
    after = site.goto.stat()
    assert (after.st_mtime_ns, after.st_ino) == (before.st_mtime_ns, before.st_ino)  # nothing new uploaded
    j = journal(site)
    assert len(j.surfacings("unit_1033")) == 1
    assert [p.state for p in j.plans("unit_1033")] == ["verified"]
    assert len(j.decisions("unit_1033", "plan uploading")) == 1
    # The glider's own depth-averaged current (m_water_vx/vy of the log) is journaled with the fix.
    [estimate] = j.flow_estimates("unit_1033", source="glider")
    assert (estimate["u_mps"], estimate["v_mps"]) == pytest.approx((-0.009871313501054, -0.093245422226446))
    assert (estimate["lat"], estimate["lon"]) == pytest.approx(FIX)
    j.close()


def test_manual_mode_waits_for_the_pilot(site, real_logs, capsys):
    site.write_config(mode="manual")
    site.drop_log(real_logs[0])
    assert run("engine", "run", "--once", "--config", str(site.config)) == 0
    assert not site.goto.exists()
    assert run("engine", "run", "--once", "--config", str(site.config)) == 0
    assert not site.goto.exists()                      # still waiting: no upload without approval
    capsys.readouterr()
    assert run("plan", "list", "--config", str(site.config), "--json") == 0
    plans = json.loads(capsys.readouterr().out)
    assert [p["state"] for p in plans] == ["proposed"]

    assert run("plan", "approve", "--config", str(site.config)) == 0
    assert "uploaded and verified" in capsys.readouterr().out
    assert read_goto(site.goto).waypoints
    # Approving again is refused: the plan is no longer proposed.
    assert run("plan", "approve", "--config", str(site.config)) == 2
    assert "is verified" in capsys.readouterr().err


@pytest.mark.parametrize("edit", ["a waypoint moved", "a line appended"])
def test_a_plan_edited_in_the_journal_after_its_check_is_never_uploaded(site, real_logs, capsys, edit):
    import sqlite3

    site.write_config(mode="manual")
    site.drop_log(real_logs[0])
    assert run("engine", "run", "--once", "--config", str(site.config)) == 0
    db = sqlite3.connect(site.state / "journal.sqlite")     # someone edits the stored text by hand
    [(text,)] = db.execute("SELECT goto_text FROM plans").fetchall()
    edited = text.replace("6114.3234", "6124.3234") if edit == "a waypoint moved" else text + "# edited\n"
    assert edited != text
    db.execute("UPDATE plans SET goto_text = ?", (edited,))
    db.commit()
    db.close()
    capsys.readouterr()
    assert run("plan", "approve", "--config", str(site.config)) != 0
    out = capsys.readouterr()
    assert "changed after it was made and checked" in out.out + out.err
    assert "verified" not in out.out
    assert not site.goto.exists()
    j = journal(site)
    assert [p.state for p in j.plans("unit_1033")] == ["refused"]
    j.close()


def test_dry_run_never_writes(site, real_logs):
    site.write_config(mode="dry_run")
    site.drop_log(real_logs[0])
    assert run("engine", "run", "--once", "--config", str(site.config)) == 0
    assert list((site.ds / "unit_1033" / "to-glider").iterdir()) == []
    j = journal(site)
    assert [p.state for p in j.plans("unit_1033")] == ["withheld"]
    j.close()


def test_mode_set_is_persisted_and_followed(site, real_logs, capsys):
    site.write_config(mode="manual")
    assert run("mode", "set", "autonomous", "--config", str(site.config)) == 0
    assert "manual -> autonomous" in capsys.readouterr().out
    site.drop_log(real_logs[0])
    assert run("engine", "run", "--once", "--config", str(site.config)) == 0
    assert site.goto.exists()                          # the journal's mode beats the config's
    assert run("mode", "show", "--config", str(site.config)) == 0
    assert "unit_1033: autonomous" in capsys.readouterr().out


def test_a_plan_failing_the_safety_check_is_never_uploaded(site, real_logs, monkeypatch):
    # The planner plans inside the rules; the check is there for the day it does not (a bug, a bad
    # forecast): here it puts its first waypoint far outside the operating area.
    import dataclasses

    import engine.gplan.naive as naive
    import engine.gplan.tracking as tracking

    def astray(real_plan):
        def plan_astray(*args, **kwargs):
            plan = real_plan(*args, **kwargs)
            return dataclasses.replace(plan, waypoints=((62.9, 2.75),) + plan.waypoints[1:])
        return plan_astray

    # both the planners a mooring's transit chooses between (engine.gplan.choice.plan_transit)
    monkeypatch.setattr(tracking, "plan_genios", astray(tracking.plan_genios))
    monkeypatch.setattr(naive, "plan_naive", astray(naive.plan_naive))
    site.write_config(mode="autonomous")
    site.drop_log(real_logs[0])
    assert run("engine", "run", "--once", "--config", str(site.config)) == 0
    assert not site.goto.exists()
    j = journal(site)
    [plan] = j.plans("unit_1033")
    assert plan.state == "refused"
    assert "operating area" in plan.reason
    j.close()


def test_the_plan_stays_inside_an_operating_area_that_cuts_off_the_straight_line(site, real_logs):
    # An L-shaped area: the straight line from the fix (61.46 N 2.47 E) to the target (61.25 N
    # 2.75 E) leaves it; the planner keeps every waypoint and leg inside instead of writing a
    # file the check would refuse.
    box = [[61.40, 2.30], [61.55, 2.30], [61.55, 2.85], [61.20, 2.85], [61.20, 2.65], [61.40, 2.65]]
    site.write_config(mode="autonomous", safety={"operating_area": box})
    site.drop_log(real_logs[0])
    assert run("engine", "run", "--once", "--config", str(site.config)) == 0
    assert site.goto.exists()
    j = journal(site)
    [plan] = j.plans("unit_1033")
    assert plan.state == "verified"
    assert all(point_in_polygon(lat, lon, box) for lat, lon in plan.details["waypoints"])
    j.close()


def test_a_newer_surfacing_supersedes_and_replaces_the_plan(site, real_logs):
    site.write_config(mode="autonomous")
    site.drop_log(real_logs[0])
    assert run("engine", "run", "--once", "--config", str(site.config)) == 0
    first = site.goto.read_text()
    site.drop_log(real_logs[1])
    assert run("engine", "run", "--once", "--config", str(site.config)) == 0
    assert site.goto.read_text() != first
    j = journal(site)
    assert [p.state for p in j.plans("unit_1033")] == ["superseded", "verified"]
    j.close()


def test_status_works_without_a_running_engine(site, real_logs, capsys):
    site.write_config(mode="autonomous")
    assert run("engine", "status", "--config", str(site.config), "--json") == 0
    status = json.loads(capsys.readouterr().out)
    assert status["gliders"][0]["last_surfacing"] is None
    site.drop_log(real_logs[0])
    run("engine", "run", "--once", "--config", str(site.config))
    capsys.readouterr()
    assert run("engine", "status", "--config", str(site.config), "--json") == 0
    [g] = json.loads(capsys.readouterr().out)["gliders"]
    assert g["mode"] == "autonomous" and g["engine_running"] is False
    assert g["last_surfacing"]["lat"] == pytest.approx(FIX[0], abs=1e-6)
    assert g["last_plan"]["state"] == "verified"
    assert g["last_upload"]["plan_id"] == g["last_plan"]["id"]
    assert g["health"].startswith("stopped")


def test_bad_config_refuses_to_start_naming_every_problem(site, capsys):
    site.config.write_text(
        "gliders:\n"
        "  - name: unit_1033\n"
        "    dockserver: {path: ./ds}\n"
        "    mission: {type: virtual_mooring, target: [91, 2], radius_m: -5}\n"
        "    mode: yolo\n"
        "    safty: {}\n"
    )
    assert run("engine", "run", "--once", "--config", str(site.config)) == 2
    err = capsys.readouterr().err
    assert "gliders[0].mission.target" in err
    assert "gliders[0].mission.radius_m: must be > 0" in err
    assert "gliders[0].mode: must be one of manual, autonomous, dry_run" in err
    assert "gliders[0].safty: unknown setting" in err
    assert not site.state.exists()                      # refused before touching anything


def test_a_planner_failure_is_journaled_and_the_next_cycle_retries(site, real_logs, monkeypatch, capsys):
    import engine.gplan.tracking as tracking

    site.write_config(mode="autonomous")
    site.drop_log(real_logs[0])
    real_plan = tracking.plan_genios

    def broken(*args, **kwargs):
        raise RuntimeError("forecast file unreadable")

    monkeypatch.setattr(tracking, "plan_genios", broken)
    assert run("engine", "run", "--once", "--config", str(site.config)) == 1   # the cycle reports an error
    assert "internal error: RuntimeError: forecast file unreadable" in capsys.readouterr().err
    assert not site.goto.exists()
    j = journal(site)
    assert len(j.surfacings("unit_1033")) == 1                                  # the surfacing is kept
    [outage] = j.outages("unit_1033")                                           # one outage, still open
    assert outage["kind"] == "internal" and outage["ended_at"] is None
    assert "forecast file unreadable" in outage["first_error"]
    j.close()
    capsys.readouterr()
    assert run("engine", "status", "--config", str(site.config), "--json") == 0
    [g] = json.loads(capsys.readouterr().out)["gliders"]
    assert "forecast file unreadable" in g["last_cycle_error"]

    assert run("engine", "run", "--once", "--config", str(site.config)) == 1   # still broken: the same outage
    monkeypatch.setattr(tracking, "plan_genios", real_plan)
    assert run("engine", "run", "--once", "--config", str(site.config)) == 0
    assert read_goto(site.goto).waypoints                                       # planned once it could
    assert "engine cycle recovered after 2 failed cycles" in capsys.readouterr().err
    j = journal(site)
    [outage] = j.outages("unit_1033")
    assert outage["cycles"] == 2 and outage["ended_at"] is not None
    assert [d["kind"] for d in j.decisions("unit_1033") if "internal" in d["kind"]] == [
        "internal outage", "internal recovered"]      # one row as it started, one as it ended
    j.close()
