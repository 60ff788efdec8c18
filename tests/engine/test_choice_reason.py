"""planner: astar flying a baseline it predicts sooner says why, and never that the forecast was distrusted."""
from __future__ import annotations

import pytest

from engine.checks.forecast_trust import STEERING_AS_NAIVE
from engine.cli import main
from engine.gplan import choice as choice_module
from engine.journal.store import Journal


@pytest.mark.parametrize("chosen", ["naive", "track"])
def test_a_baseline_the_choice_flies_is_not_a_distrusted_forecast(site, real_logs, monkeypatch, chosen):
    real_choose = choice_module.choose

    def the_baseline_arrives_first(arrivals, flown, spent=None):
        # in still water the three arrive within the tie: say the baseline is an hour sooner, as in a flow that
        # rewards it, so the engine flies the baseline with a trusted forecast
        faster = {**arrivals, chosen: arrivals["astar"] - 1.0}
        return real_choose(faster, flown, spent)

    monkeypatch.setattr(choice_module, "choose", the_baseline_arrives_first)
    site.write_config(mission={"type": "virtual_mooring", "target": [61.25, 2.75], "radius_m": 500,
                               "planner": "astar", "astar": {"cells": 40, "horizon_days": 2}})
    site.drop_log(real_logs[0])
    assert main(["engine", "run", "--once", "--config", str(site.config)]) == 0
    journal = Journal(site.state / "journal.sqlite", readonly=True)
    try:
        (plan,) = journal.plans("unit_1033")
        (said,) = journal.decisions("unit_1033", "planner choice")
        told = [d["reason"] for d in journal.decisions("unit_1033") if d["plan_id"] == plan.id]
    finally:
        journal.close()
    assert plan.planner == chosen and plan.state in ("verified", "delivered")
    assert said["reason"].startswith(f"flying {choice_module.NAMES[chosen]}, not the A* route")
    assert told and not any(STEERING_AS_NAIVE in reason for reason in told + [plan.reason]), told
