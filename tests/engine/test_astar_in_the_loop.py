"""planner: astar in the loop: the engine plans a route at every surfacing, the simulated glider flies it.

A reduced jet crossing (50 km across a 0.2 m/s jet 20 km wide in a rotary M2 tide,
a 120-cell grid) built from config/bench-jet-crossing.yaml, so a pilot's numbers
come out in seconds: the arrival the first plan predicted is the arrival flown,
flow-cancelling tracking arrives well after it, and the route is in the journal,
`genios engine status`, the TUI's snapshot and `genios route`.
"""
from __future__ import annotations

import json
from dataclasses import replace

import pytest
import yaml

from engine.cli import main
from engine.config import load_config
from engine.control.snapshot import build_snapshot
from engine.utc import from_epoch_s
from engine.geo import destination
from engine.journal.store import Journal
from engine.simulate.virtual import prepare, simulate
from tests_paths import CONFIG_DIR

CENTRE = (32.0, -65.0)
HALF_KM = 25         # the start this far west of the jet's axis, the target as far east
HOURS = 56           # it arrives after about 50 h (13 surfacings, each planning A* again)
TRACK_HOURS = 68     # flow-cancelling tracking, after about 62 h


def _at(bearing, km):
    lat, lon = destination(*CENTRE, bearing, km * 1000.0)
    return [round(float(lat), 5), round(float(lon), 5)]


@pytest.fixture(scope="module")
def reduced(tmp_path_factory):
    raw = yaml.safe_load((CONFIG_DIR / "bench-jet-crossing.yaml").read_text())
    d = tmp_path_factory.mktemp("astar")
    g = raw["gliders"][0]
    raw["state_dir"] = str(d / "state")
    g["dockserver"]["path"] = str(d / "dockserver")
    g["mission"].update(target=_at(90, HALF_KM), astar={"cells": 120, "refine": 1, "horizon_days": 5})
    g["flow"]["fields"][1]["width_m"] = 10000
    south, north, east, west = _at(180, 60)[0], _at(0, 60)[0], _at(90, 60)[1], _at(270, 60)[1]
    g["safety"]["operating_area"] = [[south, west], [north, west], [north, east], [south, east]]
    sim = raw["simulation"]["gliders"][0]
    sim.update(start=_at(270, HALF_KM), flow=g["flow"])
    sim["goto"]["waypoints"] = [g["mission"]["target"]]
    path = d / "reduced.yaml"
    path.write_text(yaml.safe_dump(raw))
    config = load_config(path)
    astar = simulate(config, HOURS, d / "run-astar")[0]
    tracking = replace(config, gliders=tuple(replace(gl, mission=replace(gl.mission, planner="track"))
                                             for gl in config.gliders))
    track = simulate(tracking, TRACK_HOURS, d / "run-track")[0]
    return {"path": path, "config": config, "dir": d, "astar": astar, "track": track}


def _plans(reduced):
    journal = Journal(reduced["dir"] / "run-astar" / "state" / "journal.sqlite", create=False, readonly=True)
    try:
        return journal.plans("bench-jet")
    finally:
        journal.close()


def test_the_glider_arrives_when_the_first_plan_said_it_would(reduced):
    first = _plans(reduced)[0]
    route = first.details["route"]
    assert first.planner == "astar" and route["feasible"]
    assert reduced["astar"].time_to_target_h == pytest.approx(route["arrival_time_h"], rel=0.01)


def test_the_route_beats_flow_cancelling_tracking_by_8_percent(reduced):
    astar, track = reduced["astar"].time_to_target_h, reduced["track"].time_to_target_h
    assert astar is not None and track is not None
    assert astar <= 0.92 * track


def test_every_surfacing_replans_from_the_actual_fix(reduced):
    plans = _plans(reduced)
    arrival = [p.details["route"]["arrival"] for p in plans if p.created_at.timestamp() <
               reduced["config"].simulation.start_time_s + reduced["astar"].time_to_target_h * 3600]
    assert len(arrival) >= 11
    starts = {tuple(p.details["route"]["path"][0].values())[:2] for p in plans[:11]}
    assert len(starts) == 11                       # each route starts at that surfacing's fix
    assert all(p.state == "delivered" for p in plans[:11])


def test_status_and_the_tui_show_the_route_and_its_arrival(reduced, capsys):
    state = reduced["dir"] / "run-astar" / "state"
    assert main(["engine", "status", "--config", str(reduced["path"]), "--state-dir", str(state), "--json"]) == 0
    status = json.loads(capsys.readouterr().out)
    route = status["gliders"][0]["last_plan"]["route"]
    assert route["feasible"] and route["points"] and route["arrival"]
    assert main(["engine", "status", "--config", str(reduced["path"]), "--state-dir", str(state)]) == 0
    assert "route: arrives" in capsys.readouterr().out
    cfg = prepare(reduced["config"], reduced["dir"] / "run-astar")
    snap = build_snapshot(cfg, now=from_epoch_s(cfg.simulation.start_time_s + HOURS * 3600))
    plan = snap["gliders"][0]["plan"]
    assert len(plan["route"]) >= 2 and plan["arrival"]


def test_route_command_plans_from_the_last_fix_and_from_the_start(reduced, capsys):
    state = reduced["dir"] / "run-astar" / "state"
    assert main(["route", "--config", str(reduced["path"]), "--state-dir", str(state), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["from"] == "last fix" and out["planner"] == "astar"
    assert main(["route", "--config", str(reduced["path"]), "--state-dir", str(reduced["dir"] / "nothing"),
                 "--json"]) == 0
    fresh = json.loads(capsys.readouterr().out)
    assert {"planner", "feasible", "reason", "arrival_time_h", "path", "waypoints", "compute_s"} <= set(fresh)
    assert fresh["from"] == "simulation start" and fresh["feasible"]
    assert fresh["path"][0]["lat"] == pytest.approx(_at(270, HALF_KM)[0], abs=1e-4)
    first = _plans(reduced)[0].details["route"]
    assert fresh["arrival_time_h"] == pytest.approx(first["arrival_time_h"], rel=1e-6)
    assert main(["route", "--config", str(reduced["path"]), "--state-dir", str(reduced["dir"] / "nothing"),
                 "--planner", "track", "--json"]) == 0
    track = json.loads(capsys.readouterr().out)
    assert track["planner"] == "track" and track["arrival_time_h"] > fresh["arrival_time_h"]
