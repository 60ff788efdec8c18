"""A forecast with no usable value at the glider is not a zero current: never planned on, said once, alerted.

Real ADCIRC files (tests/flow/forecast_files.py) in a real watched forecast folder, edited
the way a broken model run writes them; the real unit_1033 surfacing, relived; the engine
run as a pilot runs it. What a pilot notices: to-glider stays empty, the journal's
"forecast refused" line, the `implausible` alert, `genios engine status` naming the problem.
"""
from __future__ import annotations

import json
from datetime import datetime, timedelta, timezone

import pytest

from engine.cli import main
from engine.journal.store import Journal
from tests.flow.forecast_files import box_mesh, overwrite, write_cycle

NOW = datetime.now(timezone.utc).replace(minute=0, second=0, microsecond=0)
NAN = float("nan")


@pytest.fixture(scope="module")
def north_sea_mesh():
    return box_mesh(61.25, 2.6, half_deg=0.8)   # around the relived unit_1033 surfacings


def fresh(folder, mesh, name="cycle.nc", u=0.05, v=0.1):
    return write_cycle(folder / name, mesh, NOW - timedelta(hours=2), 48, u, v)


# What the folder holds -> what the pilot reads.
CASES = {
    "all NaN": (lambda f, m: overwrite(fresh(f, m), velocity=NAN),
                "forecast ADCIRC cycle.nc has no usable value at the glider (61.4134 N 2.5246 E, "),
    "all -99999 (its fill value)": (lambda f, m: overwrite(fresh(f, m), velocity=-99999.0),
                                    "no data there (NaN, a fill or dry value), which is not a zero current"),
    "all -99999, unmarked": (lambda f, m: overwrite(fresh(f, m), velocity=-99999.0, drop=("_FillValue", "dry_Value")),
                             "forecast ADCIRC cycle.nc gives 1.41e+05 m/s at the glider"),
    "50 m/s everywhere": (lambda f, m: fresh(f, m, u=50.0, v=0.0),
                          "gives 50 m/s at the glider (61.4134 N 2.5246 E, "),
    "span wholly in 2101": (lambda f, m: overwrite(
        write_cycle(f / "cycle.nc", m, datetime(2101, 1, 1, tzinfo=timezone.utc), 48, 0.05, 0.1),
        attributes={"forecast_reference_time": f"{NOW - timedelta(hours=2):%Y-%m-%d %H:%M:%S} UTC"}),
        "it is valid 2101-01-01 00:00Z to 2101-01-03 00:00Z, not at the fix time"),
    "issued in 2100": (lambda f, m: overwrite(fresh(f, m),
                                              attributes={"forecast_reference_time": "2100-01-01 00:00:00 UTC"}),
                       "says it was issued 2100-01-01 00:00Z, 7"),
    "the folder's newest cycle all NaN": (
        lambda f, m: (write_cycle(f / "old.nc", m, NOW - timedelta(hours=8), 60, 0.05, 0.1),
                      overwrite(fresh(f, m, name="new.nc"), velocity=NAN)),
        "forecast ADCIRC new.nc (+1 older cycles) has no usable value at the glider (61.4134 N 2.5246 E, ",
        "which is not a zero current (where cycles overlap the newest is used, never an older one)"),
}


@pytest.mark.parametrize("case", list(CASES))
def test_a_forecast_without_a_usable_value_at_the_glider_is_never_planned_on(
        site, real_logs, north_sea_mesh, tmp_path, capsys, case):
    make, *expected = CASES[case]
    forecasts = tmp_path / "forecasts"
    forecasts.mkdir()
    make(forecasts, north_sea_mesh)
    site.write_config(mode="autonomous", flow={"type": "adcirc", "folder": str(forecasts)})
    site.drop_log(real_logs[1])
    for _ in range(2):                                   # refused every cycle, said once
        assert main(["engine", "run", "--once", "--config", str(site.config)]) == 0
    assert not site.goto.exists()
    j = Journal(site.state / "journal.sqlite", readonly=True)
    assert j.plans("unit_1033") == []
    [refusal] = j.decisions("unit_1033", "forecast refused")
    assert all(e in refusal["reason"] for e in expected) and refusal["reason"].endswith("not planning on it")
    [alert] = [a for a in j.alerts("unit_1033") if a["kind"] == "implausible"]
    assert alert["key"] == "implausible:forecast" and alert["text"] == "unit_1033: " + refusal["reason"]
    j.close()
    capsys.readouterr()
    assert main(["engine", "status", "--config", str(site.config), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["gliders"][0]["forecast"]["problem"] == refusal["reason"]
    assert main(["engine", "status", "--config", str(site.config)]) == 0
    assert refusal["reason"] in capsys.readouterr().out


def test_a_usable_cycle_arriving_after_a_broken_one_is_planned_on_and_the_alert_clears(
        site, real_logs, north_sea_mesh, tmp_path):
    forecasts = tmp_path / "forecasts"
    forecasts.mkdir()
    overwrite(fresh(forecasts, north_sea_mesh, name="broken.nc"), velocity=NAN)
    site.write_config(mode="autonomous", flow={"type": "adcirc", "folder": str(forecasts)})
    site.drop_log(real_logs[1])
    assert main(["engine", "run", "--once", "--config", str(site.config)]) == 0
    assert not site.goto.exists()
    write_cycle(forecasts / "good.nc", north_sea_mesh, NOW - timedelta(hours=1), 48, 0.05, 0.1)
    assert main(["engine", "run", "--once", "--config", str(site.config)]) == 0
    assert site.goto.exists()
    j = Journal(site.state / "journal.sqlite", readonly=True)
    [plan] = j.plans("unit_1033")
    assert plan.details["forecast"]["source"].startswith("ADCIRC good.nc")
    assert [a["state"] for a in j.alerts("unit_1033") if a["kind"] == "implausible"] == ["raised", "cleared"]
    j.close()
