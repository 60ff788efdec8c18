"""Done when: in simulation an overdue glider and an abort each reach a real SMTP server and a webhook once,
with a reminder and a "cleared" message at the right times, and nothing arrives twice.

usf-sam flies the Gray's Reef mooring mission (4-hour dives, 12 min at the surface) with
the real engine on a virtual clock. Its abort at 7 h shows in the ABORT HISTORY of its
next surfacing (the third, about 8.4 h in); two calls later (about 16.8 h and 21 h) its
Iridium calls never reach the dockserver, so it is overdue from the fourth surfacing's
expected time + 60 min until it calls in again at the sixth (about 25.2 h).
"""
from __future__ import annotations

from datetime import timedelta

import pytest
import yaml

from engine.config import load_config
from engine.gsim.glider import SimulatedGlider
from engine.simulate.virtual import prepare
from engine.utc import parse_utc
from tests.alerts.conftest import WAIT_S
from tests.alerts.sim_faults import ABORT_CAUSE, FaultyLink, fly
from tests.tests_paths import CONFIG_DIR

MAX_STEP_S = 60.0
REMINDER = timedelta(minutes=120)
MARGIN = timedelta(minutes=60)


@pytest.fixture
def mission(tmp_path, smtp_server, webhook_server):
    data = yaml.safe_load((CONFIG_DIR / "sim-grays-reef-mooring.yaml").read_text())
    data["alerts"] = {"channels": [smtp_server.channel(), webhook_server.channel()], "reminder_min": 120,
                      "retry_first_s": 0.2, "overdue": {"margin_min": 60}}
    path = tmp_path / "mission.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    config = prepare(load_config(path), tmp_path / "run")
    glider = SimulatedGlider.from_config(config.simulation, "usf-sam", tmp_path / "run" / "dockserver")
    return config, glider


def by_kind(alerts: list[dict], kind: str) -> list[dict]:
    return [a for a in alerts if a["kind"] == kind]


def at(a: dict):
    return parse_utc(a["time"])


def reminded_then_cleared(alerts: list[dict]):
    """raised, a reminder every REMINDER while it lasted (on the clock's step), cleared; -> (raised, cleared) times."""
    assert alerts[0]["state"] == "raised" and alerts[-1]["state"] == "cleared"
    raised, cleared = at(alerts[0]), at(alerts[-1])
    reminders = alerts[1:-1]
    assert len(reminders) == int((cleared - raised) / REMINDER) >= 1
    for n, r in enumerate(reminders, start=1):
        assert r["state"] == "reminder"
        assert n * REMINDER <= at(r) - raised < n * REMINDER + timedelta(seconds=n * MAX_STEP_S)
    return raised, cleared


@pytest.mark.slow
def test_an_abort_and_an_overdue_glider_page_once_remind_and_clear(mission, smtp_server, webhook_server):
    config, glider = mission
    start = config.simulation.start_time_s
    # Surfacings come about every 4.2 h: #0 at the start, #2 at ~8.4 h, #4 ~16.8 h, #5 ~21 h, #6 ~25.2 h.
    link = FaultyLink(config.gliders[0].dockserver.path, "usf-sam", silent=[(start + 16 * 3600, start + 23 * 3600)],
                      abort_at_s=start + 7 * 3600)
    engine = fly(config, glider, link, hours=27, max_step_s=MAX_STEP_S)
    try:
        assert engine.alerts.wait_for_deliveries(WAIT_S)
        journal_alerts = engine.journal.alerts("usf-sam")
    finally:
        engine.close()
    assert len(link.lost) == 2                                        # the 4th and 5th calls were lost
    fixes = [s.time for s in glider.surfacings]
    calls = [s.connection_start_s for s in glider.surfacings]

    for receiver in (smtp_server.alerts(), webhook_server.alerts()):
        # Nothing twice, nothing missing: every journaled alert arrived once, in order.
        assert [a["id"] for a in receiver] == [a["id"] for a in journal_alerts]
        assert {a["kind"] for a in receiver} == {"abort", "overdue"}

        abort = by_kind(receiver, "abort")
        raised, cleared = reminded_then_cleared(abort)
        assert 0 <= raised.timestamp() - calls[2] < 120                     # at the third surfacing's call
        assert f"it aborted: {ABORT_CAUSE} (behavior abend: overdepth(m) 33.2 > 32)" in abort[0]["text"]
        assert "ABORT HISTORY 0 -> 1 since the previous surfacing" in abort[0]["text"]
        assert 0 <= cleared.timestamp() - calls[3] < 120                    # cleared by the next, normal surfacing
        assert abort[-1]["text"].startswith("usf-sam surfaced normally again at ")

        overdue = by_kind(receiver, "overdue")
        raised, cleared = reminded_then_cleared(overdue)
        expected = fixes[3] + timedelta(seconds=config.gliders[0].glider.surface_time_s +
                                        config.gliders[0].glider.surfacing_interval_s)
        assert expected + MARGIN <= raised < expected + MARGIN + timedelta(seconds=MAX_STEP_S)
        assert 0 <= cleared.timestamp() - calls[6] < 120                    # the first call that got through
        late_h = (fixes[6] - expected).total_seconds() / 3600
        assert overdue[-1]["text"].startswith(f"usf-sam surfaced after {late_h:.1f} h overdue: fix at ")

    # Every delivery in the journal, each made on its first attempt.
    for a in journal_alerts:
        assert sorted((d["channel"], d["state"], d["attempts"]) for d in a["deliveries"]) == \
            [("night pilot mail", "delivered", 1), ("team chat", "delivered", 1)]
