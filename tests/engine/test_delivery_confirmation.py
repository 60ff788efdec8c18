"""Delivery is confirmed from archive/ by name and size first: only a file that could be the plan is read."""
from __future__ import annotations

from engine.config import load_config
from engine.dockserver.local import LocalDockserver
from engine.loop import Engine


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
        site.goto.rename(archive / "20991231T000000_goto_l10.ma")     # the dockserver sent ours
        [report] = engine.run_once()
        assert [p.id for p in report.delivered] == [plan.id]
        assert "20991231T000000_goto_l10.ma" in ReadCounting.reads
        assert all((archive / n).stat().st_size == len(sent) for n in ReadCounting.reads)   # never the other 50
    finally:
        engine.close()
