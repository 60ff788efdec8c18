"""LogWatcher hands on what the glider loaded and what SFMC sent it, from the real sunfish logs.

The logs are written into a tmp dockserver tree piece by piece, the way SFMC writes them;
the oracle is the dialog parser reading the same bytes as whole files.
"""
from __future__ import annotations

import tempfile
from datetime import datetime, timedelta, timezone
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from engine.dockserver.local import LocalDockserver
from engine.dockserver.watch import LogWatcher, WatchUpdate
from tests.dockserver.arriving_logs import append, drain, expected, polls_as_they_arrive

GLIDER = "sunfish"
# Two goto_l20.ma uploads and three echoes (2022-01-26), then the next day's upload (01-28).
LOGS = ("sunfish_20220126T142921_network_net_0.log", "sunfish_20220128T193927_network_net_0.log")


class Clock:
    def __init__(self) -> None:
        self.t = datetime(2022, 1, 28, 20, 0, tzinfo=timezone.utc)

    def __call__(self) -> datetime:
        return self.t


@pytest.fixture(scope="module")
def real(shared_data) -> dict[str, bytes]:
    folder = shared_data / "slocum" / "deployments" / "sunfish_2022_01-02"
    return {name: (folder / name).read_bytes() for name in LOGS}


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(cuts=st.lists(st.integers(min_value=1, max_value=40_000), max_size=10))
def test_however_the_logs_arrive_each_record_comes_once_as_the_whole_file_parse_has_it(real, cuts):
    with tempfile.TemporaryDirectory() as tmp:
        ds, clock = LocalDockserver(Path(tmp), GLIDER, create=True), Clock()
        watcher = LogWatcher(ds, now=clock)
        got = WatchUpdate()
        for u in polls_as_they_arrive(ds, watcher, real, cuts):
            assert bool(u) or not (u.goto_loaded or u.transfers)
            got.goto_loaded += u.goto_loaded
            got.transfers += u.transfers
        u = drain(watcher, clock)
        got.goto_loaded += u.goto_loaded
        got.transfers += u.transfers
        oracle = expected(real)
        assert got.goto_loaded == oracle.goto_loaded and len(got.goto_loaded) == 4
        assert got.transfers == oracle.transfers and len(got.transfers) == 9


def test_an_echo_is_news_on_the_poll_that_completes_it(tmp_path, real):
    name = LOGS[1]
    data = real[name]
    table_end = data.index(b"\r", data.index(b"#9   5407.110")) + 1   # print_waypoint_list()'s last row
    ds, clock = LocalDockserver(tmp_path, GLIDER, create=True), Clock()
    watcher = LogWatcher(ds, now=clock)
    append(ds, name, data[:table_end - 200])
    first = watcher.poll()
    assert first.goto_loaded == [] and [t.name for t in first.transfers] == [
        "goto_l20.ma", "sample49.ma", "sample50.ma", "sample51.ma"]
    append(ds, name, data[table_end - 200:table_end])
    [g] = watcher.poll().goto_loaded
    assert g.complete and g.initial_wpt == 7 and len(g.waypoints) == 10
    assert g.fix is not None and g.fix == first.transfers[0].fix


def test_a_log_finished_mid_echo_that_grows_reports_the_echo_again_whole(tmp_path, real):
    name = LOGS[1]
    data = real[name]
    cut = data.index(b"print_waypoint_list()")
    ds, clock = LocalDockserver(tmp_path, GLIDER, create=True), Clock()
    watcher = LogWatcher(ds, now=clock)
    append(ds, name, data[:cut])
    assert watcher.poll().goto_loaded == []
    [early] = drain(watcher, clock).goto_loaded          # quiet: finished, the echo as far as it went
    assert early.complete and early.initial_wpt == 7 and early.initial_wpt_how == "NEXT"
    append(ds, name, data[cut:])
    [late] = watcher.poll().goto_loaded + drain(watcher, clock).goto_loaded
    assert (late.log_file, late.line) == (early.log_file, early.line) and late == expected({name: data}).goto_loaded[0]
    assert late.waypoints == early.waypoints
