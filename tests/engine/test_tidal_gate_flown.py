"""The tidal gate flown: plans that turn within a dive pass the gate, and gsim's glider turns and arrives.

config/bench-tidal-gate.yaml as shipped (a 10 km crossing of a channel that floods at 1.5 m/s), the
engine planning A* at every surfacing. The first plan's goto file turns within its first dive
(engine.gplan.turn): its waypoint 1 is achieved by dead reckoning mid-dive. What the world says:
the plans it dives with are delivered and none is refused by the gate, the simulated glider's dialog says
it dived steering for waypoint 1 and surfaced having achieved it, and it comes within the target's
radius in about 12.1 h, against 12.25 h flown on one heading a dive and the continuous optimum's
12.02 h (bench_astar.py; gsim's surfacings last a few minutes longer than the plans').
"""
from __future__ import annotations

import pytest

from engine.cli import main
from engine.config import load_config
from engine.geo import distance_m
from engine.journal.store import Journal
from engine.simulate.virtual import simulate
from tests_paths import CONFIG_DIR


@pytest.fixture(scope="module")
def flown(tmp_path_factory):
    d = tmp_path_factory.mktemp("tidal-gate")
    run = simulate(load_config(CONFIG_DIR / "bench-tidal-gate.yaml"), 14, d)[0]
    journal = Journal(d / "state" / "journal.sqlite", create=False, readonly=True)
    try:
        yield run, journal.plans("bench-tide"), journal.surfacings("bench-tide")
    finally:
        journal.close()


def test_the_first_plan_turns_mid_dive_and_the_glider_does(flown):
    run, plans, surfacings = flown
    first = plans[0]
    assert "a turn within the first dive" in first.details["route"]["reason"]
    turn_point = first.details["waypoints"][0]
    # the glider's own reports: it dives steering for the turn point, and surfaces having achieved it (its next
    # list, taken at that surfacing, is steered for by then)
    dived, surfaced = surfacings[0], surfacings[1]
    steering = (dived.sensor_value("c_wpt_lat"), dived.sensor_value("c_wpt_lon"))
    achieved = (surfaced.sensor_value("x_last_wpt_lat"), surfaced.sensor_value("x_last_wpt_lon"))
    assert distance_m(*steering, *turn_point) < 20.0
    assert distance_m(*achieved, *turn_point) < 20.0


def test_every_plan_is_delivered_and_the_glider_arrives_within_a_percent_of_the_optimum(flown):
    run, plans, _ = flown
    states = [(p.id, p.state) for p in plans]
    assert len(plans) >= 3 and all(p.state == "delivered" for p in plans[:3]), states   # the three dives' plans
    assert not any(p.state == "refused" for p in plans), states
    assert run.time_to_target_h is not None and run.time_to_target_h <= 12.015 * 1.01


def test_genios_route_tells_the_pilot_that_waypoint_1_is_a_turn_point(tmp_path, capsys):
    common = ["route", "--config", str(CONFIG_DIR / "bench-tidal-gate.yaml"), "--state-dir", str(tmp_path / "none")]
    assert main(common) == 0
    text = capsys.readouterr().out
    assert "  turns within the first dive: waypoint 1 is a turn point the glider achieves by dead reckoning " \
           "mid-dive, then it heads for waypoint 2" in text
    assert main([*common, "--planner", "track"]) == 0       # a plan with no turn says nothing of one
    assert "turns within the first dive" not in capsys.readouterr().out

