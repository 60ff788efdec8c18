"""Never later than naive to the mooring, whatever the forecast gets wrong (issue 21, the time-to-target rows).

The case, reduced: the sweep's `amp4x` (the forecast's tide four times the truth's), the imperfect
glider, the mooring moved 35 km along the shipped transit so the run is 45 h. On main the first
two dives flew flow-cancelling headings across a tide the forecast made up before anything had
measured it, and the glider came within the radius at 43.5 h against naive's 41.25 h (1.05).
Now a transit on a forecast no surfacing has measured against the glider's own current is flown
as naive (`engine.gplan.choice.plan_transit`), and so is one its own prediction says is slower.
"""
from __future__ import annotations

import dataclasses

import pytest

from engine.flow.spec import flow_from_spec
from engine.gplan.model import GliderModel
from engine.journal.store import Journal
from engine.simulate.virtual import prepare, simulate
from tests.engine.shelf import RESIDUAL, TIDE_4X, TRUTH, on_the_shelf

FORECAST_4X = {"type": "sum", "fields": [TIDE_4X, RESIDUAL]}   # the sweep's `amp4x`
MOORING = (31.3506, -80.5060)    # 35 km from the start along the shipped mooring's transit
HOURS = 45


@pytest.fixture(scope="module")
def flown(tmp_path_factory):
    runs = {}
    for key, planner in (("genios", None), ("naive", "naive")):
        workdir = tmp_path_factory.mktemp(key)
        config = on_the_shelf("mooring", FORECAST_4X, targets=(MOORING,))
        runs[key] = (simulate(config, HOURS, workdir, planner=planner)[0], prepare(config, workdir, planner))
    return runs


def test_a_forecast_tide_four_times_too_strong_gets_the_glider_to_its_mooring_no_later_than_naive(flown):
    genios, naive = flown["genios"][0], flown["naive"][0]
    assert naive.time_to_target_h is not None and genios.time_to_target_h is not None
    assert genios.time_to_target_h <= 1.03 * naive.time_to_target_h


def test_the_transit_waits_for_a_surfacing_to_measure_the_forecast_and_says_why(flown):
    _, config = flown["genios"]
    journal = Journal(config.journal_path, create=False, readonly=True)
    try:
        choices = journal.decisions("usf-sam", "planner choice")
        plans = journal.plans("usf-sam")
    finally:
        journal.close()
    assert choices[0]["reason"].startswith("flying the naive pilot to the target: no surfacing has yet measured "
                                           "the forecast against the glider's own current")
    assert plans[0].planner == "naive"
    # once GliADCIRC has learned the tide the forecast is trusted again and tracking flies the rest of the way
    assert any(p.planner == "track" for p in plans)


def test_a_transit_predicted_slower_than_heading_at_the_target_is_not_flown():
    """From the start, across the forecast's 0.8 m/s tide: flown only if its own prediction is no later than naive."""
    from engine.gplan.choice import plan_transit

    config = on_the_shelf("mooring", FORECAST_4X, targets=(MOORING,))
    g = config.gliders[0]
    model = GliderModel(speed_mps=0.28, surfacing_interval_s=4 * 3600, surface_time_s=720, waypoint_radius_m=100)
    flow = flow_from_spec(FORECAST_4X)
    start = config.simulation.start_time_s
    plan = plan_transit((31.40, -80.87), start, g.mission, 0, model, flow, 24 * 3600, None, rules=g.safety)
    hours = plan.choice.arrivals_h
    assert plan.planner == plan.choice.chosen
    assert (plan.planner == "naive") == (hours["naive"] < hours["track"] - 60 / 3600)
    assert plan.choice.reason.startswith("flying the naive pilot, not flow-cancelling tracking" if plan.planner ==
                                         "naive" else "flying flow-cancelling tracking: predicted no later")
    # on a line the tracker holds its line: no choice; but its first dive, before the glider has an estimate
    # to measure the forecast by, is naive's, and says so
    line = dataclasses.replace(g.mission, kind="line_control", targets=((31.40, -80.87), MOORING))
    assert plan_transit((31.40, -80.87), start, line, 1, model, flow, 24 * 3600, None, rules=g.safety).choice is None
    first = plan_transit((31.40, -80.87), start, line, 1, model, flow, 24 * 3600, None, rules=g.safety,
                         forecast_measured=False)
    assert first.planner == first.choice.chosen == "naive"
    assert first.choice.reason == ("flying the naive pilot along the line: the glider has no current estimate yet "
                                   "to measure the forecast by")


def test_station_keeping_from_outside_the_radius_aims_to_get_there_first_until_it_has_kept_station():
    """3 km NE of the mooring, 9 h into the shelf's tide: aiming up-tide for the lowest mean distance comes in
    later than aiming for the soonest arrival; once on station the mean distance decides again."""
    import math

    from engine.geo import LocalFrame
    from engine.gplan.tracking import plan_genios

    config = on_the_shelf("mooring", None, targets=(MOORING,))
    g = config.gliders[0]
    model = GliderModel(speed_mps=0.28, surfacing_interval_s=4 * 3600, surface_time_s=720, waypoint_radius_m=100)
    flow = flow_from_spec(TRUTH)
    target = (31.3000, -80.1333)
    mission = dataclasses.replace(g.mission, targets=(target,))
    lat, lon = LocalFrame(*target).to_latlon(3000 * math.sin(math.radians(45)), 3000 * math.cos(math.radians(45)))
    fix, t = (float(lat), float(lon)), config.simulation.start_time_s + 9 * 3600

    def planned(getting_there):
        plan = plan_genios(fix, t, mission, 0, model, flow, glider_current=(0.05, 0.09), rules=g.safety,
                           getting_there=getting_there)
        return (plan.arrival_s - t) / 3600.0, plan.legs[0].note

    arriving_h, note = planned(True)
    on_station_h, station_note = planned(False)
    assert arriving_h < on_station_h - 0.5
    assert note.startswith("station keeping") and "getting there: at the target in about" in note
    assert "getting there" not in station_note
