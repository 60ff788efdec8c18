"""Input the engine must doubt, through the real cycle: another vehicle's dialog, a fix the glider cannot be at.

Each test puts real dialog logs (the two unit_1033 surfacings, relived to now; one of
them edited the way the fault would edit it) into a real dockserver folder, runs the
engine as a pilot would (`genios engine run --once`) and checks what a pilot notices:
what to-glider holds, the journal's decision line, the alert raised, `genios engine status`.
"""
from __future__ import annotations

import json
import re
from datetime import timedelta

import pytest

from engine.cli import main
from engine.journal.store import Journal
from engine.slocum.positions import format_ddmm
from tests.engine.conftest import NORTH_SEA
from tests.relive import relive_bytes, relive_name

_GPS = re.compile(rb"(GPS Location: +)-?\d+\.\d+ N +-?\d+\.\d+ E")


def run(site) -> int:
    return main(["engine", "run", "--once", "--config", str(site.config)])


def journal(site) -> Journal:
    return Journal(site.state / "journal.sqlite", readonly=True)


def status(site, capsys) -> tuple[dict, str]:
    capsys.readouterr()
    assert main(["engine", "status", "--config", str(site.config), "--json"]) == 0
    as_json = json.loads(capsys.readouterr().out)["gliders"][0]
    assert main(["engine", "status", "--config", str(site.config)]) == 0
    return as_json, capsys.readouterr().out


def drop_edited(site, source, *, position=None, vehicle=None, name_vehicle=None, later=timedelta(0)):
    """A real log, relived (and `later` on top), its GPS fix moved to `position` and/or every
    `unit_1033` in it (and, with `name_vehicle`, in its file name) replaced by another vehicle."""
    data = relive_bytes(source.read_bytes(), site.shift + later)
    if position is not None:
        lat, lon = position
        data = _GPS.sub(lambda m: m[1] + f"{format_ddmm(lat, 3)} N {format_ddmm(lon, 3)} E".encode(), data)
    if vehicle is not None:
        data = data.replace(b"unit_1033", vehicle.encode())
    name = relive_name(source.name, site.shift + later)
    if name_vehicle is not None:
        name = name.replace("unit_1033", name_vehicle)
    (site.logs / name).write_bytes(data)


def implausible_alerts(site) -> list[dict]:
    j = journal(site)
    try:
        return [a for a in j.alerts("unit_1033") if a["kind"] == "implausible"]
    finally:
        j.close()


@pytest.mark.parametrize("file_named", ["unit_1033", "unit_0999"])
def test_another_vehicles_dialog_in_this_folder_is_never_planned_from(site, real_logs, capsys, file_named):
    site.write_config(mode="autonomous")
    drop_edited(site, real_logs[1], vehicle="unit_0999", name_vehicle=file_named)
    assert run(site) == 0
    assert "dialog names vehicle unit_0999, not unit_1033" in capsys.readouterr().err
    assert not site.goto.exists()                                  # nothing sent for another glider's fix
    j = journal(site)
    [s] = j.surfacings("unit_1033")
    assert j.plans("unit_1033") == [] and j.last_surfacing("unit_1033") is None
    [decision] = j.decisions("unit_1033", "fix rejected")
    assert decision["reason"] == s.rejected and decision["reason"].startswith("dialog names vehicle unit_0999")
    assert j.flow_estimates("unit_1033") == []                     # its current is not this glider's either
    j.close()
    [alert] = implausible_alerts(site)
    assert alert["state"] == "raised" and alert["text"].startswith("unit_1033: dialog names vehicle unit_0999")
    g, text = status(site, capsys)
    assert g["last_surfacing"] is None and "dialog names vehicle unit_0999" in g["last_rejected_fix"]["why"]
    assert "rejected fix:" in text and "unit_0999" in text

    assert run(site) == 0                                          # told once: no second decision, no new alert
    assert len(journal(site).decisions("unit_1033", "fix rejected")) == 1
    assert len(implausible_alerts(site)) == 1

    site.drop_log(real_logs[0])                                    # the glider's own dialog: flown as ever
    assert run(site) == 0
    assert site.goto.exists()
    assert [a["state"] for a in implausible_alerts(site)] == ["raised", "cleared"]


def test_a_fix_at_0n_0e_without_an_operating_area_is_never_planned_from(site, real_logs, capsys):
    site.write_config(mode="autonomous", safety={"max_first_waypoint_km": 30, "max_leg_km": 30})
    site.drop_log(real_logs[0])
    assert run(site) == 0
    sent = site.goto.read_bytes()                                  # the real fix is flown
    drop_edited(site, real_logs[1], position=(0.0, 0.0))           # then a fix 6,800 km away
    assert run(site) == 0
    err = capsys.readouterr().err
    assert "6,8" in err and "from the nearest mission target, more than max_distance_from_deployment_km 300" in err
    assert site.goto.read_bytes() == sent                          # nothing made from 0 N 0 E went out
    j = journal(site)
    first, zero = j.surfacings("unit_1033")
    assert zero.rejected and zero.lat == 0.0 and j.last_surfacing("unit_1033").id == first.id
    assert [p.surfacing_id for p in j.plans("unit_1033")] == [first.id]
    [decision] = j.decisions("unit_1033", "fix rejected")
    assert json.loads(decision["details"]) == {"surfacing_id": zero.id, "check": "region"}
    assert "fix at 0.0000 N 0.0000 E" in decision["reason"]
    j.close()
    [alert] = implausible_alerts(site)
    assert alert["text"].startswith("unit_1033: fix at 0.0000 N 0.0000 E") and "6,8" in alert["text"]
    g, text = status(site, capsys)
    assert g["last_surfacing"]["lat"] == pytest.approx(first.lat)
    assert "max_distance_from_deployment_km 300" in g["last_rejected_fix"]["why"]
    assert "rejected fix:" in text


def test_a_fix_100_km_from_the_last_in_4_h_is_doubted_until_a_second_fix_agrees(site, real_logs, capsys):
    site.write_config(mode="autonomous", safety={"max_first_waypoint_km": 30, "max_leg_km": 30,
                                                 "operating_area": NORTH_SEA})
    site.drop_log(real_logs[0])                                    # 61.4585 N 2.4686 E
    assert run(site) == 0
    sent = site.goto.read_bytes()
    jumped = (62.3578, 2.4686)                                      # 4.6 h later, 100 km north: inside the area
    drop_edited(site, real_logs[1], position=jumped)
    assert run(site) == 0
    err = capsys.readouterr().err
    assert "from the last trusted fix" in err and "farther than the glider can go in that time" in err
    assert site.goto.read_bytes() == sent                           # still the plan made from the trusted fix
    j = journal(site)
    first, far = j.surfacings("unit_1033")
    assert far.rejected.startswith("fix at 62.3578 N 2.4686 E (")
    assert "is 100.0 km from the last trusted fix (61.4585 N 2.4686 E, 4.6 h earlier)" in far.rejected
    # the glider reported weak currents: the strongest assumed is the 1 m/s floor, not the 3 m/s limit
    assert "(at most 27.5 km at speed_mps 0.3 + a current of 1 m/s)" in far.rejected
    assert [p.surfacing_id for p in j.plans("unit_1033")] == [first.id]
    j.close()
    [alert] = implausible_alerts(site)
    assert alert["key"] == "implausible:fix" and alert["state"] == "raised"
    g, _ = status(site, capsys)
    assert "farther than the glider can go" in g["last_rejected_fix"]["why"]

    # Five minutes later the glider calls again, 500 m from the doubted fix: two fixes agree, so it is there.
    drop_edited(site, real_logs[1], position=(jumped[0] + 0.0045, jumped[1]), later=timedelta(minutes=5))
    assert run(site) == 0
    j = journal(site)
    *_, again = j.surfacings("unit_1033")
    assert again.rejected is None and j.last_surfacing("unit_1033").id == again.id
    [anchor] = j.decisions("unit_1033", "fix re-anchored")
    assert "two fixes in a row put the glider here" in anchor["reason"]
    assert j.plans("unit_1033")[-1].surfacing_id == again.id
    j.close()
    assert site.goto.exists() and site.goto.read_bytes() != sent
    assert [a["state"] for a in implausible_alerts(site)] == ["raised", "cleared"]


@pytest.mark.parametrize("north_km, doubted", [(20, False), (40, True)])
def test_reach_is_judged_with_the_currents_the_glider_reported_not_the_strongest_anywhere(
        site, real_logs, capsys, north_km, doubted):
    """4.6 h at 0.3 m/s in the weak currents unit_1033 reports: 20 km is possible, 40 km is not
    (it was, against the 3 m/s limit: 69 km)."""
    from engine.geo import destination

    site.write_config(mode="autonomous", safety={"max_first_waypoint_km": 30, "max_leg_km": 50,
                                                 "operating_area": NORTH_SEA})
    site.drop_log(real_logs[0])                                    # 61.4585 N 2.4686 E
    assert run(site) == 0
    lat, lon = destination(61.45848, 2.46862, 0.0, north_km * 1000.0)
    drop_edited(site, real_logs[1], position=(float(lat), float(lon)))
    assert run(site) == 0
    j = journal(site)
    _, second = j.surfacings("unit_1033")
    assert bool(second.rejected) is doubted, second.rejected
    j.close()
