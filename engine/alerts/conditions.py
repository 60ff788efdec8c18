"""What is wrong right now: the alert conditions, a pure function of what is known.

`evaluate(facts, expected, rules, now)` returns the conditions that hold for one glider
at `now`, each with a key (which trouble), an event (which occurrence of it: a second
abort is a new event of the same key) and the sentence a pilot reads. `ended(alert,
facts, expected, now)` says, in one sentence, how an open alert's trouble ended ("surfaced
after 3.2 h overdue"). Both are pure, like the gate: the facts come from the journal and
the heartbeat files (engine.alerts.facts), the thresholds from the configuration
(engine.settings.alerts.AlertRules), the time from the engine's clock. What to send
follows from these in engine.alerts.pager.

The rules (each on or off, thresholds in `alerts:`):

- overdue: no fix by last fix + the glider's surface time + surfacing interval + margin;
  it ends when a newer fix arrives ("surfaced after N h overdue").
- abort: the newest surfacing's ABORT HISTORY count is above the previous surfacing's (an
  abort during the dive), below it (the glider was reset), or, with no previous surfacing,
  its last abort happened during the last dive; or its Because: line is none of the
  expected reasons. It ends at the next surfacing that is none of these.
- health: a watched sensor of the newest surfacing past its limits (leak detect, vacuum,
  battery, charge); the devices: error count above the previous surfacing's.
- engine: an outage (dockserver, journal, conflict, the cycle) lasting `degraded`; no cycle
  finished for `stalled`; the newest N plans refused by the safety check; no engine
  running for the glider at all (only the watchdog can see that one); the forecast the
  next plan would use refused by the gate (older than max_forecast_age_h, its span over,
  none at all), with what its fetch says (failing since when, why). It ends once the
  gate would plan on a forecast again.
- off_mission: once the glider has been within its mission's radius of its target (or its
  line), every fix since some time farther than `max_distance` for `for`; or the newest
  fix outside the operating area (unless that fix is doubted: then it is not where the glider is).
- implausible: the plausibility stage (engine.checks.plausibility) doubts the glider's input: the
  newest dialog names another vehicle, the newest fix is one the glider cannot be at, the
  forecast has no usable value at the glider. The cycle keeps these open doubts (the
  journal state `doubts`); each ends when the cycle closes it (a dialog of the glider's
  own, a trusted fix, a forecast planned on).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from datetime import datetime, timedelta
from typing import Mapping

import numpy as np

from engine.alerts.alert import ABORT, ENGINE, HEALTH, IMPLAUSIBLE, OFF_MISSION, OVERDUE
from engine.settings.alerts import AlertRules
from engine.geo import LocalFrame, distance_to_polyline, point_in_polygon
from engine.utc import parse_utc, utc_iso


@dataclass(frozen=True)
class Report:
    """One surfacing as the alert rules read it."""

    surfacing_id: int
    fix_time: datetime
    lat: float
    lon: float
    because: str | None = None
    abort_total: int | None = None
    abort_cause: str | None = None
    abort_details: str | None = None
    abort_time: datetime | None = None
    device_errors: int | None = None        # devices: errors, total since reset
    device_warnings: int | None = None
    sensors: Mapping[str, tuple[float, str]] = field(default_factory=dict)   # name -> (value, unit)


@dataclass(frozen=True)
class Outage:
    what: str               # "dockserver", "journal", "conflict", "engine cycle"
    started_at: datetime
    cycles: int
    error: str


@dataclass(frozen=True)
class ForecastFacts:
    """The forecast the next plan would be made on, as the heartbeat says, and the gate's word on it now."""

    source: str
    issued: datetime | None
    problem: str | None                      # why the gate would not plan on it now (None: it would)
    fetch: Mapping | None = None             # engine.flow.fetch: from, failing, failing_since, last_good


@dataclass(frozen=True)
class GliderFacts:
    """What the journal and the heartbeat file say about one glider."""

    glider: str
    latest: Report | None = None             # the newest fix (none in the future)
    previous: Report | None = None           # the one before it
    track: tuple[tuple[int, float, float, float], ...] = ()   # (surfacing id, fix time s, lat, lon), by time
    outage: Outage | None = None
    last_cycle: datetime | None = None       # the last cycle that finished (or when the engine started)
    engine_running: bool = True              # False only in the watchdog's eyes
    engine_pid: int | None = None
    refused_streak: int = 0                  # the newest plans refused by the safety check, in a row
    last_refusal: str | None = None
    doubts: Mapping[str, Mapping] = field(default_factory=dict)   # "vehicle"/"fix"/"forecast" -> event, text
    forecast: "ForecastFacts | None" = None  # the forecast the next plan would use (None: plans use none)


@dataclass(frozen=True)
class Expected:
    """What the glider's configuration says it should be doing."""

    dive_cycle_s: float                      # fix to fix: surface time + surfacing interval
    targets: tuple[tuple[float, float], ...]
    line: bool                               # line control (the targets in turn) or a virtual mooring
    radius_m: float
    operating_area: tuple | None = None


@dataclass(frozen=True)
class Condition:
    kind: str
    key: str                                 # which trouble, for this glider
    text: str
    event: str = ""                          # which occurrence: a new value while the key holds is a new alert
    details: Mapping = field(default_factory=dict)


def evaluate(facts: GliderFacts, expected: Expected, rules: AlertRules, now: datetime) -> list[Condition]:
    """Every condition that holds for the glider at `now`."""
    found: list[Condition] = []
    if rules.overdue:
        found += _overdue(facts, expected, rules, now)
    if rules.abort:
        found += _abort(facts, expected, rules)
    if rules.health:
        found += _health(facts, rules)
    if rules.engine:
        found += _engine(facts, rules, now)
    if rules.off_mission:
        found += _off_mission(facts, expected, rules, now)
    if rules.implausible:
        found += _implausible(facts)
    return found


# ---------------------------------------------------------------------------- the rules


def _overdue(f: GliderFacts, x: Expected, rules: AlertRules, now: datetime) -> list[Condition]:
    s = f.latest
    if s is None:
        return []
    expected_at = s.fix_time + timedelta(seconds=x.dive_cycle_s)
    if now < expected_at + timedelta(seconds=rules.overdue_margin_s):
        return []
    text = (f"{f.glider} is overdue: no surfacing since the fix at {_t(s.fix_time)} ({_at(s)}); it was expected "
            f"about {_t(expected_at)}, {_span(now - expected_at)} ago")
    return [Condition(OVERDUE, "overdue", text, str(s.surfacing_id),
                      {"last_fix": utc_iso(s.fix_time), "expected_at": utc_iso(expected_at)})]


def _abort(f: GliderFacts, x: Expected, rules: AlertRules) -> list[Condition]:
    s, p = f.latest, f.previous
    if s is None:
        return []
    said = []
    if s.abort_total is not None:
        before = p.abort_total if p is not None else None
        cause = " ".join(filter(None, [s.abort_cause, f"({s.abort_details})" if s.abort_details else None]))
        when = f" at {_t(s.abort_time)}" if s.abort_time is not None else ""
        if before is not None and s.abort_total > before:
            said.append(f"it aborted{': ' + cause if cause else ''}{when} (ABORT HISTORY {before} -> "
                        f"{s.abort_total} since the previous surfacing)")
        elif before is not None and s.abort_total < before:
            said.append(f"it was reset: its ABORT HISTORY count fell from {before} to {s.abort_total} (only a reset "
                        "zeroes it)")
        elif before is None and s.abort_total > 0 and s.abort_time is not None \
                and s.abort_time >= s.fix_time - timedelta(seconds=x.dive_cycle_s + rules.overdue_margin_s):
            said.append(f"it aborted{': ' + cause if cause else ''}{when}, during its last dive")
    if _unexpected(s.because, rules.expected_because):
        said.append(f"it surfaced because: {s.because}")
    if not said:
        return []
    text = f"{f.glider} needs a pilot: " + "; ".join(said) + f" (fix at {_t(s.fix_time)}, {_at(s)})"
    return [Condition(ABORT, "abort", text, str(s.surfacing_id), {"surfacing_id": s.surfacing_id})]


def _unexpected(because: str | None, expected: tuple[str, ...]) -> bool:
    if because is None or not expected:
        return False
    low = because.lower()
    return not any(e.lower() in low for e in expected)


def _health(f: GliderFacts, rules: AlertRules) -> list[Condition]:
    s, p = f.latest, f.previous
    if s is None:
        return []
    found = []
    for sensor, label, low, high in rules.limits:
        reading = s.sensors.get(sensor)
        if reading is None:
            continue
        value, unit = reading
        if low is not None and value < low:
            past = f"below its limit {low:g}"
        elif high is not None and value > high:
            past = f"above its limit {high:g}"
        else:
            continue
        text = f"{f.glider}: {label} {sensor} = {value:.4g} {unit}, {past} (surfacing at {_t(s.fix_time)})"
        found.append(Condition(HEALTH, f"limit:{sensor}", text, "", {"sensor": sensor, "label": label}))
    if rules.device_errors and s.device_errors is not None and p is not None and p.device_errors is not None \
            and s.device_errors > p.device_errors:
        warnings = f", warnings {s.device_warnings}" if s.device_warnings is not None else ""
        text = (f"{f.glider}: device errors rose from {p.device_errors} to {s.device_errors} since the previous "
                f"surfacing{warnings} (surfacing at {_t(s.fix_time)}); `use` on the glider says which device")
        found.append(Condition(HEALTH, "device_errors", text, str(s.surfacing_id), {"surfacing_id": s.surfacing_id}))
    return found


def _engine(f: GliderFacts, rules: AlertRules, now: datetime) -> list[Condition]:
    found = []
    if not f.engine_running:
        pid = f" (pid {f.engine_pid})" if f.engine_pid else ""
        last = f"; its last cycle finished at {_t(f.last_cycle)}" if f.last_cycle is not None else ""
        found.append(Condition(ENGINE, "engine:process", f"{f.glider}: no GENIoS engine is running for it{pid}{last}: "
                                                         "nothing is watching its surfacings or flying it"))
    elif f.last_cycle is not None and (now - f.last_cycle).total_seconds() >= rules.stalled_s:
        found.append(Condition(ENGINE, "engine:stalled",
                               f"{f.glider}: no engine cycle has finished for {_span(now - f.last_cycle)} (the last "
                               f"at {_t(f.last_cycle)}): a dockserver call or the engine is hung",
                               "", {"last_cycle": utc_iso(f.last_cycle)}))
    o = f.outage
    if o is not None and (now - o.started_at).total_seconds() >= rules.degraded_s:
        found.append(Condition(ENGINE, "engine:degraded",
                               f"{f.glider}: the engine cannot do its job: the {o.what} has been failing for "
                               f"{_span(now - o.started_at)} ({o.cycles} cycles): {o.error}",
                               utc_iso(o.started_at), {"what": o.what, "started_at": utc_iso(o.started_at)}))
    fc = f.forecast
    if fc is not None and fc.problem is not None and not _first_fetch_under_way(fc):
        fetch = fc.fetch or {}
        why = ""
        if fetch.get("failing"):
            since = f" since {_t(parse_utc(fetch['failing_since']))}" if fetch.get("failing_since") else ""
            why = f"; fetching it has failed{since}: {fetch['failing']}"
        found.append(Condition(ENGINE, "engine:forecast",
                               f"{f.glider}: {fc.problem}{why}; the glider flies its last waypoints until a "
                               "forecast can be planned on (or switch it to planner naive)",
                               utc_iso(fc.issued) if fc.issued is not None else "none",
                               {"source": fc.source}))
    if f.refused_streak >= rules.refused_in_a_row:
        newest = f"; the newest: {f.last_refusal}" if f.last_refusal else ""
        found.append(Condition(ENGINE, "engine:refused",
                               f"{f.glider}: the last {f.refused_streak} plans were refused by the safety check, so "
                               f"nothing new goes to the glider{newest}"))
    return found


def _first_fetch_under_way(fc: ForecastFacts) -> bool:
    """No forecast yet because the first fetch has not come back: not a failure (yet)."""
    fetch = fc.fetch or {}
    return fc.issued is None and bool(fetch) and not fetch.get("failing") and not fetch.get("last_good")


def _off_mission(f: GliderFacts, x: Expected, rules: AlertRules, now: datetime) -> list[Condition]:
    s = f.latest
    found = []
    doubted = (f.doubts.get("fix") or {}).get("event")
    if s is not None and rules.operating_area and x.operating_area and doubted != str(s.surfacing_id) \
            and not point_in_polygon(s.lat, s.lon, x.operating_area):
        found.append(Condition(OFF_MISSION, "off_mission:area",
                               f"{f.glider} is outside its operating area: fix at {_t(s.fix_time)} ({_at(s)})"))
    if not f.track:
        return found
    track = np.array(f.track, dtype=float)[:, 1:]          # (time s, lat, lon)
    d = distance_from_mission_m(track[:, 1], track[:, 2], x)
    reached = np.nonzero(d <= x.radius_m)[0]
    if not len(reached):
        return found       # still on its way there: distance alone says nothing yet
    near = np.nonzero(d[reached[0]:] <= rules.max_distance_m)[0]
    first_far = reached[0] + (near[-1] + 1 if len(near) else 0)
    if first_far >= len(d):
        return found
    since = datetime.fromtimestamp(track[first_far, 0], tz=now.tzinfo)
    if (now - since).total_seconds() < rules.off_for_s:
        return found
    what = "line" if x.line else "target"
    last = datetime.fromtimestamp(track[-1, 0], tz=now.tzinfo)
    found.append(Condition(
        OFF_MISSION, "off_mission:distance",
        f"{f.glider} is off its mission: {d[-1] / 1000:.1f} km from its {what} at the fix at {_t(last)}, farther "
        f"than {rules.max_distance_m / 1000:g} km at every fix since {_t(since)} ({_span(now - since)})",
        str(f.track[first_far][0]), {"since": utc_iso(since)}))
    return found


DOUBTS = ("vehicle", "fix", "forecast")   # what the plausibility stage doubts (engine.run.cycle keeps them)


def _implausible(f: GliderFacts) -> list[Condition]:
    found = []
    for what in DOUBTS:
        doubt = f.doubts.get(what)
        if isinstance(doubt, Mapping) and doubt.get("text"):   # the text says what, and that it is not used
            found.append(Condition(IMPLAUSIBLE, f"implausible:{what}", f"{f.glider}: {doubt['text']}",
                                   str(doubt.get("event", "")), {"since": doubt.get("since")}))
    return found


def distance_from_mission_m(lats, lons, x: Expected) -> np.ndarray:
    """Distance (m) of each position from the station (virtual mooring) or from the line's legs."""
    lats, lons = np.atleast_1d(np.asarray(lats, float)), np.atleast_1d(np.asarray(lons, float))
    frame = LocalFrame(*x.targets[0])
    px, py = frame.to_xy(lats, lons)
    points = [frame.to_xy(*t) for t in (x.targets if x.line else x.targets[:1])]
    if len(points) == 1:
        return np.hypot(px - points[0][0], py - points[0][1])
    # The line is flown target to target and round again: every leg, the last back to the first.
    return distance_to_polyline(px, py, points, closed=True)


# ---------------------------------------------------------------------------- how it ended


def ended(alert: Mapping, facts: GliderFacts, expected: Expected, now: datetime) -> str:
    """One sentence for the cleared message of `alert` (a journal row: key, details, text)."""
    key, details, g, s = alert["key"], alert.get("details") or {}, facts.glider, facts.latest
    newer = s is not None and "last_fix" in details and s.fix_time > parse_utc(details["last_fix"])
    if key == "overdue" and newer:
        expected_at = parse_utc(details["expected_at"])
        return (f"{g} surfaced after {_span(s.fix_time - expected_at)} overdue: fix at {_t(s.fix_time)} ({_at(s)}), "
                f"expected about {_t(expected_at)}")
    after = s is not None and "surfacing_id" in details and s.surfacing_id != details["surfacing_id"]
    if key == "abort" and after:
        because = f" (because: {s.because})" if s.because else ""
        return f"{g} surfaced normally again at {_t(s.fix_time)}{because}"
    if key == "device_errors" and after:
        total = f" ({s.device_errors} since reset)" if s.device_errors is not None else ""
        return f"{g}: no new device errors at the surfacing at {_t(s.fix_time)}{total}"
    if key.startswith("limit:") and s is not None and details.get("sensor") in s.sensors:
        value, unit = s.sensors[details["sensor"]]
        return (f"{g}: {details.get('label', details['sensor'])} back within its limits: {details['sensor']} = "
                f"{value:.4g} {unit} (surfacing at {_t(s.fix_time)})")
    if key == "engine:degraded" and "started_at" in details:
        started = parse_utc(details["started_at"])
        return f"{g}: the {details.get('what', 'engine')} works again (it had failed since {_t(started)}, " \
               f"{_span(now - started)})"
    if key == "engine:stalled":
        last = f" (the last at {_t(facts.last_cycle)})" if facts.last_cycle is not None else ""
        return f"{g}: engine cycles are finishing again{last}"
    if key == "engine:process" and facts.engine_running:
        pid = f" (pid {facts.engine_pid})" if facts.engine_pid else ""
        return f"{g}: a GENIoS engine is running for it again{pid}"
    if key == "engine:forecast":
        fc = facts.forecast
        if fc is None:
            return f"{g}: its plans no longer wait for a forecast"
        issued = f", issued {_t(fc.issued)}" if fc.issued is not None else ""
        return f"{g}: planning on a forecast again: {fc.source}{issued}"
    if key == "engine:refused" and facts.refused_streak == 0:
        return f"{g}: a new plan passed the safety check"
    if key == "off_mission:area" and s is not None:
        return f"{g} is back inside its operating area: fix at {_t(s.fix_time)} ({_at(s)})"
    if key == "off_mission:distance" and s is not None:
        d = float(distance_from_mission_m(s.lat, s.lon, expected)[0])
        return f"{g} is back on its mission: {d / 1000:.1f} km from its {'line' if expected.line else 'target'} " \
               f"at the fix at {_t(s.fix_time)}"
    if key == "implausible:vehicle":
        return f"{g}: the newest dialog in its folder is its own again" + (
            f" (fix at {_t(s.fix_time)}, {_at(s)})" if s is not None else "")
    if key == "implausible:fix" and s is not None:
        return f"{g}: a fix is trusted again: {_t(s.fix_time)} ({_at(s)})"
    if key == "implausible:forecast":
        return f"{g}: the forecast has a usable value at the glider again (or is no longer used)"
    return f"{g}: no longer so (it was: {alert.get('text', key)})"


# ---------------------------------------------------------------------------- wording


def _t(t: datetime) -> str:
    return f"{t:%Y-%m-%d %H:%M}Z"


def _at(s: Report) -> str:
    return f"{s.lat:.4f} {s.lon:.4f}"


def _span(d: timedelta) -> str:
    seconds = max(d.total_seconds(), 0.0)
    return f"{seconds / 60:.0f} min" if seconds < 3600 else f"{seconds / 3600:.1f} h"
