"""The route planner's energy objective (astar objective: energy, speeds_mps): joules a pilot can check.

Uniform flow has a closed form. Along a straight line against a head current f, a
glider diving at v (duty-cycle speed s(v) = v · dive / (dive + surface)) arrives after
T(v) = (D − r) / (s(v) − f) and uses E(v) = P(v) · T(v), P(v) its power averaged over a
surfacing cycle (engine.glider.energy). The slow speed is cheaper while
P_slow / (s_slow − f) < P_fast / (s_fast − f), i.e. below the head current

    f* = (P_fast · s_slow − P_slow · s_fast) / (P_fast − P_slow),

and the fast one above it (the slow one never arrives once f >= s_slow).
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

import pytest

from engine.flow.analytic import Uniform
from engine.glider.energy import SLOCUM
from engine.gplan.astar import AstarSettings, duty_speed, plan_route

sys.path.insert(0, str(Path(__file__).resolve().parent))
from jet_sea import GLIDER, at, jet_flow  # noqa: E402

SLOW, FAST = 0.2, 0.35


def closed_form(f, v, distance_m):
    """(hours, kJ) at speed v against a head current f along the line, or None if it never arrives."""
    s = duty_speed(GLIDER, v)
    if s <= f:
        return None
    t = distance_m / (s - f)
    return t / 3600.0, float(SLOCUM.mean_w(v, GLIDER)) * t / 1000.0


def crossover():
    ps, pf = (float(SLOCUM.mean_w(v, GLIDER)) for v in (SLOW, FAST))
    ss, sf = duty_speed(GLIDER, SLOW), duty_speed(GLIDER, FAST)
    return (pf * ss - ps * sf) / (pf - ps)


def test_the_crossover_current_is_where_the_two_speeds_cost_the_same():
    f = crossover()
    assert 0.05 < f < duty_speed(GLIDER, SLOW)            # a head current the slow speed still beats
    assert closed_form(f, SLOW, 1e4)[1] == pytest.approx(closed_form(f, FAST, 1e4)[1], rel=1e-9)


@pytest.mark.parametrize("head", [0.0, "below", "above", 0.15])
def test_energy_objective_picks_the_speed_the_closed_form_says(head):
    f = {"below": crossover() - 0.01, "above": crossover() + 0.01}.get(head, head)
    start, target = at(270, 15), at(90, 15)
    distance = 30_000.0 - 500.0
    settings = AstarSettings(cells=40, margin_km=10, refine=1, horizon_days=10, objective="energy",
                             speeds_mps=(SLOW, FAST))
    route = plan_route(start, 0.0, target, 500.0, GLIDER, Uniform(-f, 0.0), settings)   # flowing west: a head current
    assert route.feasible, route.reason
    options = {v: closed_form(f, v, distance) for v in (SLOW, FAST)}
    cheapest = min((v for v in options if options[v]), key=lambda v: options[v][1])
    assert cheapest == (SLOW if head in (0.0, "below") else FAST)
    assert set(route.leg_speeds_mps) == {cheapest}
    hours, kj = options[cheapest]
    assert route.energy_kj == pytest.approx(kj, rel=0.01)
    assert route.duration_h == pytest.approx(hours, rel=0.01)
    # the time objective over the same speeds always flies the fast one
    fastest = plan_route(start, 0.0, target, 500.0, GLIDER, Uniform(-f, 0.0),
                         AstarSettings(cells=40, margin_km=10, refine=1, horizon_days=10, speeds_mps=(SLOW, FAST)))
    assert set(fastest.leg_speeds_mps) == {FAST}
    assert fastest.duration_h == pytest.approx(options[FAST][0], rel=0.01)
    assert route.energy_kj <= fastest.energy_kj * (1 + 1e-9)


def test_a_horizon_too_short_for_the_slow_speed_makes_the_energy_route_faster():
    """Still water: the slow speed is cheapest, but 30 km at 0.19 m/s takes 43 h; in 36 h it must go faster."""
    start, target = at(270, 15), at(90, 15)
    slow_h, _ = closed_form(0.0, SLOW, 29_500.0)
    assert slow_h > 36
    route = plan_route(start, 0.0, target, 500.0, GLIDER, Uniform(0.0, 0.0),
                       AstarSettings(cells=40, margin_km=10, refine=1, horizon_days=1.5, objective="energy",
                                     speeds_mps=(SLOW, FAST)))
    assert route.feasible, route.reason
    assert route.duration_h <= 36.0
    assert FAST in route.leg_speeds_mps
    fast_h, fast_kj = closed_form(0.0, FAST, 29_500.0)
    assert route.energy_kj <= fast_kj * 1.001           # no more than flying fast all the way


def test_at_one_speed_energy_is_power_times_time_and_the_route_is_the_time_route():
    start, target = at(270, 20), at(60, 20)
    flow = Uniform(0.05, -0.08)
    timed = plan_route(start, 0.0, target, 500.0, GLIDER, flow, AstarSettings(cells=40, margin_km=10, refine=1))
    energy = plan_route(start, 0.0, target, 500.0, GLIDER, flow,
                        AstarSettings(cells=40, margin_km=10, refine=1, objective="energy"))
    assert energy.points == timed.points
    power = float(SLOCUM.mean_w(GLIDER.speed_mps, GLIDER))
    assert timed.energy_j == pytest.approx(power * (timed.arrival_s - timed.start_time_s), rel=1e-9)


def test_jet_crossing_energy_route_uses_less_energy_and_takes_longer_than_the_time_route():
    start, target = at(270, 40), at(90, 40)
    flow = jet_flow(0.2, 10_000)
    speeds = (0.2, 0.3, 0.4)
    common = dict(cells=40, margin_km=20, horizon_days=10, refine=1, speeds_mps=speeds)
    energy = plan_route(start, 0.0, target, 500.0, GLIDER, flow, AstarSettings(objective="energy", **common))
    timed = plan_route(start, 0.0, target, 500.0, GLIDER, flow, AstarSettings(objective="time", **common))
    assert energy.feasible and timed.feasible, (energy.reason, timed.reason)
    assert energy.energy_kj < 0.8 * timed.energy_kj          # the time route flies 0.4 m/s, at 5.3 W
    assert energy.duration_h > 1.3 * timed.duration_h
    assert set(timed.leg_speeds_mps) == {0.4}
    # it flies slower than the time route (here 0.3 m/s all the way, its headings optimised dive by dive:
    # cheaper than the grid's mix of 0.2 and 0.3 m/s legs)
    assert max(energy.leg_speeds_mps) < 0.4
    # never more energy than the best single speed flown time-optimally (at one speed energy = power x time)
    for v in speeds:
        single = plan_route(start, 0.0, target, 500.0, GLIDER, flow,
                            AstarSettings(objective="time", **{**common, "speeds_mps": (v,)}))
        if single.feasible:
            assert energy.energy_j <= single.energy_j * (1 + 1e-9)
    assert energy.reason and "energy-optimal over speeds 0.2, 0.3, 0.4 m/s" in energy.reason
    # every point's time is that of flying it: the energy is the legs' power x their times
    times = [p[2] for p in energy.points]
    legs = sum(float(SLOCUM.mean_w(v, GLIDER)) * (b - a)
               for v, a, b in zip(energy.leg_speeds_mps, times, times[1:]))
    assert math.isclose(legs, energy.energy_j, rel_tol=1e-9)
