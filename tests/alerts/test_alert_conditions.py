"""The alert conditions and the pager, table-tested like the gate: facts, time, thresholds -> what is wrong, what to send."""
from __future__ import annotations

import dataclasses
from datetime import datetime, timedelta, timezone

import pytest

from engine.alerts.alert import CLEARED, RAISED, REMINDER
from engine.alerts.conditions import (
    Condition, Expected, ForecastFacts, GliderFacts, Outage, Report, distance_from_mission_m, ended, evaluate,
)
from engine.alerts.pager import page
from engine.settings.alerts import AlertSettings
from engine.geo import destination
from engine.utc import utc_iso

UTC = timezone.utc
T0 = datetime(2023, 3, 10, 0, 0, tzinfo=UTC)
H = timedelta(hours=1)
STATION = (31.3, -80.1333)
AREA = ((30.8, -81.2), (31.8, -81.2), (31.8, -79.6), (30.8, -79.6))
CYCLE_S = 4 * 3600 + 12 * 60            # surfacing interval 4 h + 12 min at the surface
MOORING = Expected(dive_cycle_s=CYCLE_S, targets=(STATION,), line=False, radius_m=500.0, operating_area=AREA)
LINE = Expected(dive_cycle_s=CYCLE_S, targets=((31.3, -80.1333), (31.1667, -80.0)), line=True, radius_m=500.0)
RULES = AlertSettings().build().rules
NORMAL = "every 240 minutes [behavior surface_2 start_when = 9.0]"
SENSORS = {"m_battery": (15.0, "volts"), "m_vacuum": (8.0, "inHg"), "m_leakdetect_voltage": (2.5, "volts"),
           "m_lithium_battery_relative_charge": (90.0, "%")}


def report(n: int, at: datetime, *, lat=STATION[0], lon=STATION[1], because=NORMAL, total=0, errors=0, **kw):
    fields = dict(surfacing_id=n, fix_time=at, lat=lat, lon=lon, because=because, abort_total=total,
                  device_errors=errors, device_warnings=3, sensors=dict(SENSORS))
    fields.update(kw)
    return Report(**fields)


def facts(latest=None, previous=None, **kw) -> GliderFacts:
    return GliderFacts(glider="usf-sam", latest=latest, previous=previous, **kw)


def keys(conditions) -> list[str]:
    return sorted(c.key for c in conditions)


def only(conditions, key) -> Condition:
    [c] = [c for c in conditions if c.key == key]
    return c


# ---------------------------------------------------------------------------- overdue

@pytest.mark.parametrize("age, margin_min, overdue", [
    (timedelta(seconds=CYCLE_S), 60, False),                           # just expected
    (timedelta(seconds=CYCLE_S) + 59 * timedelta(minutes=1), 60, False),
    (timedelta(seconds=CYCLE_S) + H, 60, True),                        # expected + margin: overdue
    (timedelta(seconds=CYCLE_S) + 10 * H, 60, True),
    (timedelta(seconds=CYCLE_S), 0, True),                             # no margin
    (timedelta(0), 0, False),
])
def test_overdue_after_the_expected_surfacing_plus_the_margin(age, margin_min, overdue):
    rules = dataclasses.replace(RULES, overdue_margin_s=margin_min * 60.0)
    got = evaluate(facts(report(7, T0)), MOORING, rules, T0 + age)
    assert ("overdue" in keys(got)) is overdue
    if overdue:
        c = only(got, "overdue")
        assert c.kind == "overdue" and c.event == "7"
        assert c.text.startswith("usf-sam is overdue: no surfacing since the fix at 2023-03-10 00:00Z")
        assert "expected about 2023-03-10 04:12Z" in c.text


def test_no_surfacing_yet_or_overdue_off_is_never_overdue():
    assert evaluate(facts(), MOORING, RULES, T0 + 100 * H) == []
    off = dataclasses.replace(RULES, overdue=False)
    assert "overdue" not in keys(evaluate(facts(report(1, T0)), MOORING, off, T0 + 100 * H))


def test_the_overdue_notice_when_it_finally_calls_in():
    now = T0 + timedelta(seconds=CYCLE_S) + 2 * H
    [c] = [c for c in evaluate(facts(report(7, T0)), MOORING, RULES, now) if c.key == "overdue"]
    row = {"key": "overdue", "kind": "overdue", "event": c.event, "details": c.details, "text": c.text}
    later = report(8, T0 + timedelta(seconds=CYCLE_S) + 3.25 * H, lat=31.31)
    text = ended(row, facts(later, report(7, T0)), MOORING, later.fix_time + timedelta(minutes=1))
    assert text == ("usf-sam surfaced after 3.2 h overdue: fix at 2023-03-10 07:27Z (31.3100 -80.1333), "
                    "expected about 2023-03-10 04:12Z")


# ---------------------------------------------------------------------------- abort

@pytest.mark.parametrize("before, now_total, abort_time, because, says", [
    (0, 0, None, NORMAL, None),
    (0, 1, T0 - H, NORMAL, "it aborted: MS_ABORT_OVERDEPTH (overdepth) at 2023-03-09 23:00Z (ABORT HISTORY 0 -> 1"),
    (3, 3, T0 - 30 * H, NORMAL, None),                                   # the same old abort, printed again
    (3, 0, None, NORMAL, "it was reset: its ABORT HISTORY count fell from 3 to 0"),
    (None, 2, T0 - H, NORMAL, "during its last dive"),                    # the first surfacing seen
    (None, 2, T0 - 30 * H, NORMAL, None),                                 # an abort before this deployment's dive
    (0, 0, None, "Hardware abort", "it surfaced because: Hardware abort"),
    (0, 0, None, None, None),                                            # no Because: line read
])
def test_aborts_resets_and_unexpected_reasons(before, now_total, abort_time, because, says):
    previous = None if before is None else report(6, T0 - timedelta(seconds=CYCLE_S), total=before)
    latest = report(7, T0, total=now_total, abort_time=abort_time, because=because,
                    abort_cause="MS_ABORT_OVERDEPTH" if abort_time else None,
                    abort_details="overdepth" if abort_time else None)
    got = [c for c in evaluate(facts(latest, previous), MOORING, RULES, T0 + timedelta(minutes=5)) if c.kind == "abort"]
    if says is None:
        assert got == []
        return
    [c] = got
    assert c.key == "abort" and c.event == "7" and says in c.text
    assert c.text.startswith("usf-sam needs a pilot: ") and c.text.endswith("(fix at 2023-03-10 00:00Z, 31.3000 -80.1333)")


def test_an_unexpected_reason_is_none_of_the_expected_ones_in_any_case():
    rules = dataclasses.replace(RULES, expected_because=("BEHAVIOR SURFACE_", "mission start"))
    assert evaluate(facts(report(1, T0, because="Mission start [x]")), MOORING, rules, T0) == []
    anything = dataclasses.replace(RULES, expected_because=())
    assert evaluate(facts(report(1, T0, because="whatever")), MOORING, anything, T0) == []


def test_an_abort_ends_at_the_next_normal_surfacing():
    aborted = report(7, T0, total=1)
    row = {"key": "abort", "kind": "abort", "event": "7", "details": {"surfacing_id": 7}, "text": "..."}
    normal = report(8, T0 + 4 * H, total=1)
    assert evaluate(facts(normal, aborted), MOORING, RULES, normal.fix_time) == []
    assert ended(row, facts(normal, aborted), MOORING, normal.fix_time) == \
        f"usf-sam surfaced normally again at 2023-03-10 04:00Z (because: {NORMAL})"


# ---------------------------------------------------------------------------- health

@pytest.mark.parametrize("sensor, value, says", [
    ("m_battery", 10.9, "battery m_battery = 10.9 volts, below its limit 11"),
    ("m_battery", 11.0, None),
    ("m_vacuum", 11.8, "vacuum m_vacuum = 11.8 inHg, above its limit 11.5"),
    ("m_vacuum", 4.2, "vacuum m_vacuum = 4.2 inHg, below its limit 5"),
    ("m_leakdetect_voltage", 1.42, "leak detect (aft) m_leakdetect_voltage = 1.42 volts, below its limit 2"),
    ("m_lithium_battery_relative_charge", 9.5, "battery charge m_lithium_battery_relative_charge = 9.5 %"),
])
def test_sensors_past_their_limits(sensor, value, says):
    s = report(7, T0, sensors={**SENSORS, sensor: (value, SENSORS[sensor][1])})
    got = [c for c in evaluate(facts(s), MOORING, RULES, T0) if c.kind == "health"]
    if says is None:
        assert got == []
    else:
        [c] = got
        assert c.key == f"limit:{sensor}" and says in c.text


def test_device_errors_rising_since_the_previous_surfacing():
    prev = report(6, T0 - 4 * H, errors=1)
    got = evaluate(facts(report(7, T0, errors=3), prev), MOORING, RULES, T0)
    c = only(got, "device_errors")
    assert "device errors rose from 1 to 3 since the previous surfacing, warnings 3" in c.text
    assert evaluate(facts(report(7, T0, errors=1), prev), MOORING, RULES, T0) == []
    assert evaluate(facts(report(7, T0, errors=0), prev), MOORING, RULES, T0) == []   # a reset is the abort rule's


def test_a_limit_ends_when_the_sensor_is_back():
    row = {"key": "limit:m_vacuum", "kind": "health", "event": "",
           "details": {"sensor": "m_vacuum", "label": "vacuum"}, "text": "..."}
    assert ended(row, facts(report(8, T0)), MOORING, T0) == \
        "usf-sam: vacuum back within its limits: m_vacuum = 8 inHg (surfacing at 2023-03-10 00:00Z)"


# ---------------------------------------------------------------------------- engine

@pytest.mark.parametrize("outage_min, says", [(14, None), (15, "15 min"), (300, "5.0 h")])
def test_a_glider_degraded_for_longer_than_the_threshold(outage_min, says):
    o = Outage("dockserver", T0, 90, "cannot list logs/: Connection reset")
    got = evaluate(facts(outage=o, last_cycle=T0 + outage_min * timedelta(minutes=1)), MOORING, RULES,
                   T0 + outage_min * timedelta(minutes=1))
    assert ("engine:degraded" in keys(got)) is (says is not None)
    if says:
        c = only(got, "engine:degraded")
        assert c.event == utc_iso(T0)
        assert c.text == (f"usf-sam: the engine cannot do its job: the dockserver has been failing for {says} "
                          "(90 cycles): cannot list logs/: Connection reset")


def test_stalled_cycles_refused_plans_and_no_engine():
    now = T0 + H
    assert keys(evaluate(facts(last_cycle=now - timedelta(minutes=9)), MOORING, RULES, now)) == []
    assert keys(evaluate(facts(last_cycle=now - timedelta(minutes=10)), MOORING, RULES, now)) == ["engine:stalled"]
    got = evaluate(facts(refused_streak=3, last_refusal="refused by the safety check: leg 2 is 41 km"),
                   MOORING, RULES, now)
    assert "the last 3 plans were refused" in only(got, "engine:refused").text and "leg 2 is 41 km" in got[0].text
    assert evaluate(facts(refused_streak=2), MOORING, RULES, now) == []
    gone = evaluate(facts(engine_running=False, engine_pid=4242, last_cycle=now - 2 * H), MOORING, RULES, now)
    assert keys(gone) == ["engine:process"]           # not also "stalled": there is no engine to be stalled
    assert "no GENIoS engine is running for it (pid 4242)" in gone[0].text


def test_a_forecast_the_gate_refuses_is_an_engine_alert_unless_the_first_fetch_is_still_under_way():
    now = T0 + H
    stale = ForecastFacts("cmems-20230305T0000Z.nc", T0 - 5 * 24 * H, "forecast cmems was issued ... 5 days ago, "
                          "more than max_forecast_age_h 48: not planning on it",
                          {"from": "http://tds/x", "failing": "http://tds/x: no answer within 900 s: given up",
                           "failing_since": "2023-03-08T06:00:00Z", "last_good": "cmems-20230305T0000Z.nc"})
    got = only(evaluate(facts(forecast=stale), MOORING, RULES, now), "engine:forecast")
    assert got.kind == "engine" and got.event == utc_iso(T0 - 5 * 24 * H)
    assert got.text.startswith("usf-sam: forecast cmems was issued ... 5 days ago") and \
        "fetching it has failed since 2023-03-08 06:00Z: http://tds/x: no answer within 900 s" in got.text
    fresh = dataclasses.replace(stale, problem=None)
    assert evaluate(facts(forecast=fresh), MOORING, RULES, now) == []
    first = ForecastFacts("no file matching *.nc in /f yet", None, "no forecast to plan on (...)",
                          {"from": "http://tds/x", "failing": None, "failing_since": None, "last_good": None})
    assert evaluate(facts(forecast=first), MOORING, RULES, now) == []          # the first fetch has not come back
    failed = dataclasses.replace(first, fetch={**first.fetch, "failing": "refused", "failing_since": utc_iso(T0)})
    assert keys(evaluate(facts(forecast=failed), MOORING, RULES, now)) == ["engine:forecast"]
    alert = {"key": "engine:forecast", "details": {}, "text": got.text}
    assert ended(alert, facts(forecast=dataclasses.replace(stale, source="cmems-20230310T0000Z.nc", issued=T0,
                                                           problem=None)), MOORING, now) == \
        "usf-sam: planning on a forecast again: cmems-20230310T0000Z.nc, issued 2023-03-10 00:00Z"


# ---------------------------------------------------------------------------- off mission

def _track_from(distances_km, start=T0, every=timedelta(seconds=CYCLE_S)):
    track = []
    for i, d in enumerate(distances_km):
        lat, lon = destination(STATION[0], STATION[1], 90.0, d * 1000.0)
        track.append((i + 1, (start + i * every).timestamp(), float(lat), float(lon)))
    return tuple(track)


@pytest.mark.parametrize("distances_km, hours_after_last, off", [
    ([70, 50, 30, 10, 6], 0, False),                 # in transit: never reached the station
    ([70, 0.2, 1, 6, 7, 8, 9], 0, True),             # far at every fix for 12.6 h (from the first far fix)
    ([70, 0.2, 1, 6, 7, 8], 0, False),               # ... for 8.4 h only
    ([70, 0.2, 1, 6, 7], 0, False),                  # far for 4.2 h only
    ([70, 0.2, 1, 6, 7], 8, True),                   # ... and still not back 8 h after the last fix
    ([70, 0.2, 6, 7, 3, 6], 0, False),               # back within 5 km in between: the clock restarts
    ([0.3, 6, 7, 8, 9], 0, True),
])
def test_off_its_mission_once_it_had_reached_it(distances_km, hours_after_last, off):
    track = _track_from(distances_km)
    last = track[-1]
    latest = report(last[0], datetime.fromtimestamp(last[1], UTC), lat=last[2], lon=last[3])
    now = latest.fix_time + hours_after_last * H
    got = [c for c in evaluate(facts(latest, track=track), MOORING, RULES, now) if c.key == "off_mission:distance"]
    assert bool(got) is off
    if off:
        assert "km from its target at the fix at" in got[0].text and "farther than 5 km at every fix since" in got[0].text


def test_outside_the_operating_area_at_once():
    got = evaluate(facts(report(7, T0, lat=32.0)), MOORING, RULES, T0)
    assert keys(got) == ["off_mission:area"] and "is outside its operating area: fix at" in got[0].text
    off = dataclasses.replace(RULES, operating_area=False)
    assert evaluate(facts(report(7, T0, lat=32.0)), MOORING, off, T0) == []


# ---------------------------------------------------------------------------- implausible

DOUBTS = {
    "vehicle": {"event": "8",
                "text": "dialog names vehicle unit_0999, not usf-sam (...): recorded, never planned from"},
    "fix": {"event": "7", "text": "fix at 0.0000 N 0.0000 E (...) is 3,540.2 km outside safety.operating_area, "
                                  "more than max_distance_from_deployment_km 300: recorded, never planned from"},
    "forecast": {"event": "ADCIRC f.nc 2023-03-10", "text": "forecast ADCIRC f.nc has no usable value at the "
                                                           "glider (...): not planning on it"},
}


def test_each_doubt_of_the_plausibility_stage_is_one_implausible_alert_in_its_own_words():
    got = evaluate(facts(report(6, T0), doubts=DOUBTS), MOORING, RULES, T0)
    assert keys(got) == ["implausible:fix", "implausible:forecast", "implausible:vehicle"]
    for what, doubt in DOUBTS.items():
        c = only(got, f"implausible:{what}")
        assert c.kind == "implausible" and c.text == f"usf-sam: {doubt['text']}" and c.event == doubt["event"]
    off = dataclasses.replace(RULES, implausible=False)
    assert evaluate(facts(report(6, T0), doubts=DOUBTS), MOORING, off, T0) == []


def test_a_doubted_fix_outside_the_area_is_not_also_off_mission():
    doubted = {"fix": dict(DOUBTS["fix"], event="7")}
    got = evaluate(facts(report(7, T0, lat=0.0, lon=0.0), doubts=doubted), MOORING, RULES, T0)
    assert keys(got) == ["implausible:fix"]            # one alert: the fix is doubted, not the glider lost
    trusted_but_out = evaluate(facts(report(8, T0, lat=32.0), doubts=doubted), MOORING, RULES, T0)
    assert "off_mission:area" in keys(trusted_but_out)


def test_an_implausible_alert_ends_when_the_cycle_closes_its_doubt():
    back = facts(report(9, T0 + 4 * H))
    assert ended({"key": "implausible:fix"}, back, MOORING, T0) == \
        "usf-sam: a fix is trusted again: 2023-03-10 04:00Z (31.3000 -80.1333)"
    assert "the newest dialog in its folder is its own again" in ended({"key": "implausible:vehicle"}, back,
                                                                      MOORING, T0)
    assert "usable value at the glider again" in ended({"key": "implausible:forecast"}, back, MOORING, T0)
    conditions = evaluate(back, MOORING, RULES, T0 + 4 * H)
    open_alert = {"kind": "implausible", "key": "implausible:fix", "event": "7", "state": RAISED,
                  "time": utc_iso(T0), "details": {}}
    [cleared] = page(conditions=conditions, open_alerts=[open_alert], now=T0 + 4 * H, reminder_s=7200,
                     ended=lambda a: ended(a, back, MOORING, T0 + 4 * H))
    assert cleared.state == CLEARED and cleared.key == "implausible:fix"


def test_distance_from_a_line_is_from_its_nearest_leg():
    a, b = LINE.targets
    mid = ((a[0] + b[0]) / 2, (a[1] + b[1]) / 2)
    assert distance_from_mission_m(*mid, LINE)[0] < 50
    lat, lon = destination(b[0], b[1], 135.0, 2000.0)          # beyond the end B, away from A
    assert distance_from_mission_m(lat, lon, LINE)[0] == pytest.approx(2000.0, rel=0.01)
    assert distance_from_mission_m(*mid, MOORING)[0] > 9000


# ---------------------------------------------------------------------------- the pager

C = Condition("overdue", "overdue", "usf-sam is overdue", "7", {"last_fix": "x"})


def row(key="overdue", event="7", state=RAISED, at=T0, kind="overdue"):
    return {"key": key, "event": event, "state": state, "time": utc_iso(at), "kind": kind, "text": "was",
            "details": {"raised_at": utc_iso(T0)}}


@pytest.mark.parametrize("conditions, open_alerts, minutes, states", [
    ([C], [], 0, [RAISED]),                                        # new trouble: raised
    ([C], [row()], 119, []),                                       # still so, no reminder yet: nothing twice
    ([C], [row()], 120, [REMINDER]),                               # reminder after 2 h
    ([C], [row(state=REMINDER, at=T0 + 2 * H)], 239, []),          # the next one 2 h after the last message
    ([C], [row(state=REMINDER, at=T0 + 2 * H)], 240, [REMINDER]),
    ([C], [row(event="6")], 10, [RAISED]),                         # a new event of the same trouble
    ([], [row()], 10, [CLEARED]),                                  # over: cleared
    ([], [row(key="engine:process", kind="engine")], 10, []),      # out of this evaluation's scope
])
def test_one_alert_per_event_a_reminder_while_it_lasts_cleared_when_it_ends(conditions, open_alerts, minutes, states):
    got = page(conditions=conditions, open_alerts=open_alerts, now=T0 + minutes * timedelta(minutes=1),
               reminder_s=7200, ended=lambda a: f"ended: {a['text']}", scope=lambda key: key != "engine:process")
    assert [p.state for p in got] == states
    for p in got:
        if p.state == REMINDER:
            assert p.text == "reminder, still so since 2023-03-10 00:00Z: usf-sam is overdue"
        if p.state == CLEARED:
            assert p.text == "ended: was" and p.details["cleared_at"]


def test_no_reminders_when_they_are_off():
    assert page(conditions=[C], open_alerts=[row()], now=T0 + 100 * H, reminder_s=0, ended=str) == []
