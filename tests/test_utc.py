"""Times a pilot types: ISO 8601 with a zone, read as UTC; anything else one line saying what is wrong."""
from __future__ import annotations

from datetime import datetime, timedelta, timezone

import pytest
from hypothesis import given, strategies as st

from engine.utc import given_utc

ZONES = st.integers(-14 * 60, 14 * 60).map(lambda m: timezone(timedelta(minutes=m)))
TIMES = st.datetimes(min_value=datetime(1990, 1, 1), max_value=datetime(2100, 1, 1))


@given(t=TIMES, zone=ZONES)
def test_a_time_with_its_zone_is_that_instant_in_utc(t, zone):
    given = t.replace(tzinfo=zone)
    got = given_utc(given.isoformat())
    assert got == given and got.utcoffset() == timedelta(0)
    assert given_utc(t.replace(tzinfo=timezone.utc).isoformat().replace("+00:00", "Z")) == t.replace(
        tzinfo=timezone.utc)


@given(t=TIMES)
def test_a_time_without_a_zone_is_refused_never_guessed(t):
    with pytest.raises(ValueError, match=r"has no time zone \(add Z for UTC\)"):
        given_utc(t.isoformat())
    with pytest.raises(ValueError, match="is a date: give the time too"):
        given_utc(t.date().isoformat())


@given(text=st.text(max_size=40))
def test_any_text_is_a_time_or_one_line_saying_why(text):
    try:
        got = given_utc(text)
    except ValueError as exc:
        assert "\n" not in str(exc)
    else:
        assert got.tzinfo is not None and got.utcoffset() == timedelta(0)


@pytest.mark.parametrize("text", ["0001-01-01T00:00:00+01:00", "9999-12-31T23:59:59-01:00"])
def test_a_time_whose_utc_instant_no_datetime_holds_is_one_line_not_a_traceback(text):
    with pytest.raises(ValueError, match=r"is outside the years 1-9999 in UTC"):
        given_utc(text)


@given(t=st.datetimes(), zone=ZONES)
def test_any_instant_with_any_zone_is_utc_or_one_line_saying_why(t, zone):
    try:
        got = given_utc(t.replace(tzinfo=zone).isoformat())
    except ValueError as exc:
        assert "\n" not in str(exc)
    else:
        assert got.utcoffset() == timedelta(0)
