"""A glider whose compass reads off: its current estimates absorb the error, as a current across its
heading that reverses each time the line turns. GliADCIRC fits it as the glider's (engine.flow.gliadcirc)
and the planner flies it (engine.run.cycle._with_compass): its predictions land where the glider surfaces.

On the shipped line's first half, a perfect forecast, the glider's only imperfection a 3 deg compass bias:
before, GliADCIRC learned the error as a current, wrong after every turn, and the predictions missed by
200-400 m a dive.
"""
from __future__ import annotations

import statistics

import pytest

from engine.gsim.imperfections import Imperfections
from engine.journal.store import Journal
from engine.simulate.virtual import prepare, simulate
from tests.engine.shelf import SHORT_LINE, TRUTH, on_the_shelf

HOURS = 44


@pytest.fixture(scope="module")
def flown(tmp_path_factory):
    config = on_the_shelf("line", TRUTH, targets=SHORT_LINE, imperfections=Imperfections(compass_bias_deg=3.0))
    workdir = tmp_path_factory.mktemp("compass")
    run = simulate(config, HOURS, workdir, planner=None)[0]
    journal = Journal(prepare(config, workdir, None).journal_path, create=False, readonly=True)
    try:
        plans = journal.plans("usf-sam")
    finally:
        journal.close()
    return run, plans


def test_the_predictions_land_where_a_glider_with_a_compass_error_surfaces(flown):
    run, _ = flown
    after_day_1 = [s["prediction_error_m"] for s in run.surfacings[7:] if s["prediction_error_m"] is not None]
    assert len(after_day_1) >= 3
    assert statistics.median(after_day_1) < 100.0
    assert max(after_day_1) < 250.0


def test_the_plan_says_what_compass_error_it_flies(flown):
    _, plans = flown
    fitted = [p.details["gliadcirc"].get("compass_error_deg") for p in plans[-3:]]
    assert all(f is not None and 2.0 < f < 4.0 for f in fitted)
