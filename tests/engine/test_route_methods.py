"""`genios route --planner astar|track|naive`: the route beside the baselines a pilot would otherwise fly.

The reduced jet crossing of config/bench-jet-crossing.yaml (80 km, the jet 10 km wide, no tide:
the naive pilot enters the target's circle; in a tide it keeps missing it by dead reckoning).
"""
from __future__ import annotations

import json

from engine.cli import main
from engine.commands.route import route_lines
from tests.engine.jet_crossing import CENTRE, jet_crossing_config


def _config(tmp_path):
    jet = {"type": "jet", "center": list(CENTRE), "toward_deg": 0, "peak_mps": 0.2, "width_m": 10000,
           "profile": "gaussian"}
    return jet_crossing_config(tmp_path, {"astar": {"cells": 40, "refine": 1, "horizon_days": 5}}, flow=jet,
                               half_height_km=25)


def _route(capsys, path, *extra):
    assert main(["route", "--config", str(path), "--state-dir", str(path.parent / "nothing"), *extra]) == 0
    return capsys.readouterr().out


def test_naive_astar_and_track_side_by_side_and_the_route_says_which_is_fastest(tmp_path, capsys):
    path = _config(tmp_path)
    naive = json.loads(_route(capsys, path, "--planner", "naive", "--json"))
    assert naive["planner"] == "naive" and naive["feasible"], naive["reason"]
    assert "naive pilot" in naive["reason"] and naive["waypoints"]
    # the naive pilot's waypoint is the target itself (within the first waypoint's limit: 30 km)
    assert naive["path"][0]["lat"] == naive["start"][0] and naive["arrival_time_h"] > 70
    track = json.loads(_route(capsys, path, "--planner", "track", "--json"))
    astar = json.loads(_route(capsys, path, "--json"))
    assert astar["planner"] == "astar" and astar["feasible"], astar["reason"]
    choice = astar["choice"]
    assert choice["chosen"] == "astar" and choice["arrival_time_h"]["astar"] == astar["arrival_time_h"]
    assert astar["arrival_time_h"] < naive["arrival_time_h"] < track["arrival_time_h"]
    # (a baseline is flown only until it can no longer beat the route: then "not within" that time)
    assert choice["arrival_time_h"]["naive"] in (None, naive["arrival_time_h"])
    assert choice["arrival_time_h"]["track"] is None and choice["flown_to_h"]["track"] >= astar["arrival_time_h"]
    assert choice["reason"].startswith("flying the A* route: predicted") and "\n" not in choice["reason"]
    assert f"  planner: {choice['reason']}" in route_lines(astar)     # the text a pilot reads says it too


def test_route_planner_astar_as_the_pilot_reads_it_and_the_old_method_still_works_with_a_note(tmp_path, capsys):
    path = _config(tmp_path)
    common = ["route", "--config", str(path), "--state-dir", str(tmp_path / "nothing")]
    assert main(common + ["--planner", "astar"]) == 0
    new = capsys.readouterr()
    lines = new.out.splitlines()
    assert lines[0].startswith("bench-jet: astar from the simulation start (") and lines[0].endswith("to target 1")
    assert any(line.startswith("  planner: flying the A* route: predicted") for line in lines)
    assert new.err == ""
    # the old spelling plans the same (the planning times differ), told once after it, on stderr (shown on the
    # naive pilot, whose plan is quick: the option is read before any planner runs)
    assert main(common + ["--planner", "naive"]) == 0
    naive = capsys.readouterr()
    assert main(common + ["--method", "naive"]) == 0
    old = capsys.readouterr()
    assert [x for x in old.out.splitlines() if "planned in" not in x] == \
        [x for x in naive.out.splitlines() if "planned in" not in x]
    assert naive.out.startswith("bench-jet: naive from the simulation start (")
    assert old.err == "genios route --method naive is now --planner naive (the old option still works)\n"
    assert main(common + ["--method", "naive", "--planner", "astar"]) == 2
    both = capsys.readouterr()
    assert both.out == "" and both.err == ("genios route: --method naive disagrees with --planner astar (--method is "
                                           "its old spelling): give --planner only\n")
