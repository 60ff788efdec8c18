"""What the panes write, and which values stand out (out of their safe range: "alarm")."""
from __future__ import annotations

import copy
from datetime import timedelta

from engine.utc import parse_utc
from genios_tui.render.panes import flow_rows, plain, status_rows, surfacing_rows
from tests.tui.conftest import recorded_snapshot


def glider():
    snapshot = recorded_snapshot()
    return copy.deepcopy(snapshot["gliders"][0]), parse_utc(snapshot["time"])


def tagged(rows, tag):
    return [text for row in rows for text, t in row if t == tag]


def test_a_healthy_glider_has_nothing_standing_out():
    g, now = glider()
    rows = status_rows(g, now)
    assert tagged(rows, "alarm") == [] and tagged(rows, "warn") == []
    assert plain(rows)[1:4] == ["fix      31.37080N 80.57217W", "         30 min ago (05:29Z)",
                                "next     surfacing in 3 h 41 min"]


def test_values_out_of_their_safe_range_stand_out():
    g, now = glider()
    s = g["surfacing"]
    s.update(battery_v=9.6, charge_pct=12.0, vacuum_inhg=4.2, leak_v=1.1, aborts_since_reset=1,
             because="abort: leak detected [behavior abend]", device_errors=[5, 2, 0], current=[0.3, 0.3])
    rows = status_rows(g, now + timedelta(hours=7))
    assert set(tagged(rows, "alarm")) >= {"9.6 V", "12 %", "4.2 inHg", "1.10 V", "1", "7 h 30 min ago"}
    assert "surfacing overdue by 3 h 18 min" in tagged(rows, "alarm")
    assert {"2", "0.42 m/s toward 045"} <= set(tagged(rows, "warn"))


def test_a_refused_plan_and_a_rejected_fix_say_why_in_the_surfacing_log():
    g, _ = glider()
    g["surfacings"][0]["plan"] = {"id": 9, "state": "refused", "reason": "refused by the safety check: leg 2 "
                                  "leaves the operating area"}
    g["surfacings"][1]["rejected"] = "fix time is 7.7 h old, more than max_fix_age_h 6"
    rows = surfacing_rows(g)
    assert plain([rows[0]])[0].startswith("03-11 05:29Z42.4 km37 m#9 refused")
    assert ("#9 refused", "alarm") in rows[0] and rows[0][-1][0].endswith("leaves the operating area")
    assert ("not planned", "warn") in rows[1] and rows[1][-1][0] == "fix time is 7.7 h old, more than max_fix_age_h 6"


def test_the_flow_comparison_shows_the_next_12_h_then_each_surfacing_newest_first():
    g, _ = glider()
    rows = plain(flow_rows(g))
    c = g["flow_comparison"]
    assert rows[:4] == [" +12h" + rows[0][5:], " +9h" + rows[1][4:], " +6h" + rows[2][4:], " +3h" + rows[3][4:]]
    newest = c["rows"][-1]
    a, x = newest["glider"]["along"], newest["glider"]["cross"]
    assert rows[4].startswith(" 05:29Z" + f" {a:+.2f} {x:+.2f}".replace("0.", ".")), rows[4]
    assert len(rows) == 4 + len(c["rows"]) and rows[-1] == " 00:00Z -" + " -" * 2    # the first fix: no dive


def test_a_surfacing_where_glider_and_prediction_are_both_fast_is_marked():
    g, _ = glider()
    g["flow_comparison"]["rows"][-1]["warning"] = True
    rows = flow_rows(g)
    assert rows[4][0] == ("!05:29Z", "alarm") and all(tag == "alarm" for _, tag in rows[4][:3])
    assert not any(text.startswith("!") for row in rows[5:] for text, _ in row)


def test_the_list_the_glider_flies_says_who_sent_it_and_a_list_not_genios_stands_out():
    g, now = glider()
    g["flying"] = {"source": "echo", "file": "goto_l20.ma", "plan_id": None,
                   "sent_by": "sent by the dockserver, not by GENIoS (a pilot's or another tool's upload)"}
    g["vehicle"] = {"speed_mps": 0.243, "dives": 10, "learned": True}
    rows = status_rows(g, now)
    text = plain(rows)
    assert "flying   goto_l20.ma (it said so)  not GENIoS" in text and "not GENIoS" in tagged(rows, "warn")
    assert "vehicle  0.24 m/s learned from 10 dives" in text
    g["flying"] = {"source": "genios", "file": "goto_l10.ma", "plan_id": 12, "sent_by": "sent by GENIoS (plan #12)"}
    rows = status_rows(g, now)
    assert "flying   GENIoS plan #12  GENIoS" in plain(rows) and tagged(rows, "warn") == []


def test_with_planner_astar_the_glider_pane_says_which_plan_is_flown_and_why():
    g, now = glider()
    assert not any(line.startswith("planner") for line in plain(status_rows(g, now)))   # planner: track
    g["plan"]["choice"] = ("flying the naive pilot, not the A* route: its own prediction says the naive pilot "
                           "arrives sooner (astar 81.70 h; naive 79.05 h; track not within 81.72 h)")
    text = plain(status_rows(g, now))
    row = text.index(next(line for line in text if line.startswith("plan ")))
    assert text[row + 1] == "planner  " + g["plan"]["choice"]
