"""Navigation that survives a wrong forecast: GliADCIRC, and the engine that stops trusting a forecast that misses.

Short runs on the Gray's Reef missions with analytic fields (fast): the true ocean is
the M2 tide plus a 0.1 m/s along-shelf residual; the engine's forecast has the tide
right and lacks the residual (the README's "missing residual" case).
"""
from __future__ import annotations

import dataclasses
import statistics

import pytest

from engine.config import load_config
from engine.control.snapshot import build_snapshot
from engine.flow.gliadcirc import GliADCIRC
from engine.flow.spec import flow_from_spec
from engine.checks.forecast_trust import DISTRUSTED, TRUSTED, TrustRules, judge
from engine.journal.store import Journal
from engine.simulate.virtual import prepare, simulate
from engine.run.status import engine_status, format_status
from tests.engine.shelf import RESIDUAL, TIDE, TRUTH
from tests_paths import CONFIG_DIR

# the residual reversed (a wind-driven flow that turned): the forecast 0.2 m/s wrong
REVERSED = {"type": "sum", "fields": [TIDE, {**RESIDUAL, "toward_deg": 210}]}
FORECASTS = {"raw": TIDE, "gliadcirc": {"type": "gliadcirc", "model": TIDE},
             "reversed gliadcirc": {"type": "gliadcirc", "model": REVERSED}}


def configured(name: str, forecast: str, *, switch: bool = True, twin: bool = True):
    """A shipped mission, its true ocean the tide + residual, the engine forecasting the tide alone.

    On the twin (the shipped imperfections off) unless `twin=False`: these tests measure the
    forecast's error, and only on the twin is the glider's estimate the true current and a miss
    the forecast's alone; on the imperfect glider the dive's speed error by itself misses by
    0.032 m/s x 4 h = 460 m (1 sigma), so the 300 m bounds below are the twin's (the README
    has both).
    """
    config = load_config(CONFIG_DIR / f"sim-grays-reef-{name}.yaml")
    truth = flow_from_spec(TRUTH)
    sim = config.simulation.twin() if twin else config.simulation
    sim = dataclasses.replace(sim, gliders=tuple(dataclasses.replace(g, flow=truth) for g in sim.gliders))
    return dataclasses.replace(config, simulation=sim, gliders=tuple(
        dataclasses.replace(g, flow=flow_from_spec(FORECASTS[forecast]),
                            trust=dataclasses.replace(g.trust, enabled=switch)) for g in config.gliders))


def median_miss_after_first_day(run) -> float:
    t0 = run.surfacings[0]["time"]
    misses = [s["prediction_error_m"] for s in run.surfacings
              if s["prediction_error_m"] is not None and s["time"] >= t0.replace("10T", "11T")]
    return statistics.median(misses)


@pytest.fixture(scope="module")
def line(tmp_path_factory):
    runs = {}
    for key, forecast, controller, switch in (("gliadcirc", "gliadcirc", None, True), ("naive", "raw", "naive", True),
                                              ("raw", "raw", None, False), ("raw_switch", "raw", None, True)):
        workdir = tmp_path_factory.mktemp(key)
        config = configured("line", forecast, switch=switch)
        runs[key] = (simulate(config, 48, workdir, planner=controller)[0], prepare(config, workdir, controller))
    return runs


def test_on_the_line_gliadcirc_beats_naive_and_the_raw_forecast_does_not(line):
    rms = {k: run.cross_track_rms_m for k, (run, _) in line.items()}
    assert rms["gliadcirc"] < rms["naive"] < rms["raw"]
    assert median_miss_after_first_day(line["gliadcirc"][0]) < 300
    assert median_miss_after_first_day(line["raw"][0]) > 1000


def test_on_the_imperfect_glider_gliadcirc_still_learns_the_missing_residual(tmp_path):
    # the shipped imperfections on: its estimates now carry its compass error and its dives vary,
    # yet the residual it measures is still learned and the line held better than without it
    runs = {key: simulate(configured("line", forecast, switch=False, twin=False), 48, tmp_path / key)[0]
            for key, forecast in (("gliadcirc", "gliadcirc"), ("raw", "raw"))}
    assert runs["gliadcirc"].cross_track_rms_m < 0.6 * runs["raw"].cross_track_rms_m
    assert median_miss_after_first_day(runs["gliadcirc"]) < 0.5 * median_miss_after_first_day(runs["raw"])


def test_after_a_first_dive_on_a_forecast_wrong_by_0_2_mps_gliadcirc_is_back_on_the_line(line, tmp_path):
    # the first dive, before any estimate, flies the reversed residual and ends 2.9 km off the
    # line; holding the line (not only closing on the target) brings it back within two dives:
    # aimed at the target it took 20 h (RMS over these 48 h 1,324 m, the last 12 h 375 m off)
    run = simulate(configured("line", "reversed gliadcirc"), 48, tmp_path)[0]
    assert run.cross_track_rms_m < 1000
    assert run.mean_distance_m < 300 and run.mean_distance_m < line["naive"][0].mean_distance_m
    assert median_miss_after_first_day(run) < 300


def test_a_forecast_that_keeps_missing_is_distrusted_in_one_journaled_line(line):
    run, config = line["raw_switch"]
    journal = Journal(config.journal_path, create=False, readonly=True)
    try:
        distrusted = journal.decisions("usf-sam", "forecast distrusted")
        plans = journal.plans("usf-sam")
    finally:
        journal.close()
    assert len(distrusted) == 1
    assert distrusted[0]["reason"].startswith("forecast distrusted: steering as naive until the misses fall: "
                                              "the last 3 surfacings missed their predictions by 1.")
    # from then on the plans are naive, predicted on the forecast (so the misses keep measuring it)
    after = [p for p in plans if p.created_at >= run_time(distrusted[0]["time"])]
    assert after and all(p.planner == "naive" and p.details["forecast_trust"] == DISTRUSTED for p in after)
    assert run.cross_track_rms_m < line["raw"][0].cross_track_rms_m
    status = engine_status(config)["gliders"][0]
    assert status["predictions"]["trust"] == DISTRUSTED and status["predictions"]["mean_m"] > 1400
    assert ("forecast distrusted: steering as naive until the misses fall: the last 3 surfacings missed their "
            "predictions by 1.") in format_status(
        engine_status(config))


def test_gliadcirc_plans_carry_their_correction_and_status_shows_it(line):
    _, config = line["gliadcirc"]
    journal = Journal(config.journal_path, create=False, readonly=True)
    try:
        last = journal.last_plan("usf-sam")
        assert not journal.decisions("usf-sam", "forecast distrusted")
    finally:
        journal.close()
    du, dv = last.details["gliadcirc"]["correction_mps"]
    assert du == pytest.approx(0.05, abs=0.015) and dv == pytest.approx(0.0866, abs=0.015)   # 0.1 m/s toward 30
    text = format_status(engine_status(config))
    assert "GliADCIRC correction: +0.0" in text and "forecast trusted" in text
    tui = build_snapshot(config, now=last.created_at)["gliders"][0]     # what the TUI is sent
    assert tui["predictions"]["trust"] == TRUSTED and max(tui["predictions"]["misses_m"]) < 300
    assert tui["gliadcirc"]["correction_mps"] == [du, dv]


def test_the_mooring_on_gliadcirc_arrives_no_later_than_naive(tmp_path):
    gli = simulate(configured("mooring", "gliadcirc"), 72, tmp_path / "g")[0]
    naive = simulate(configured("mooring", "raw"), 72, tmp_path / "n", planner="naive")[0]
    assert gli.time_to_target_h is not None                          # within 500 m in 72 h ...
    assert naive.time_to_target_h is None or gli.time_to_target_h <= naive.time_to_target_h   # ... naive later
    assert median_miss_after_first_day(gli) < 300
    assert isinstance(configured("mooring", "gliadcirc").gliders[0].flow, GliADCIRC)


def run_time(text):
    from engine.utc import parse_utc

    return parse_utc(text)


@pytest.mark.parametrize("misses, before, autonomous, after, says", [
    ([1500, 1450, 1480], TRUSTED, True, DISTRUSTED, True),
    ([1500, 1450], TRUSTED, True, TRUSTED, False),               # not 3 yet
    ([1500, 1450, 1480], TRUSTED, False, TRUSTED, True),          # manual: says so, never switches
    ([1500, 1200, 1100], DISTRUSTED, True, DISTRUSTED, False),    # between the thresholds: stays
    ([900, 950, 980], DISTRUSTED, True, TRUSTED, False),          # came down
    ([1500, 1500, 1500], DISTRUSTED, False, TRUSTED, True),       # the pilot took over
])
def test_the_trust_switch(misses, before, autonomous, after, says):
    verdict = judge(misses, before, TrustRules(), autonomous=autonomous)
    assert verdict.state == after and verdict.changed == (after != before) and (verdict.line is not None) == says
