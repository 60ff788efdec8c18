"""SFMC's listing pages and times, parsed as the backend parses them (property tests), and paged for real."""
from __future__ import annotations

import itertools
import os
import time
from datetime import datetime, timedelta, timezone

import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from engine.dockserver.sfmc_listing import (
    Entry, ListingError, cutoff_text, format_time, next_cutoff, parse_cutoff, parse_page, parse_time, server_time,
)

times = st.datetimes(min_value=datetime(1990, 1, 1), max_value=datetime(2100, 1, 1),
                     timezones=st.just(timezone.utc)).map(lambda t: t.replace(microsecond=0))
json_values = st.recursive(st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=30),
                           lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=12), inner,
                                                                                        max_size=4), max_leaves=20)
entry_dicts = st.fixed_dictionaries({
    "fileName": st.one_of(st.text(min_size=1, max_size=40), st.integers(), st.none()),
    "dateTimeModified": st.one_of(times.map(format_time), st.text(max_size=25), st.integers()),
    "fileSize": st.one_of(st.integers(min_value=-5, max_value=10**9), st.floats(), st.text(max_size=5)),
})


@given(times)
def test_a_listed_time_reads_back_as_written(t):
    assert parse_time(format_time(t)) == t


@given(times, st.integers(min_value=0, max_value=10**6))
def test_the_cutoff_minute_includes_every_time_at_or_after_it(t, later_s):
    cutoff = parse_cutoff(cutoff_text(t))
    assert cutoff <= t < cutoff + timedelta(minutes=1)
    later = t + timedelta(seconds=later_s)
    # the server keeps a file when its time's minute is at or after the cutoff
    assert later.replace(second=0) >= cutoff


@given(st.one_of(json_values, st.fixed_dictionaries({"limit": st.integers(-2, 30), "results": st.lists(
    st.one_of(entry_dicts, json_values), max_size=25)})))
@example({"limit": 5, "results": [{"fileName": "\n", "dateTimeModified": "2024-01-01 00:00:00", "fileSize": -1}]})
@example({"limit": 5, "results": [{"fileName": "a\rb.log", "dateTimeModified": "2024-01-01 00:00:00", "fileSize": 1}]})
def test_a_page_is_read_exactly_or_refused_in_one_line(body):
    try:
        limit, entries = parse_page(body)
    except ListingError as exc:
        assert "\n" not in str(exc) and str(exc)
        return
    assert len(entries) == len(body["results"]) <= limit
    for raw, e in zip(body["results"], entries):
        assert e.name == raw["fileName"] and e.size == raw["fileSize"] and format_time(e.modified) == \
            raw["dateTimeModified"].strip()[:19].replace("T", " ")


@given(st.none() | times, st.lists(times, max_size=10), st.none() | times)
def test_the_next_cutoff_never_goes_back_nor_past_the_servers_clock(previous, stamps, server_now):
    entries = [Entry(f"f{i}", t, 1) for i, t in enumerate(stamps)]
    got = next_cutoff(previous, entries, server_now)
    if previous is not None:
        assert got >= previous
    usable = [t for t in stamps if server_now is None or t <= server_now]
    if usable:
        assert got == max([*usable, *([previous] if previous else [])])
    else:
        assert got == previous


@given(st.text(max_size=40))
def test_a_date_header_is_a_time_or_nothing(text):
    t = server_time(text)
    assert t is None or t.tzinfo is not None


# ---------------------------------------------------------------------------- paged for real


@settings(max_examples=8, suppress_health_check=[HealthCheck.function_scoped_fixture], deadline=None)
@given(st.lists(st.tuples(st.integers(0, 70), st.integers(0, 3000), st.integers(0, 500)), min_size=1, max_size=4))
def test_listings_page_by_page_and_by_cutoff_show_exactly_the_folder(stand_in_server, steps):
    """Files added and grown between polls, some stamped hours back: what is listed is what is there."""
    from engine.dockserver.sfmc import SfmcDockserver
    from engine.dockserver.sfmc_settings import SfmcConfig

    server, names = stand_in_server
    glider = next(names)
    logs = server.glider(glider) / "logs"
    cfg = SfmcConfig(url=server.url, client_id_env="SFMC_CLIENT_ID", secret_env="SFMC_SECRET", timeout_s=10,
                     full_listing_every=3)
    ds = SfmcDockserver(cfg, glider)
    try:
        for count, size, minutes_back in steps:
            for i in range(count):
                f = logs / f"{glider}_2025{i % 12 + 1:02d}{i % 28 + 1:02d}T{i % 24:02d}0000_network_net_0.log"
                with open(f, "ab") as out:
                    out.write(b"x" * (size % 97 + 1))
                if minutes_back and i % 5 == 0:     # a renamed or glider-stamped file: its time is back
                    t = time.time() - minutes_back * 60
                    os.utime(f, (t, t))
            there = {e.name: e.stat().st_size for e in os.scandir(logs)}
            for _ in range(3):      # within full_listing_every polls, even an old stamp is seen
                listed = {f.name: f.size for f in ds.list_logs()}
            assert listed == there
    finally:
        ds.close()


@pytest.fixture(scope="module")
def stand_in_server(tmp_path_factory):
    from tests.sfmc_server import StandIn

    server = StandIn(tmp_path_factory.mktemp("sfmc"))
    old = {k: os.environ.get(k) for k in ("SFMC_CLIENT_ID", "SFMC_SECRET")}
    os.environ["SFMC_CLIENT_ID"], os.environ["SFMC_SECRET"] = server.client_id, server.secret
    yield server, (f"g{i}" for i in itertools.count())
    server.stop()
    for k, v in old.items():
        if v is None:
            os.environ.pop(k, None)
        else:
            os.environ[k] = v
