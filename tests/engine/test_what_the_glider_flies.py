"""What the glider flies, who sent it, and where the engine predicts it next: in the journal and in status."""
from __future__ import annotations

import json

from engine.cli import main
from engine.config import load_config
from engine.journal.store import Journal
from engine.run.status import engine_status, format_status


def run(site) -> int:
    return main(["engine", "run", "--once", "--config", str(site.config)])


def test_genios_plan_the_glider_takes_is_what_it_flies_and_the_next_fix_is_measured_against_it(site, real_logs):
    site.write_config(mode="autonomous")
    site.drop_log(real_logs[0])
    assert run(site) == 0
    status = engine_status(load_config(site.config))
    g = status["gliders"][0]
    assert g["flying"]["source"] == "genios" and g["flying"]["plan_id"] == 1
    assert "flying: GENIoS plan #1: " in format_status(status) and "sent by GENIoS (plan #1, verified)" in \
        format_status(status)
    assert g["vehicle"]["learned"] is False and "as configured" in format_status(status)
    site.drop_log(real_logs[1])                          # 4.6 h later: measured against that prediction
    assert run(site) == 0
    j = Journal(site.state / "journal.sqlite", readonly=True)
    [first, second] = j.surfacings("unit_1033")
    assert second.predicted_lat is not None and second.predicted_from_plan == 1
    said = [json.loads(d["details"]) for d in j.decisions("unit_1033", "surfacing")][-1]
    assert said["flying"]["source"] == "genios" and said["miss_m"] > 0 and "speed_mps" in said
    j.close()


def test_without_genios_plan_the_glider_flies_toward_the_waypoint_it_reports(site, real_logs):
    site.write_config(mode="dry_run")                     # nothing is sent: the glider flies its own list
    site.drop_log(real_logs[0])
    assert run(site) == 0
    g = engine_status(load_config(site.config))["gliders"][0]
    assert g["flying"]["source"] == "c_wpt" and g["flying"]["waypoints"] == [[61.25, 2.75]]
    assert "its active waypoint (c_wpt) only" in g["flying"]["line"]
    site.drop_log(real_logs[1])
    assert run(site) == 0
    j = Journal(site.state / "journal.sqlite", readonly=True)
    _, second = j.surfacings("unit_1033")
    assert second.predicted_lat is not None and second.predicted_from_plan is None   # predicted all the same
    j.close()
