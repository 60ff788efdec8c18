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
