"""A real mission to report on: `genios simulate` flies a day of the Gray's Reef mooring, the real
engine writes the real journal, and `genios report` draws it, both through the CLI as a pilot runs them."""
from __future__ import annotations

import pytest

from report_helpers import LINE, MOORING, Reported, fly_and_report


@pytest.fixture(scope="session")
def mooring_day(tmp_path_factory) -> Reported:
    """24 h of the virtual mooring: six surfacings, six plans flown."""
    return fly_and_report(tmp_path_factory.mktemp("mooring-day"), MOORING, 24)


@pytest.fixture(scope="session")
def line_day(tmp_path_factory) -> Reported:
    """A day of line control: two targets, the glider turning at the ends."""
    return fly_and_report(tmp_path_factory.mktemp("line-day"), LINE, 24)


@pytest.fixture(autouse=True)
def renders_not_starved_by_the_suite(monkeypatch):
    """The live report renders in a process niced below the engine (engine.report.live.WORKER_NICE), so a
    busy engine is never slowed by it. Under the test suite every core is busy with other tests, and a niced
    render waits on them: 7 s alone, 86 s in the suite. These tests judge what is drawn and said, not the
    render's priority, so here it runs at the engine's."""
    monkeypatch.setattr("engine.report.live.WORKER_NICE", 0)
