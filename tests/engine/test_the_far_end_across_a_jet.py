"""A jet the forecast lacks across the line: the glider reaches the far end (issue 21's `jet-across`, short).

The shipped line's first half on the imperfect glider, a 0.25 m/s jet (5 km wide) across its middle that
the forecast lacks. Before, the glider turned where the plan predicted the target would be passed, 575 m
short of it, and the engine took the predicted arrival for a real one: in 24 h it never came within the
500 m radius, heading back for the other end. Now the engine rebuilds the dive from its fixes
(engine.checks.arrival), says the target was not reached, and the next plan heads for it again.
"""
from __future__ import annotations


import numpy as np
import pytest

from engine.checks.arrival import NOT_REACHED
from engine.geo import distance_m
from engine.journal.store import Journal
from engine.simulate.virtual import prepare, simulate
from engine.utc import parse_utc
from tests.engine.shelf import RESIDUAL, SHORT_LINE, TIDE, TRUTH, on_the_shelf

JET = {"type": "jet", "center": [31.26665, -80.1], "toward_deg": 231, "peak_mps": 0.25, "width_m": 5000}
HOURS = 24


@pytest.fixture(scope="module")
def flown(tmp_path_factory):
    # the jet is in the true ocean, not in the forecast
    config = on_the_shelf("line", TRUTH, truth={"type": "sum", "fields": [TIDE, RESIDUAL, JET]}, targets=SHORT_LINE)
    workdir = tmp_path_factory.mktemp("jet-line")
    run = simulate(config, HOURS, workdir, planner=None)[0]
    journal = Journal(prepare(config, workdir, None).journal_path, create=False, readonly=True)
    try:
        said = journal.decisions("usf-sam", NOT_REACHED)
        plans = journal.plans("usf-sam")
    finally:
        journal.close()
    return run, said, plans


def test_the_glider_reaches_the_far_end_of_a_line_a_jet_the_forecast_lacks_crosses(flown):
    run, _, _ = flown
    track = np.array(run.track)
    assert float(np.min(distance_m(track[:, 1], track[:, 2], *SHORT_LINE[1]))) <= 500.0


def test_a_turn_short_of_the_target_is_said_and_the_next_plan_heads_for_it_again(flown):
    run, said, plans = flown
    assert said, "the glider turned short of the far end: the engine should have said so"
    first = said[0]
    assert first["reason"].startswith("target 2 not reached: by the glider's fixes its dive passed ")
    assert "heading for it again" in first["reason"]
    at = parse_utc(first["time"])
    after = [p for p in plans if p.created_at >= at]
    assert after and after[0].details["legs"][0]["target_index"] == 1   # heading for target 2 again
    # and it did reach it after that
    track = np.array(run.track)
    later = track[track[:, 0] >= at.timestamp()]
    assert float(np.min(distance_m(later[:, 1], later[:, 2], *SHORT_LINE[1]))) <= 500.0
