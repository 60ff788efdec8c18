"""The whole loop in simulation: gsim's glider and the real engine flying the Gray's Reef experiments."""
from __future__ import annotations

import dataclasses
import json

import pytest

from engine.cli import main
from engine.config import load_config
from engine.flow.analytic import Uniform
from engine.checks.safety import point_in_polygon
from engine.geo import distance_m
from engine.simulate.virtual import simulate
from engine.journal.store import Journal
from tests_paths import CONFIG_DIR

MOORING = CONFIG_DIR / "sim-grays-reef-mooring.yaml"
LINE = CONFIG_DIR / "sim-grays-reef-line.yaml"


def perfect_forecast(config):
    """The shipped configuration with the engine forecasting the simulator's true ocean exactly."""
    truth = {s.name: s.flow for s in config.simulation.gliders}
    return dataclasses.replace(config, gliders=tuple(
        dataclasses.replace(g, flow=truth[g.name]) for g in config.gliders))


def twin(config):
    """The simulated glider as the engine model's exact twin: the shipped imperfections off."""
    return dataclasses.replace(config, simulation=config.simulation.twin())


# The controllers' margins and the GPS-noise-sized prediction misses below are the twin's
# figures (the README's "twin" columns): with the shipped imperfections on, naive reached the
# mooring 15 min sooner on seed 2023 and a prediction misses by the dive's speed error
# (0.032 m/s x 4 h = 460 m, 1 sigma), which the engine's model cannot know.
@pytest.fixture(scope="module")
def mooring_runs(tmp_path_factory):
    config = twin(perfect_forecast(load_config(MOORING)))
    # 96 h: both arrive by 73 h (GENIoS 70.2 h, naive 72.3 h), and the last quarter is a day on station
    return {c: simulate(config, 96, tmp_path_factory.mktemp(c), planner=p)[0]
            for c, p in (("genios", "track"), ("naive", "naive"))}


@pytest.fixture(scope="module")
def line_runs(tmp_path_factory):
    config = twin(perfect_forecast(load_config(LINE)))
    return {c: simulate(config, 96, tmp_path_factory.mktemp(c), planner=p)[0]
            for c, p in (("genios", "track"), ("naive", "naive"))}


def test_virtual_mooring_genios_arrives_sooner_and_holds_tighter(mooring_runs):
    genios, naive = mooring_runs["genios"], mooring_runs["naive"]
    assert genios.time_to_target_h is not None and naive.time_to_target_h is not None
    assert genios.time_to_target_h < naive.time_to_target_h
    assert genios.mean_distance_m < 0.8 * naive.mean_distance_m


def test_line_control_genios_holds_the_line_tighter_and_completes_legs(line_runs):
    genios, naive = line_runs["genios"], line_runs["naive"]
    assert genios.cross_track_rms_m < 0.8 * naive.cross_track_rms_m
    assert genios.legs_completed >= 3 and genios.legs_completed >= naive.legs_completed


def test_every_surfacing_got_a_plan_and_the_glider_flew_it(mooring_runs, tmp_path):
    run = mooring_runs["genios"]
    assert len(run.surfacings) >= 22                     # 4-hourly over four days
    assert len(run.uploads) == len(run.surfacings)       # one verified upload per surfacing
    predicted = [s for s in run.surfacings if s["predicted_lat"] is not None]
    assert len(predicted) == len(run.surfacings) - 1     # all but the first came from a delivered plan
    # A perfect forecast: the engine's predicted surfacing lands within GPS-noise distance.
    errors = sorted(s["prediction_error_m"] for s in predicted)
    assert errors[len(errors) // 2] < 150


def test_a_forecast_error_shows_in_the_prediction_offsets(tmp_path):
    config = perfect_forecast(load_config(MOORING))
    blind = dataclasses.replace(config, gliders=tuple(
        dataclasses.replace(g, flow=Uniform(0.0, 0.0)) for g in config.gliders))
    perfect = simulate(config, 24, tmp_path / "perfect")[0]
    wrong = simulate(blind, 24, tmp_path / "blind")[0]

    def median_error(run):
        e = sorted(s["prediction_error_m"] for s in run.surfacings if s["prediction_error_m"] is not None)
        return e[len(e) // 2]

    # on the imperfect glider a perfect forecast still misses by the dive's own errors (its speed
    # alone: 460 m, 1 sigma, in transit); still water adds 2 km to them (5x on the twin)
    assert median_error(wrong) > 3 * median_error(perfect)


def test_simulate_command_json(capsys):
    assert main(["simulate", "--config", str(MOORING), "--hours", "12", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert {"surfacings", "uploads", "final_distance_m", "time_to_target_h", "mean_distance_m", "wall_s"} <= set(out)
    first = out["surfacings"][0]
    assert {"time", "lat", "lon", "predicted_lat", "predicted_lon"} <= set(first)
    assert first["lat"] == pytest.approx(31.40, abs=0.001)    # deployed at Gray's Reef
    assert len(out["surfacings"]) == 3 and len(out["uploads"]) == 3


def test_simulate_twin_flag_flies_the_exact_twin_on_its_regular_schedule(capsys):
    def fix_times(*extra):
        assert main(["simulate", "--config", str(MOORING), "--hours", "13", "--json", *extra]) == 0
        out = json.loads(capsys.readouterr().out)
        return [s["time"] for s in out["surfacings"]], out["missed_calls"]

    imperfect, missed = fix_times()
    regular, none = fix_times("--twin")
    # the twin surfaces every 4 h 12 min 40 s (the timer, the climb, the surface time), on the dot
    assert regular[:3] == ["2023-03-10T00:00:30Z", "2023-03-10T04:13:10Z", "2023-03-10T08:25:50Z"]
    assert none == [] and len(regular) == 4 and regular[3] == "2023-03-10T12:38:30Z"
    # the shipped glider does not: its dive lengths vary
    assert imperfect[0] == regular[0] and not set(imperfect[1:]) & set(regular[1:])


def test_simulate_line_command_reports_line_figures(capsys):
    """What a pilot reads off eight hours of the line: the glider leaves the first target along the line."""
    assert main(["simulate", "--config", str(LINE), "--hours", "8", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    (lat1, lon1), (lat2, lon2) = (31.3000, -80.1333), (31.1667, -80.0000)    # the line's two targets
    assert out["mission"] == "line_control"
    first, second = out["surfacings"]                       # a call at the start, one after a 4 h dive
    assert len(out["uploads"]) == 2
    assert distance_m(first["lat"], first["lon"], lat1, lon1) < 50               # deployed on the first target
    # 1.5 km along the line toward the second target after the dive (measured 1.52 km, far
    # short of the 20 km line): no leg completed yet, and the track stays near the line
    gained = distance_m(first["lat"], first["lon"], lat2, lon2) - distance_m(second["lat"], second["lon"], lat2, lon2)
    assert 1000 < gained < 3000, gained
    assert out["legs_completed"] == 0
    assert 0 < out["cross_track_rms_m"] < 1500, out["cross_track_rms_m"]      # measured 755 m


def test_simulate_refuses_a_config_without_simulation(tmp_path, capsys):
    cfg = tmp_path / "real.yaml"
    cfg.write_text("gliders:\n  - name: g\n    dockserver: {path: .}\n"
                   "    mission: {type: virtual_mooring, target: [31.3, -80.1]}\n")
    assert main(["simulate", "--config", str(cfg), "--hours", "1"]) == 2
    assert "no `simulation:` section" in capsys.readouterr().err


def _with_rules(config, **rules):
    return dataclasses.replace(config, gliders=tuple(
        dataclasses.replace(g, safety=dataclasses.replace(g.safety, **rules)) for g in config.gliders))


def _plan_states(workdir) -> list[str]:
    journal = Journal(workdir / "state" / "journal.sqlite")
    try:
        return [p.state for p in journal.plans("usf-sam")]
    finally:
        journal.close()


def test_with_six_km_limits_the_mooring_still_arrives_and_no_plan_is_refused(tmp_path):
    config = _with_rules(load_config(MOORING), max_first_waypoint_km=6, max_leg_km=6)
    run = simulate(config, 84, tmp_path)[0]
    states = _plan_states(tmp_path)
    assert len(states) == len(run.surfacings) and "refused" not in states
    assert run.time_to_target_h is not None and run.time_to_target_h < 84      # within 500 m
    assert len(run.uploads) == len(run.surfacings)


@pytest.fixture(scope="module")
def calls_failing(tmp_path_factory):
    """The shipped imperfections with a call in four failing, a perfect forecast, 96 h."""
    config = load_config(MOORING)
    sim = config.simulation
    imperfections = dataclasses.replace(sim.gliders[0].imperfections, missed_surfacing_probability=0.25)
    config = dataclasses.replace(config, simulation=dataclasses.replace(
        sim, gliders=(dataclasses.replace(sim.gliders[0], imperfections=imperfections),)))
    workdir = tmp_path_factory.mktemp("calls")
    run = simulate(perfect_forecast(config), 96, workdir)[0]
    journal = Journal(workdir / "state" / "journal.sqlite")
    try:
        return run, [r.fix_time for r in journal.surfacings("usf-sam")], journal.decisions("usf-sam", "forecast distrusted")
    finally:
        journal.close()


def test_the_imperfect_glider_is_flown_through_failed_calls(calls_failing):
    # the engine plans at every call it gets, the glider flies on without one, the mooring is reached
    run, seen, _ = calls_failing
    assert len(run.missed_calls) >= 3
    assert len(seen) == len(run.surfacings) and len(run.uploads) == len(run.surfacings)
    assert not set(run.missed_calls) & {s["time"] for s in run.surfacings}
    assert run.time_to_target_h is not None and run.time_to_target_h < 84


def test_a_failed_call_is_no_forecast_error(calls_failing):
    # the fix after a failed call comes a whole dive late: it is not measured against the prediction
    # made for the call that failed (it once was: a 4 km "miss", and a perfect forecast distrusted)
    _, _, distrusted = calls_failing
    assert distrusted == []


def test_an_exclusion_area_across_the_route_is_never_entered_and_no_plan_is_refused(tmp_path):
    # a 10 km box astride the straight line from Gray's Reef to the mooring, half way there
    zone = ((31.30, -80.55), (31.40, -80.55), (31.40, -80.45), (31.30, -80.45))
    config = _with_rules(load_config(MOORING), exclusion_areas=(zone,))
    run = simulate(config, 72, tmp_path)[0]
    assert "refused" not in _plan_states(tmp_path)
    lons = [lon for _, _, lon in run.track]
    assert min(lons) < -80.55 and max(lons) > -80.45          # it got past the box ...
    assert not any(point_in_polygon(lat, lon, zone) for _, lat, lon in run.track)   # ... never through it
