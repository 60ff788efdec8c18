"""The engine plans on a real forecast file, records which one, and refuses one too old to trust."""
from __future__ import annotations

import json
from datetime import datetime, timedelta, timezone

import pytest

from engine.checks import gate
from engine.cli import main
from engine.journal.store import Journal
from tests.flow.forecast_files import box_mesh, write_cycle

NOW = datetime.now(timezone.utc).replace(minute=0, second=0, microsecond=0)


@pytest.fixture(scope="module")
def north_sea_mesh():
    return box_mesh(61.25, 2.6, half_deg=0.8)   # around the relived unit_1033 surfacings


def journal(site) -> Journal:
    return Journal(site.state / "journal.sqlite")


def test_each_plan_records_the_forecast_it_was_made_on(site, real_logs, north_sea_mesh, tmp_path):
    forecasts = tmp_path / "forecasts"
    forecasts.mkdir()
    write_cycle(forecasts / "cycle.nc", north_sea_mesh, NOW - timedelta(hours=30), 60, 0.05, 0.1)
    site.write_config(flow={"type": "adcirc", "folder": str(forecasts)})
    site.drop_log(real_logs[0])
    assert main(["engine", "run", "--once", "--config", str(site.config)]) == 0
    j = journal(site)
    (plan,) = j.plans("unit_1033")
    used = plan.details["forecast"]
    assert used["source"] == "ADCIRC cycle.nc" and used["files"] == [str(forecasts / "cycle.nc")]
    assert used["issued"] == (NOW - timedelta(hours=30)).isoformat().replace("+00:00", "Z")
    assert plan.state == "verified" and site.goto.exists()
    j.close()


def test_a_forecast_older_than_the_limit_is_never_planned_on_and_status_says_so(
        site, real_logs, north_sea_mesh, tmp_path, capsys):
    forecasts = tmp_path / "forecasts"
    forecasts.mkdir()
    write_cycle(forecasts / "old.nc", north_sea_mesh, NOW - timedelta(hours=60), 90, 0.05, 0.1)
    site.write_config(flow={"type": "adcirc", "folder": str(forecasts)},
                      safety={"operating_area": [[60.5, 1.0], [62.5, 1.0], [62.5, 4.5], [60.5, 4.5]],
                              "max_forecast_age_h": 48})
    site.drop_log(real_logs[0])
    for _ in range(2):   # refused every cycle, journaled once
        assert main(["engine", "run", "--once", "--config", str(site.config)]) == 0
    j = journal(site)
    assert j.plans("unit_1033") == [] and not site.goto.exists()
    (refusal,) = j.decisions("unit_1033", "forecast refused")
    assert "more than max_forecast_age_h 48: not planning on it" in refusal["reason"]
    j.close()
    capsys.readouterr()
    asked = datetime.now(timezone.utc)
    assert main(["engine", "status", "--config", str(site.config), "--json"]) == 0
    status = json.loads(capsys.readouterr().out)["gliders"][0]["forecast"]
    # issued 60 h before NOW, the hour the module was imported: older by the minutes since (once 61.1 h)
    age_h = (asked - (NOW - timedelta(hours=60))).total_seconds() / 3600
    assert status["source"] == "ADCIRC old.nc" and status["age_h"] == pytest.approx(age_h, abs=0.1)
    assert "more than max_forecast_age_h 48" in status["problem"]
    assert main(["engine", "status", "--config", str(site.config)]) == 0
    assert "forecast: ADCIRC old.nc issued" in capsys.readouterr().out

    # a new cycle arrives: the same surfacing is planned on it, without a restart
    write_cycle(forecasts / "new.nc", north_sea_mesh, NOW - timedelta(hours=2), 48, 0.05, 0.1)
    assert main(["engine", "run", "--once", "--config", str(site.config)]) == 0
    j = journal(site)
    (plan,) = j.plans("unit_1033")
    assert plan.details["forecast"]["source"].startswith("ADCIRC new.nc")
    j.close()


def test_the_gate_on_forecasts():
    now = datetime(2023, 3, 12, tzinfo=timezone.utc)

    def ask(issued, until, limit_h=48):
        return gate.forecast_problem(source="ADCIRC f.nc", issued=issued, valid_until=until, now=now,
                                     max_forecast_age_s=limit_h * 3600)
    assert ask(now - timedelta(hours=47), now + timedelta(hours=10)) is None
    two_days_old = ask(now - timedelta(days=2), now + timedelta(days=1), 24)
    assert "issued 2023-03-10 00:00:00Z, 48.0 h ago, more than max_forecast_age_h 24" in two_days_old
    assert "ends at 2023-03-11 23:00:00Z, before now" in ask(now - timedelta(hours=6), now - timedelta(hours=1))
    assert ask(None, None).startswith("no forecast to plan on (ADCIRC f.nc)")


def test_a_simulated_engines_forecast_is_judged_on_its_own_clock(tmp_path):
    """The shipped mooring flies March 2023 on the demo ADCIRC file: status must not call it years old."""
    from engine.config import load_config
    from engine.simulate.virtual import prepare, simulate
    from engine.run.status import engine_status, format_status
    from tests_paths import CONFIG_DIR

    config = load_config(CONFIG_DIR / "sim-grays-reef-mooring.yaml")
    simulate(config, 12, tmp_path)
    status = engine_status(prepare(config, tmp_path))
    forecast = status["gliders"][0]["forecast"]
    assert forecast["source"].startswith("ADCIRC") and forecast["problem"] is None
    assert forecast["age_h"] == pytest.approx(12, abs=0.5)    # 12 simulated hours after the forecast was issued
    assert "not planning on it" not in format_status(status)
