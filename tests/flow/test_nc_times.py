"""CF time units as real files write them: every spelling of the reference date reads as the same instant."""
from __future__ import annotations

from datetime import datetime, timedelta, timezone

from hypothesis import given, strategies as st

from engine.flow.ncfile import parse_date

instants = st.datetimes(min_value=datetime(1900, 1, 1), max_value=datetime(2100, 1, 1)).map(
    lambda t: t.replace(microsecond=0, tzinfo=timezone.utc))
zones = st.integers(-12, 14).map(lambda h: timezone(timedelta(hours=h)))


@given(instants, zones)
def test_reference_dates_in_every_spelling(t, zone):
    local = t.astimezone(zone)
    offset = local.strftime("%z")
    for text in (t.strftime("%Y-%m-%d %H:%M:%S UTC"),          # ADCIRC: "2008-08-23 00:00:00 UTC"
                 t.strftime("%Y-%m-%dT%H:%M:%SZ"),
                 t.strftime("%Y-%m-%d %H:%M:%S"),              # no zone: CF says UTC (MARACOOS 2019)
                 local.strftime("%Y-%m-%dT%H:%M:%S") + offset[:3] + ":" + offset[3:],   # REMO's +00:00 style
                 local.strftime("%Y-%m-%d %H:%M:%S ") + offset,
                 f"{t.year}-{t.month}-{t.day} {t.hour}:{t.minute}:{t.second}"):          # unpadded, CF allows it
        assert parse_date(text) == t, text


@given(st.text(max_size=30))
def test_anything_else_is_not_a_date_and_never_raises(text):
    got = parse_date(text)
    assert got is None or got.tzinfo is not None


def test_dates_that_name_no_date_are_refused():
    assert parse_date("Met") is None        # example30a's "seconds since Met"
    assert parse_date("1970-01-01") == datetime(1970, 1, 1, tzinfo=timezone.utc)
