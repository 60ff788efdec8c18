"""Delivery is confirmed from archive/ by name and size first: only a file that could be the plan is read."""
from __future__ import annotations

from datetime import datetime, timezone

from engine.config import load_config
from engine.dockserver.local import LocalDockserver
from engine.run.loop import Engine


class ReadCounting(LocalDockserver):
    reads: list[str] = []

    def read_archive(self, name):
        ReadCounting.reads.append(name)
        return super().read_archive(name)


def test_only_archived_files_of_the_plans_size_are_read(site, real_logs):
    ReadCounting.reads = []
    site.write_config(mode="autonomous")
    site.drop_log(real_logs[0])
    engine = Engine(load_config(site.config), dockserver_for=lambda g: ReadCounting(g.dockserver.path, g.name)).open()
    try:
        [report] = engine.run_once()
        [plan] = report.uploads
        sent = site.goto.read_bytes()
        archive = site.ds / site.glider / "archive"
        for i in range(50):     # a long deployment's archive: goto files of other sizes, sent before
            (archive / f"20240101T{i:02d}0000_goto_l10.ma").write_bytes(b"# an older plan\n" * (i + 1))
        ours = f"{datetime.now(timezone.utc):%Y%m%dT%H%M%S}_goto_l10.ma"
        site.goto.rename(archive / ours)     # the dockserver sent ours
        [report] = engine.run_once()
        assert [p.id for p in report.delivered] == [plan.id]
        assert ours in ReadCounting.reads
        assert all((archive / n).stat().st_size == len(sent) for n in ReadCounting.reads)   # never the other 50
    finally:
        engine.close()


def _sent_now(site, stamp: datetime | None = None) -> str:
    """The dockserver sends what to-glider holds, archiving it under its (UTC) send time."""
    name = f"{(stamp or datetime.now(timezone.utc)):%Y%m%dT%H%M%S}_goto_l10.ma"
    site.goto.rename(site.ds / site.glider / "archive" / name)
    return name


def test_an_archive_stamp_in_the_future_never_hides_a_delivery(site, real_logs):
    site.write_config(mode="autonomous")
    site.drop_log(real_logs[0])
    archive = site.ds / site.glider / "archive"
    (archive / "20300101T000000_goto_l10.ma").write_bytes(b"# a file stamped by a clock years ahead\n")
    engine = Engine(load_config(site.config)).open()
    try:
        [report] = engine.run_once()
        [plan] = report.uploads
        [report] = engine.run_once()
        assert report.delivered == []
        _sent_now(site)
        [report] = engine.run_once()
        assert [p.id for p in report.delivered] == [plan.id]
        # a cursor such a stamp once moved (an older GENIoS) is not believed either
        engine.gliders[0].journal.set_state(site.glider, "archive_seen", "20300101T000000_goto_l10.ma")
        site.drop_log(real_logs[1])
        [report] = engine.run_once()
        [second] = report.uploads
        _sent_now(site)
        [report] = engine.run_once()
        assert [p.id for p in report.delivered] == [second.id]
    finally:
        engine.close()


def test_an_archived_copy_stamped_before_the_plan_was_made_is_not_its_delivery(site, real_logs):
    site.write_config(mode="autonomous")
    site.drop_log(real_logs[0])
    engine = Engine(load_config(site.config)).open()
    try:
        [report] = engine.run_once()
        [plan] = report.uploads
        _sent_now(site, datetime(2024, 1, 1, tzinfo=timezone.utc))    # the same bytes, "sent" a year before
        [report] = engine.run_once()
        assert report.delivered == []
        assert engine.gliders[0].journal.plan(plan.id).state == "verified"
    finally:
        engine.close()
