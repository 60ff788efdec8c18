"""A glider whose compass reads off: its current estimates absorb the error, as a current across its
heading that reverses each time the line turns. GliADCIRC fits it as the glider's (engine.flow.gliadcirc)
and the planner flies it (engine.run.cycle._with_compass): its predictions land where the glider surfaces.

On the shipped line's first half, a perfect forecast, the glider's only imperfection a 3 deg compass bias:
before, GliADCIRC learned the error as a current, wrong after every turn, and the predictions missed by
200-400 m a dive.
"""
from __future__ import annotations

import dataclasses
import statistics

import pytest

from engine.config import load_config
from engine.flow.spec import flow_from_spec
from engine.gsim.imperfections import Imperfections
from engine.journal.store import Journal
from engine.simulate.virtual import prepare, simulate
from tests_paths import CONFIG_DIR

TIDE = {"type": "tide", "major_mps": 0.2, "minor_mps": -0.05, "major_axis_deg": 300,
        "epoch": "2023-03-10T00:00:00Z", "reference": [31.40, -80.87], "amplitude_gradient_per_km": [-0.00433, 0.0025]}
TRUTH = {"type": "sum", "fields": [TIDE, {"type": "uniform", "speed_mps": 0.10, "toward_deg": 30}]}
SHORT_LINE = ((31.3000, -80.1333), (31.2333, -80.0667))   # the shipped line's first half, 9.7 km
HOURS = 44


@pytest.fixture(scope="module")
def flown(tmp_path_factory):
    config = load_config(CONFIG_DIR / "sim-grays-reef-line.yaml")
    truth = flow_from_spec(TRUTH)
    sim = config.simulation
    sim = dataclasses.replace(sim, gliders=tuple(dataclasses.replace(
        g, flow=truth, imperfections=Imperfections(compass_bias_deg=3.0)) for g in sim.gliders))
    spec = {"type": "gliadcirc", "model": TRUTH}
    config = dataclasses.replace(config, simulation=sim, gliders=tuple(dataclasses.replace(
        g, flow_spec=spec, flow=flow_from_spec(spec), mission=dataclasses.replace(g.mission, targets=SHORT_LINE))
        for g in config.gliders))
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
