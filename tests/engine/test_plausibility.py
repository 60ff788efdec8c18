"""The plausibility stage, table-tested like the gate: the vehicle, the fix, the forecast's value at the glider."""
from __future__ import annotations

import math
from datetime import datetime, timedelta, timezone

import pytest
from hypothesis import given, strategies as st

from engine.checks import plausibility as p
from engine.geo import destination, distance_m
from engine.checks.plausibility import REACH, REGION, ForecastAtGlider, Fix, Limits

NOW = datetime(2023, 3, 10, 12, 0, tzinfo=timezone.utc)
H = timedelta(hours=1)
STATION = (31.3, -80.1333)                 # the Gray's Reef mooring
AREA = ((30.8, -81.2), (31.8, -81.2), (31.8, -79.6), (30.8, -79.6))
NO_AREA = Limits(speed_mps=0.3, max_current_mps=3.0, max_distance_from_deployment_m=300e3, targets=(STATION,))
WITH_AREA = Limits(speed_mps=0.3, max_current_mps=3.0, max_distance_from_deployment_m=300e3, operating_area=AREA,
                   targets=(STATION,))


STRONG = Limits(**{**WITH_AREA.__dict__, "reported_current_mps": 1.5})
AT_LIMIT = Limits(**{**WITH_AREA.__dict__, "reported_current_mps": 3.0})
BEYOND = Limits(**{**WITH_AREA.__dict__, "reported_current_mps": 40.0})    # a broken estimate: capped


def at(km: float, bearing: float = 0.0, *, after=4 * H, source=STATION, t0=NOW - 4 * H) -> Fix:
    lat, lon = destination(*source, bearing, km * 1000.0)
    return Fix(t0 + after, float(lat), float(lon))


TRUSTED = Fix(NOW - 4 * H, *STATION)


# ---------------------------------------------------------------------------- the vehicle

@pytest.mark.parametrize("vehicle, ok", [("usf-sam", True), (None, True), ("unit_0999", False), ("USF-SAM", False),
                                         ("usf-sam ", False)])
def test_the_vehicle_must_be_the_glider(vehicle, ok):
    why = p.vehicle_problem(vehicle, "usf-sam")
    assert (why is None) is ok
    if not ok:
        assert why.startswith(f"dialog names vehicle {vehicle}, not usf-sam") and "never planned from" in why


# ---------------------------------------------------------------------------- the fix

# name -> (fix, trusted, previous, limits, check (None: trusted), words the pilot reads)
FIXES = {
    "the first fix, at the station": (Fix(NOW, *STATION), None, None, NO_AREA, None, ""),
    "the first fix at 0 N 0 E, no area": (Fix(NOW, 0.0, 0.0), None, None, NO_AREA, REGION,
                                          "fix at 0.0000 N 0.0000 E (2023-03-10 12:00Z) is 9,071.4 km from the "
                                          "nearest mission target"),
    "0 N 0 E after a good fix, no area": (Fix(NOW, 0.0, 0.0), TRUSTED, None, NO_AREA, REGION,
                                          "from the nearest mission target, more than "
                                          "max_distance_from_deployment_km 300 (no operating_area)"),
    "0 N 0 E, with an area": (Fix(NOW, 0.0, 0.0), TRUSTED, None, WITH_AREA, REGION,
                              "outside safety.operating_area, more than max_distance_from_deployment_km 300"),
    "a flipped longitude sign": (Fix(NOW, 31.3, 80.1333), TRUSTED, None, WITH_AREA, REGION, "outside"),
    "5 km outside the area: steered back, not doubted": (Fix(NOW, 31.845, -80.5), Fix(NOW - 4 * H, 31.79, -80.5),
                                                        None, WITH_AREA, None, ""),
    "250 km from the only target, no area": (at(250, 90, after=3 * 24 * H, t0=NOW - 3 * 24 * H), None, None,
                                             NO_AREA, None, ""),
    "not a position": (Fix(NOW, math.nan, 0.0), TRUSTED, None, NO_AREA, REGION, "is not a position"),
    "20 km in 4 h": (at(20), TRUSTED, None, WITH_AREA, None, ""),
    "30 km in 4 h, no current over 1 m/s reported": (at(30), TRUSTED, None, WITH_AREA, REACH,
                                                       "(at most 23.9 km at speed_mps 0.3 + a current of 1 m/s)"),
    "30 km in 4 h in a 1.5 m/s current the glider reported": (at(30), TRUSTED, None, STRONG, None, ""),
    "59 km in 4 h, where a 3 m/s current was reported (the limit)": (at(59), TRUSTED, None, AT_LIMIT, None, ""),
    "100 km in 4 h, inside the area": (at(100, 90), TRUSTED, None, WITH_AREA, REACH,
                                       "is 100.0 km from the last trusted fix (31.3000 N 80.1333 W, 4.0 h earlier): "
                                       "farther than the glider can go in that time (at most 23.9 km at speed_mps "
                                       "0.3 + a current of 1 m/s)"),
    "100 km in 4 h, a current faster than the limit reported": (at(100, 90), TRUSTED, None, BEYOND, REACH,
                                                                "(at most 59.9 km at speed_mps 0.3 + a current of "
                                                                "3 m/s)"),
    "300 m at the same second: GPS error": (at(0.3, after=0 * H, t0=TRUSTED.time), TRUSTED, None, WITH_AREA, None, ""),
    "2 km at the same second": (at(2, after=0 * H, t0=TRUSTED.time), TRUSTED, None, WITH_AREA, REACH,
                                "is 2.0 km from the last trusted fix (31.3000 N 80.1333 W, 0 min earlier)"),
    "a caught-up fix older than the trusted one": (at(10, after=-2 * H, t0=TRUSTED.time), TRUSTED, None, WITH_AREA,
                                                   None, ""),
    "an old fix far from the newer trusted one": (Fix(NOW - 5 * H, 31.3, -79.2), TRUSTED, None, WITH_AREA, REACH,
                                                  "(31.3000 N 80.1333 W, 60 min later)"),
}


@pytest.mark.parametrize("name", list(FIXES))
def test_every_fix(name):
    fix, trusted, previous, limits, check, words = FIXES[name]
    v = p.judge_fix(fix, trusted=trusted, previous=previous, limits=limits)
    assert v.check == check, v.problem
    assert (v.problem is None) is (check is None) and v.note is None
    if check is not None:
        assert words in v.problem and v.problem.endswith("recorded, never planned from") and "\n" not in v.problem


def test_two_fixes_in_a_row_re_anchor_a_moved_glider():
    moved = at(100, 90, after=3.9 * H)                       # 100 km east, doubted...
    again = at(1.0, 0, after=H, source=(moved.lat, moved.lon), t0=moved.time)   # ... and an hour later, 1 km on
    v = p.judge_fix(again, trusted=TRUSTED, previous=moved, limits=WITH_AREA)
    assert v.problem is None and v.check is None
    assert "from the last trusted fix (2023-03-10 08:00Z), farther than the glider can go, but 1.0 km from the " \
           "doubted fix before it (2023-03-10 11:54Z): two fixes in a row put the glider here" in v.note
    far_apart = at(100, 0, after=4.1 * H)                    # a second wild fix, disagreeing with the first
    assert p.judge_fix(far_apart, trusted=TRUSTED, previous=moved, limits=WITH_AREA).check == REACH
    outside = Fix(moved.time, 0.0, 0.0)                      # agreeing with a fix outside the region: never
    assert p.judge_fix(Fix(moved.time + H, 0.0, 0.0), trusted=TRUSTED, previous=outside,
                       limits=NO_AREA).check == REGION


def test_the_distance_outside_an_area():
    assert p.distance_outside_m(31.3, -80.0, AREA) == 0.0
    assert p.distance_outside_m(31.8, -80.0, AREA) == 0.0                         # on its edge
    north = p.distance_outside_m(31.9, -80.0, AREA)
    assert north == pytest.approx(float(distance_m(31.8, -80.0, 31.9, -80.0)), rel=1e-3)
    corner = p.distance_outside_m(31.9, -79.5, AREA)
    assert corner == pytest.approx(float(distance_m(31.8, -79.6, 31.9, -79.5)), rel=1e-2)
    across = ((-10.0, 179.0), (10.0, 179.0), (10.0, -179.0), (-10.0, -179.0))   # across the antimeridian
    assert p.distance_outside_m(0.0, 179.9, across) == 0.0
    assert p.distance_outside_m(0.0, -178.0, across) == pytest.approx(111e3, rel=0.01)


# ---------------------------------------------------------------------------- the forecast

SPAN = dict(source="ADCIRC f.nc", issued=NOW - 6 * H, valid_from=NOW - 6 * H, valid_until=NOW + 42 * H)
GLIDER = Fix(NOW - 0.2 * H, 31.3, -80.1333)

FORECASTS = {
    "a current": (dict(SPAN, u_mps=0.2, v_mps=-0.1, status="ok"), None),
    "exactly the limit": (dict(SPAN, u_mps=3.0, v_mps=0.0, status="ok"), None),
    "issued 5 min ahead of the engine's clock": (dict(SPAN, issued=NOW + 5 * timedelta(minutes=1), u_mps=0.2,
                                                      v_mps=0.0, status="ok"), None),
    "NaN": (dict(SPAN, u_mps=math.nan, v_mps=math.nan, status="no_data"),
            "forecast ADCIRC f.nc has no usable value at the glider (31.3000 N 80.1333 W, 2023-03-10 11:48Z): no data "
            "there (NaN, a fill or dry value), which is not a zero current: not planning on it"),
    "NaN the reader called ok": (dict(SPAN, u_mps=math.nan, v_mps=0.0, status="ok"), "no data there"),
    "infinite": (dict(SPAN, u_mps=math.inf, v_mps=0.0, status="ok"), "no data there"),
    "NaN in a joined forecast": (dict(SPAN, u_mps=math.nan, v_mps=math.nan, status="no_data", cycles=2),
                                 "(where cycles overlap the newest is used, never an older one)"),
    "outside the mesh": (dict(SPAN, u_mps=math.nan, v_mps=math.nan, status="outside"),
                         "the glider is outside the forecast's domain"),
    "out of its time": (dict(SPAN, u_mps=math.nan, v_mps=math.nan, status="out_of_time"),
                        "it is valid 2023-03-10 06:00Z to 2023-03-12 06:00Z, not at the fix time"),
    "a span wholly in 2101": (dict(SPAN, valid_from=datetime(2101, 1, 1, tzinfo=timezone.utc),
                                   valid_until=datetime(2101, 1, 3, tzinfo=timezone.utc), u_mps=0.1, v_mps=0.1,
                                   status="ok"), "it is valid 2101-01-01 00:00Z to 2101-01-03 00:00Z"),
    "issued in 2100": (dict(SPAN, issued=datetime(2100, 1, 1, tzinfo=timezone.utc), u_mps=0.1, v_mps=0.1,
                            status="ok"), "says it was issued 2100-01-01 00:00Z, 77 years in the future"),
    "50 m/s": (dict(SPAN, u_mps=50.0, v_mps=0.0, status="ok"),
               "gives 50 m/s at the glider (31.3000 N 80.1333 W, 2023-03-10 11:48Z), faster than max_current_mps 3"),
    "just over the limit": (dict(SPAN, u_mps=2.2, v_mps=2.2, status="ok"), "gives 3.11 m/s"),
    "-99999 read as a speed": (dict(SPAN, u_mps=-99999.0, v_mps=-99999.0, status="ok"), "gives 1.41e+05 m/s"),
}


@pytest.mark.parametrize("name", list(FORECASTS))
def test_every_forecast_value(name):
    facts, words = FORECASTS[name]
    why = p.forecast_problem(ForecastAtGlider(**facts), GLIDER, now=NOW, max_current_mps=3.0)
    if words is None:
        assert why is None
    else:
        assert words in why and why.endswith("not planning on it") and "\n" not in why


# ---------------------------------------------------------------------------- properties

STATUSES = st.sampled_from(["ok", "outside", "no_data", "out_of_time"])
SPEEDS = st.floats(allow_nan=True, allow_infinity=True, width=32) | st.sampled_from([-99999.0, 0.0, 3.0, 50.0])


@given(u=SPEEDS, v=SPEEDS, status=STATUSES, issued_h=st.floats(-100, 1e6), start_h=st.floats(-1e3, 1e6),
       length_h=st.floats(0, 1e3), limit=st.floats(0.5, 10))
def test_no_value_that_is_not_a_possible_current_ever_reaches_planning(u, v, status, issued_h, start_h, length_h,
                                                                       limit):
    start = GLIDER.time + timedelta(hours=start_h)
    f = ForecastAtGlider("f", NOW + timedelta(hours=issued_h), start, start + timedelta(hours=length_h), u, v, status)
    if p.forecast_problem(f, GLIDER, now=NOW, max_current_mps=limit) is None:
        assert status == "ok" and math.isfinite(u) and math.isfinite(v) and math.hypot(u, v) <= limit
        assert f.valid_from <= GLIDER.time <= f.valid_until and f.issued <= NOW + timedelta(minutes=10)


LIMITS = Limits(speed_mps=0.3, max_current_mps=3.0, max_distance_from_deployment_m=20_000e3, targets=(STATION,))
STEPS = st.lists(st.tuples(st.floats(1, 8 * 3600),            # seconds to the next fix
                           st.floats(0, 1),                    # the fraction of the possible ride taken
                           st.floats(0, 360),                  # toward
                           st.booleans(),                      # a garbage fix before it?
                           st.floats(1.05, 50), st.floats(0, 360)),   # how far beyond reach the garbage is, where
                 min_size=1, max_size=25)


@given(steps=STEPS)
def test_a_real_track_is_always_trusted_and_a_lone_wild_fix_never(steps):
    """Fixes judged in order as the cycle judges them: the trusted one is the last accepted; the fix
    before is offered for re-anchoring only when it was doubted."""
    trusted, before, doubted = Fix(NOW, *STATION), None, False
    true = trusted
    for dt_s, ride, toward, garbage, beyond, where in steps:
        fixes = []
        if garbage:
            t = true.time + timedelta(seconds=dt_s / 2)
            lat, lon = destination(true.lat, true.lon, where, beyond * LIMITS.reach_m(dt_s / 2))
            fixes.append((Fix(t, float(lat), float(lon)), False))
        lat, lon = destination(true.lat, true.lon, toward,
                               ride * (LIMITS.speed_mps + LIMITS.current_mps) * dt_s)
        true = Fix(true.time + timedelta(seconds=dt_s), float(lat), float(lon))
        fixes.append((true, True))
        for fix, real in fixes:
            v = p.judge_fix(fix, trusted=trusted, previous=before if doubted else None, limits=LIMITS)
            accepted = v.problem is None
            assert accepted is real, v.problem or v.note
            if accepted:    # reachable from the last trusted fix, or (re-anchored) from the one before it
                assert p.reach_problem(fix, trusted, LIMITS) is None or (
                    doubted and p.reach_problem(fix, before, LIMITS) is None)
                trusted = fix
            before, doubted = fix, not accepted
