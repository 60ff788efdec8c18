"""A simulated glider that is not the engine model's twin: what is configured is what it does.

Each imperfection is measured twice over many dives: from gsim's own truth record
(`dives`, `missed_calls`) and from the dialog logs alone, parsed back as the engine
parses them, the way one would on a real glider (sunfish 2022: the through-water
speed from two consecutive fixes and the current the glider reported).
"""
from __future__ import annotations

import math
import statistics

import numpy as np
import pytest

from gsim_helpers import fly, glider_spec, log_paths, sim_config
from engine.geo import LocalFrame
from engine.gsim.glider import SimulatedGlider
from engine.slocum.dialog import parse_log_files
from engine.slocum.goto import format_goto, make_goto

START = (31.40, -80.87)
SPEED = 0.15 / math.tan(math.radians(28.5))     # the dive: settings' through-water speed, 0.276 m/s
SURFACE_S = 12 * 60.0
# fix to fix, the twin's: the 4 h timer, the climb from wherever the yo was then, the time up there
INTERVAL_S = sim_config().gliders[0].dive.underwater_s(4 * 3600.0) + SURFACE_S
SHIPPED = {"speed_spread_mps": 0.032, "compass_bias_deg": 3.0, "compass_spread_deg": 1.0,
           "underwater_time_spread": 0.065, "missed_surfacing_probability": 0.05}
DIVES = {**SHIPPED, "missed_surfacing_probability": 0.0}
# far to the east in still water: a straight run of hundreds of dives, nothing but the glider moving
FAR_EAST = [START[0], START[1] + 12.0]


def _tree(root) -> dict:
    return {p.relative_to(root).as_posix(): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


def _pairs(root):
    """Consecutive logged surfacings (a, b) and what the logs say of the dive between them."""
    frame = LocalFrame(*START)
    parsed = parse_log_files(log_paths(root))
    assert parsed.warnings == []
    out = []
    for a, b in zip(parsed.surfacings, parsed.surfacings[1:]):
        dt = (b.fix_time - a.fix_time).total_seconds()
        ax, ay = (float(v) for v in frame.to_xy(a.lat, a.lon))
        bx, by = (float(v) for v in frame.to_xy(b.lat, b.lon))
        gx, gy = bx - ax, by - ay                                 # made good, fix to fix
        vx, vy = b.depth_averaged_current                         # what it says the water did
        # ... over its dead reckoning, from its last fix before the dive (30 s before diving) to
        # this one (30 s after surfacing); in still water it did not drift while up there
        span = dt - SURFACE_S + 60.0
        wx, wy = gx - vx * span, gy - vy * span                   # so, through the water (by its compass)
        turn = (math.degrees(math.atan2(gx, gy) - math.atan2(wx, wy)) + 180.0) % 360.0 - 180.0
        out.append({"dt": dt, "underwater": dt - SURFACE_S, "speed": math.hypot(wx, wy) / (dt - SURFACE_S),
                    "turn": turn, "current": math.hypot(vx, vy), "m_avg_speed": b.sensor_value("m_avg_speed"),
                    "inflections": b.sensor_value("m_tot_num_inflections") - a.sensor_value("m_tot_num_inflections")})
    return out


def test_imperfections_off_is_the_exact_twin_byte_for_byte(tmp_path, grays_reef_flow):
    imperfect = {**SHIPPED, "missed_surfacing_probability": 0.3}
    absent = fly(sim_config(glider_spec(flow=grays_reef_flow)), tmp_path / "absent", 30)
    zeros = fly(sim_config(glider_spec(flow=grays_reef_flow, imperfections={k: 0 for k in SHIPPED})),
                tmp_path / "zeros", 30)
    on_sim = sim_config(glider_spec(flow=grays_reef_flow, imperfections=imperfect))
    twin = fly(on_sim.twin(), tmp_path / "twin", 30)
    on = fly(on_sim, tmp_path / "on", 30)
    logs = _tree(tmp_path / "absent")
    assert len([k for k in logs if k.endswith(".log")]) == 8
    assert _tree(tmp_path / "zeros") == logs and _tree(tmp_path / "twin") == logs
    assert _tree(tmp_path / "on") != logs
    for sim in (absent, zeros, twin):
        g = sim.gliders[0]
        assert g.missed_calls == [] and {d.speed_mps for d in g.dives} == {SPEED}
        assert {d.compass_error_deg for d in g.dives} == {0.0}
    assert len({d.speed_mps for d in on.gliders[0].dives}) == len(on.gliders[0].dives)


def test_same_seed_same_imperfect_run_byte_for_byte(tmp_path, grays_reef_flow):
    spec = glider_spec(flow=grays_reef_flow, imperfections=SHIPPED)
    a = fly(sim_config(spec, seed=7), tmp_path / "a", 48).gliders[0]
    # a driver stepping every 7 minutes instead of jumping from event to event
    sim = sim_config(spec, seed=7)
    b = SimulatedGlider.from_config(sim, "usf-sam", tmp_path / "b")
    t = sim.start_time_s
    while t < sim.start_time_s + 48 * 3600:
        t = min(t + 420.0, sim.start_time_s + 48 * 3600)
        b.advance(t)
    c = fly(sim_config(spec, seed=8), tmp_path / "c", 48).gliders[0]
    assert _tree(tmp_path / "a") == _tree(tmp_path / "b")
    assert [d.speed_mps for d in a.dives] == [d.speed_mps for d in b.dives]
    assert [d.speed_mps for d in a.dives] != [d.speed_mps for d in c.dives]


def test_speed_compass_and_dive_length_spread_as_configured_in_the_truth_and_in_the_logs(tmp_path):
    spec = glider_spec(imperfections=DIVES, goto={"waypoints": [FAR_EAST]})
    glider = fly(sim_config(spec, seed=2023), tmp_path, 800).gliders[0]
    dives, pairs = glider.dives[:-1], _pairs(tmp_path)       # the last dive has not surfaced yet
    assert len(dives) == len(pairs) >= 180 and glider.missed_calls == []
    n = len(dives)

    # the truth: per-dive draws about the configured values
    speeds = np.array([d.speed_mps for d in dives])
    assert abs(speeds.mean() - SPEED) < 3 * 0.032 / math.sqrt(n)
    assert speeds.std() == pytest.approx(0.032, rel=0.2)
    errors = np.array([d.compass_error_deg for d in dives])
    assert abs(errors.mean() - 3.0) < 3 * 1.0 / math.sqrt(n) and errors.std() == pytest.approx(1.0, rel=0.2)
    timers = np.array([d.climb_from_s for d in dives]) / (4 * 3600.0)
    assert abs(timers.mean() - 1.0) < 3 * 0.065 / math.sqrt(n) and timers.std() == pytest.approx(0.065, rel=0.2)

    # the logs, dive by dive: the speed the fixes and the reported current imply, the speed it
    # printed (it measures its own), the turn between made-good and dead-reckoned, the time down
    for d, p in zip(dives, pairs):
        assert p["speed"] == pytest.approx(d.speed_mps, abs=0.002)
        assert p["m_avg_speed"] == pytest.approx(d.speed_mps, abs=1e-12)
        assert p["turn"] == pytest.approx(d.compass_error_deg, abs=0.4)
        assert p["underwater"] == pytest.approx(d.underwater_s, abs=2.0)
    # ... and over all of them, the configured spread: p10-p90 is the speed +- 1.28 sigma
    p10, p90 = np.percentile([p["speed"] for p in pairs], [10, 90])
    assert p10 == pytest.approx(SPEED - 1.2816 * 0.032, abs=0.35 * 0.032)
    assert p90 == pytest.approx(SPEED + 1.2816 * 0.032, abs=0.35 * 0.032)
    turns = [p["turn"] for p in pairs]
    assert statistics.mean(turns) == pytest.approx(3.0, abs=0.3) and statistics.stdev(turns) == pytest.approx(1.0, rel=0.25)
    down = np.array([p["underwater"] for p in pairs])
    assert down.std() / down.mean() == pytest.approx(0.065, rel=0.25)
    # in still water the glider reports a current: its estimate has absorbed the compass error,
    # about speed x (3 deg in radians) = 0.014 m/s, as a real glider's would
    assert statistics.median(p["current"] for p in pairs) == pytest.approx(SPEED * math.radians(3.0), rel=0.3)


def test_with_every_yos_the_yo_count_is_drawn_and_the_logs_count_it(tmp_path):
    spec = glider_spec(surfacing={"every_yos": 10}, imperfections={"underwater_time_spread": 0.1},
                       goto={"waypoints": [FAR_EAST]})
    del spec["surfacing"]["every_min"]
    glider = fly(sim_config(spec, seed=5), tmp_path, 240).gliders[0]
    dives, pairs = glider.dives[:-1], _pairs(tmp_path)
    assert len(dives) == len(pairs) >= 150
    yos = np.array([d.yos for d in dives])
    assert abs(yos.mean() - 10) < 0.2 and yos.std() == pytest.approx(1.0, rel=0.25)
    assert len(set(yos)) >= 5
    # each yo is a bottom and a top inflection; the final climb has no top
    assert [(p["inflections"] + 1) / 2 for p in pairs] == list(yos)
    # the time under water follows the yos: one yo period each
    period = 2 * (30 - 3) / 0.15
    for d, p in zip(dives, pairs):
        assert p["underwater"] == pytest.approx(30 / 0.15 * 2 + (d.yos - 1) * period, abs=2.0)


def test_missed_calls_come_at_the_configured_rate_and_leave_no_log(tmp_path):
    spec = glider_spec(imperfections={"missed_surfacing_probability": 0.25}, goto={"waypoints": [FAR_EAST]})
    glider = fly(sim_config(spec, seed=11), tmp_path, 1000).gliders[0]
    missed, called = glider.missed_calls, glider.surfacings
    after_a_dive = len(missed) + len(called) - 1                 # the call at deployment always connects
    assert after_a_dive >= 230
    assert len(missed) / after_a_dive == pytest.approx(0.25, abs=3 * math.sqrt(0.25 * 0.75 / after_a_dive))
    assert all(not m.called and m.log_file == "" for m in missed)
    # the logs: one per call that connected, none for the others
    names = [p.name for p in log_paths(tmp_path)]
    assert names == [r.log_file for r in called]
    # seen from the logs, a missed call is a gap of one more interval: the next call comes
    # one interval after the missed one, and every gap is a whole number of intervals
    gaps = [p["dt"] / INTERVAL_S for p in _pairs(tmp_path)]
    assert all(abs(g - round(g)) < 1e-3 for g in gaps)
    assert sum(round(g) - 1 for g in gaps) == len(missed)
    fixes = sorted([r.time_s for r in called] + [r.time_s for r in missed])
    assert np.allclose(np.diff(fixes), INTERVAL_S, atol=1.0)


def test_a_missed_call_takes_nothing_from_to_glider_and_the_next_call_does(tmp_path):
    frame = LocalFrame(*START)
    lat, lon = (float(v) for v in frame.to_latlon(0.0, -20000.0))
    sim = sim_config(glider_spec(gps_noise_m=0, imperfections={"missed_surfacing_probability": 0.5}), seed=1)
    glider = SimulatedGlider.from_config(sim, "usf-sam", tmp_path)
    queued = tmp_path / "usf-sam" / "to-glider" / "goto_l10.ma"
    while not any(e.kind == "resumed" for e in glider.events):      # the first call, at deployment
        glider.advance(glider.next_event_time_s())
    queued.write_text(format_goto(make_goto([(lat, lon)])))
    while len(glider.surfacings) < 2:
        glider.advance(glider.next_event_time_s())
    glider.advance(glider.surfacings[-1].time_s + SURFACE_S)
    # seed 1: the second surfacing's call fails, the third connects
    assert [m.number for m in glider.missed_calls] == [2] and glider.surfacings[1].number == 3
    kinds = [e.kind for e in glider.events]
    assert kinds.count("call_failed") == 1 and kinds.count("connected") == 2
    assert [e.kind for e in glider.events if e.kind == "file_received"] == ["file_received"]
    taken = next(e for e in glider.events if e.kind == "file_received")
    assert taken.time_s > glider.surfacings[1].time_s and not queued.exists()
    assert glider.surfacings[1].time_s - glider.missed_calls[0].time_s == pytest.approx(INTERVAL_S, abs=1.0)
    assert len(log_paths(tmp_path)) == 2
    # between the calls it flew the list it had: toward the first waypoint, not the new one
    first, missed, second = glider.surfacings[0], glider.missed_calls[0], glider.surfacings[1]
    (x0, y0), (x1, y1), (x2, y2) = (
        (float(c) for c in frame.to_xy(r.true_lat, r.true_lon)) for r in (first, missed, second))
    assert x2 - x0 > 2 * 0.9 * SPEED * 4 * 3600 and abs(y2 - y0) < 0.2 * (x2 - x0)
    assert x1 - x0 == pytest.approx((x2 - x0) / 2, rel=0.05)
