"""The report while flying (`report: {every_surfacing: true}`): the engine's own events redraw it in a
process of its own; what the engine does is the same with it or without it, and a render that fails
is said once."""
from __future__ import annotations

import csv
import dataclasses
import logging
import time

import pytest

from engine.config import ReportConfig, load_config
from engine.journal.events import Event, SURFACING, MODE
from engine.journal.store import Journal
from engine.report.live import ReportRefresher, report_folder
from engine.simulate.virtual import simulate

from report_helpers import MOORING


def with_report(config, out):
    return dataclasses.replace(config, report=ReportConfig(every_surfacing=True, out=out))


@pytest.mark.slow
def test_the_engine_redraws_the_report_and_flies_exactly_as_without_it(tmp_path, monkeypatch):
    # what is drawn, not how soon: on a loaded machine a render outlasts the 30 s a stopping engine gives it
    monkeypatch.setattr("engine.report.live.FINISH_S", 600.0)
    config = load_config(MOORING)
    plain = simulate(config, 12, tmp_path / "plain")[0]
    reported = simulate(with_report(config, tmp_path / "figures"), 12, tmp_path / "reported")[0]
    assert reported.surfacings == plain.surfacings and len(reported.uploads) == len(plain.uploads)

    out = tmp_path / "figures" / "usf-sam"
    assert sorted(p.name for p in out.iterdir()) == sorted(
        ["track.png", "flow.png", "offsets.png", "track.kml", "surfacings.csv", "flow.csv"])
    # The last render came after the last surfacing: the report holds every one the journal does.
    journal = Journal(tmp_path / "reported" / "state" / "journal.sqlite", readonly=True)
    with open(out / "surfacings.csv", newline="") as f:
        assert [int(r["surfacing_id"]) for r in csv.DictReader(f)] == [s.id for s in journal.surfacings("usf-sam")]


def test_the_report_folder_is_one_per_glider(tmp_path):
    config = load_config(MOORING, state_dir=tmp_path / "state")
    assert report_folder(config, "usf-sam") == tmp_path / "state" / "report" / "usf-sam"
    assert report_folder(with_report(config, tmp_path / "web"), "usf-sam") == tmp_path / "web" / "usf-sam"


class Said(logging.Handler):
    def __init__(self):
        super().__init__(logging.DEBUG)
        self.lines: list[tuple[str, str]] = []

    def emit(self, record):
        self.lines.append((record.levelname, record.getMessage()))


def wait_for(condition, what: str, limit_s: float = 120.0) -> None:
    """Until `condition()` holds (renders run in another process)."""
    end = time.monotonic() + limit_s
    while not condition():
        assert time.monotonic() < end, f"still waiting for {what}"
        time.sleep(0.05)


@pytest.mark.slow
def test_a_failing_render_is_said_once_and_its_recovery_once(mooring_day, tmp_path):
    blocker = tmp_path / "figures"
    blocker.write_text("a file where the report folder should be")
    config = with_report(load_config(MOORING, state_dir=mooring_day.journal.parent), blocker)
    said = Said()
    logger = logging.getLogger("genios.report")
    logger.addHandler(said)
    old_level = logger.level
    logger.setLevel(logging.INFO)
    refresher = ReportRefresher(config, quiet_s=0.0)
    try:
        for n in (1, 2):           # two surfacings, two failed renders
            refresher(Event(n, SURFACING, "usf-sam", "2023-03-10T04:13:50Z", "surfacing", "surfacing at ..."))
            wait_for(lambda: refresher.attempts == n, f"render {n}")
        refresher(Event(9, MODE, "usf-sam", "2023-03-10T04:13:50Z", "mode", "mode manual"))   # draws nothing new
        warnings = [text for level, text in said.lines if level == "WARNING"]
        assert len(warnings) == 1, said.lines
        assert warnings[0].startswith(f"usf-sam: report not refreshed in {blocker / 'usf-sam'}: cannot make the "
                                      f"report folder {blocker / 'usf-sam'}")
        assert refresher.renders == 0 and refresher.attempts == 2

        blocker.unlink()             # the pilot frees the folder
        refresher(Event(10, SURFACING, "usf-sam", "2023-03-10T08:26:30Z", "surfacing", "surfacing at ..."))
        wait_for(lambda: refresher.attempts == 3, "render 3")
        assert refresher.renders == 1
        assert ("INFO", f"usf-sam: report refreshed again in {blocker / 'usf-sam'}") in said.lines
        assert (blocker / "usf-sam" / "track.kml").is_file()
    finally:
        refresher.close()
        logger.removeHandler(said)
        logger.setLevel(old_level)


@pytest.mark.slow
def test_close_still_draws_what_was_asked_for(mooring_day, tmp_path):
    """`genios engine run --once` asks for a render in its one cycle, then closes: the report is written."""
    config = with_report(load_config(MOORING, state_dir=mooring_day.journal.parent), tmp_path / "figures")
    refresher = ReportRefresher(config)          # the default quiet period: close() does not wait for it
    refresher(Event(1, SURFACING, "usf-sam", "2023-03-10T04:13:50Z", "surfacing", "surfacing at ..."))
    refresher.close(finish_s=600.0)              # however loaded the machine: what is drawn, not how soon
    assert refresher.renders == 1
    assert (tmp_path / "figures" / "usf-sam" / "flow.csv").is_file()
