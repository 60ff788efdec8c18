"""Never worse than naive, whatever the forecast gets wrong (issue 21; the sweep is
tests/benchmarks/bench_forecast_errors.py, this is one case of each kind, short).

The case: the forecast's tide four times the truth's and its steady residual weaker and 170 deg
from the true one, on the imperfect glider. Before, GENIoS steered on it, its misses averaged
under 1.4 km often enough to keep it trusted, and GliADCIRC threw the tide error's residuals away
as outliers: on the line 40 % worse than naive. Now the engine compares each miss with the miss of
the same list predicted on what naive steers by (the glider's own current), stops steering on the
forecast after its second dive, says so in one line, and comes back once GliADCIRC has learned it.
"""
from __future__ import annotations

import pytest

from engine.checks import gate
from engine.checks.forecast_trust import DISTRUSTED, STEERING_AS_NAIVE, TRUSTED, TrustRules, judge
from engine.journal.store import Journal
from engine.run.status import engine_status, format_status
from engine.simulate.virtual import prepare, simulate
from engine.utc import parse_utc
from tests.engine.shelf import SHORT_LINE, TIDE_4X, on_the_shelf

WRONG = {"type": "sum", "fields": [TIDE_4X, {"type": "uniform", "speed_mps": 0.05, "toward_deg": 200}]}
HOURS = 40


@pytest.fixture(scope="module")
def flown(tmp_path_factory):
    runs = {}
    for key, planner in (("genios", None), ("naive", "naive")):
        workdir = tmp_path_factory.mktemp(key)
        config = on_the_shelf("line", WRONG, targets=SHORT_LINE)
        runs[key] = (simulate(config, HOURS, workdir, planner=planner)[0], prepare(config, workdir, planner))
    return runs


def test_a_forecast_tide_four_times_too_strong_with_the_residual_reversed_is_no_worse_than_naive(flown):
    genios, naive = flown["genios"][0], flown["naive"][0]
    assert genios.cross_track_rms_m <= naive.cross_track_rms_m


def test_the_engine_steers_as_naive_while_the_forecast_misses_and_comes_back_when_it_can(flown):
    run, config = flown["genios"]
    journal = Journal(config.journal_path, create=False, readonly=True)
    try:
        switches = [d for d in journal.decisions("usf-sam") if d["kind"] in ("forecast distrusted", "forecast trusted")]
        plans = journal.plans("usf-sam")
        uploads = {d["plan_id"]: d["reason"] for d in journal.decisions("usf-sam", "plan uploading")}
    finally:
        journal.close()
    kinds = [d["kind"] for d in switches]
    assert kinds[:2] == ["forecast distrusted", "forecast trusted"]
    distrusted, trusted = (parse_utc(d["time"]) for d in switches[:2])
    assert switches[0]["reason"].startswith(STEERING_AS_NAIVE + ": the last ")   # surfacing(s) and by how much
    assert "predicted on the glider's own current" in switches[0]["reason"]
    assert switches[1]["reason"].startswith("forecast trusted again: steering on it")
    # caught within the first few dives; between the switches every plan steers as naive, and says so
    assert (distrusted - parse_utc(run.surfacings[0]["time"])).total_seconds() < 3 * 4.2 * 3600
    between = [p for p in plans if distrusted <= p.created_at < trusted]
    assert between and all(p.planner == "naive" and p.details["forecast_trust"] == DISTRUSTED for p in between)
    # ... through the gate, which says so as it uploads each (and not once the forecast is trusted again)
    assert all(uploads[p.id].startswith(f"autonomous mode: passed the safety check; {STEERING_AS_NAIVE};")
               for p in between)
    assert plans[-1].planner == "track" and STEERING_AS_NAIVE not in uploads[plans[-1].id]
    assert "forecast trusted" in format_status(engine_status(config))


@pytest.mark.parametrize("misses, naive, before, after", [
    ([2100], [2300], TRUSTED, TRUSTED),                      # the first dive: no worse than naive's belief
    ([2100, 6700], [2300, 3100], TRUSTED, DISTRUSTED),       # the second: 1.7 km worse on average
    ([500, 600], [450, 550], TRUSTED, TRUSTED),              # within 100 m of it: kept
    ([700, 800, 900], [1500, 1600, 1900], DISTRUSTED, TRUSTED),   # small and better than naive's: back
    ([700, 800, 900], [600, 700, 800], DISTRUSTED, DISTRUSTED),   # small, yet no better than naive's: not yet
    ([1500, 1450, 1480], [None, None, None], TRUSTED, DISTRUSTED),   # no naive misses: the absolute rule alone
])
def test_the_trust_switch_against_naive(misses, naive, before, after):
    verdict = judge(misses, before, TrustRules(), autonomous=True, naive_misses=naive)
    assert verdict.state == after and verdict.changed == (after != before)
    assert judge(misses, before, TrustRules(), autonomous=False, naive_misses=naive).state in (before, TRUSTED)


def test_the_gate_says_why_a_plan_steers_as_naive():
    from datetime import datetime, timezone

    now = datetime(2023, 3, 10, 8, 12, tzinfo=timezone.utc)
    plan = gate.PlanFacts(7, "proposed", 3, now, "a" * 64, "a" * 64, steering=STEERING_AS_NAIVE)
    d = gate.decide(mode="autonomous", plan=plan, verdict_problems=(), to_glider_sha=None,
                    latest=gate.Latest(3, now), now=now, max_fix_age_s=3600.0)
    assert d.action == gate.UPLOAD and d.reason == f"autonomous mode: passed the safety check; {STEERING_AS_NAIVE}"
