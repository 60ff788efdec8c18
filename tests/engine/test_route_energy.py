"""`genios route --objective energy --speeds`: what a pilot asks of the energy objective, and what the loop refuses.

A goto file cannot command a speed (the mission's yo and pitch settings set it), so
config validation refuses other astar speeds_mps with planner: astar; with planner:
track (the route only for `genios route`) they are accepted, and `genios route`
reports the route's own arrival and energy, saying the glider model did not fly it.
"""
from __future__ import annotations

import json

import pytest
from hypothesis import given
from hypothesis import strategies as st

from engine.cli import main
from engine.commands.route import route_lines
from engine.config import load_config
from engine.errors import ConfigError
from tests.engine.jet_crossing import jet_crossing_config


def _config(tmp_path, planner="astar", **astar):
    return jet_crossing_config(tmp_path, {"planner": planner,
                                          "astar": {"cells": 40, "refine": 1, "horizon_days": 10, **astar}},
                               half_height_km=20)


def test_the_loop_refuses_speeds_a_goto_file_cannot_command(tmp_path):
    with pytest.raises(ConfigError) as e:
        load_config(_config(tmp_path, objective="energy", speeds_mps=[0.2, 0.3]))
    line = str(e.value)
    assert "\n" not in line
    assert "mission.astar.speeds_mps" in line and "cannot command a speed" in line and "genios route" in line
    with pytest.raises(ConfigError, match="speeds_mps"):
        load_config(_config(tmp_path, speeds_mps=[0.25]))          # one speed, not the glider's 0.3
    # the glider's own speed, and any speeds with planner: track, are fine
    assert load_config(_config(tmp_path, objective="energy", speeds_mps=[0.3])).gliders[0].mission.astar.objective \
        == "energy"
    cfg = load_config(_config(tmp_path, planner="track", objective="energy", speeds_mps=[0.2, 0.3, 0.4]))
    assert cfg.gliders[0].mission.astar.speeds_mps == (0.2, 0.3, 0.4)


def test_route_reports_the_energy_of_the_energy_route_and_of_the_time_route(tmp_path, capsys):
    path = _config(tmp_path)
    nothing = str(tmp_path / "nothing")
    assert main(["route", "--config", str(path), "--state-dir", nothing, "--json"]) == 0
    timed = json.loads(capsys.readouterr().out)
    assert timed["objective"] == "time" and timed["speeds_mps"] == [0.3] and timed["feasible"]
    # at the glider's one speed the energy is its power over a cycle x the predicted arrival
    assert timed["energy_kJ"] == pytest.approx(2.7990 * timed["arrival_time_h"] * 3.6, rel=1e-3)
    speeds = ["--speeds", "0.2,0.25,0.35"]        # none of them the glider's 0.3 m/s
    assert main(["route", "--config", str(path), "--state-dir", nothing, "--objective", "time", *speeds,
                 "--json"]) == 0
    fastest = json.loads(capsys.readouterr().out)
    assert fastest["speeds_mps"] == [0.35]                   # time-optimal: the fastest speed all the way
    assert main(["route", "--config", str(path), "--state-dir", nothing, "--objective", "energy", *speeds,
                 "--json"]) == 0
    energy = json.loads(capsys.readouterr().out)
    assert energy["objective"] == "energy" and energy["feasible"], energy["reason"]
    assert energy["energy_kJ"] < 0.9 * fastest["energy_kJ"]
    assert energy["route_arrival_time_h"] > 1.1 * fastest["route_arrival_time_h"]
    assert min(energy["speeds_mps"]) < 0.35
    # the glider model flies one speed (the goto file cannot set one): the arrival is the route's own, and it says so
    assert energy["arrival_time_h"] is None and fastest["arrival_time_h"] is None
    assert energy["energy_kJ"] == energy["route_energy_kJ"]
    assert any("cannot command a speed" in w for w in energy["warnings"])
    # the text a pilot reads says the same (the same object rendered: flying the route again would only repeat it)
    text = "\n".join(route_lines(energy))
    assert f"arrives after {energy['route_arrival_time_h']:g} h, {energy['energy_kJ']:g} kJ (energy-optimal" in text


@given(st.lists(st.floats(min_value=0.0, max_value=3.0, allow_nan=False), min_size=1, max_size=8))
def test_speeds_option_reads_back_what_was_written_or_refuses_it(speeds):
    import argparse

    from engine.commands.route import _speeds
    from engine.gplan.model import FASTEST_SPEED_MPS, SLOWEST_SPEED_MPS

    text = ",".join(repr(v) for v in speeds)
    good = len(speeds) <= 6 and all(SLOWEST_SPEED_MPS <= v <= FASTEST_SPEED_MPS for v in speeds)
    if good:
        assert _speeds(text) == tuple(speeds)
    else:
        with pytest.raises(argparse.ArgumentTypeError):
            _speeds(text)
