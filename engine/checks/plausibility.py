"""Plausibility: is this input the glider's, and possible, before anything is planned from it?

The stage between a parsed surfacing and planning, beside the gate (engine.checks.gate says
what may be uploaded; this says what may be believed). Pure functions of small
records: no I/O, no clock; the cycle (engine.run.cycle) gathers the facts from the
journal and the forecast, asks here, and records the answer: a fix that fails is
kept with `rejected` set to the one line returned here, journaled once, raised as an
`implausible` alert, and never becomes the latest surfacing; a forecast that fails is
not planned on for that surfacing.

The rules:

- The vehicle is this glider: a dialog whose `Vehicle Name:` names another vehicle
  (a dialog copied into the wrong folder, a dockserver misconfigured) is never this
  glider's fix, whatever its file is called. A dialog with no name at all is accepted:
  the parser names it after its header or its file, and truncated real dialogs lack
  the line.
- The fix is in the deployment region: within `max_distance_from_deployment_km` of the
  operating area (inside it, or outside by less: a glider pushed out of its area must
  still be steered back), or, without an operating area, of the nearest mission target.
  A fix at 0 N 0 E, a sign flipped, a garbled degree are far outside it.
- The fix is reachable from the last trusted one: the distance between them is at most
  `GPS_ERROR_M` plus `REACH_SLACK` times (the glider's speed + the strongest current)
  times the time between them. The strongest current is the strongest the glider has
  reported or the forecast gives where it was, but never less than `CURRENT_FLOOR_MPS`
  (a current it has not met yet) nor more than `max_current_mps` (the strongest GENIoS
  believes in anywhere). The GPS allowance keeps a fix taken seconds after another from
  being rejected for a few metres.
- Re-anchoring: a glider that really was moved (recovered and redeployed, towed) is
  not reachable from its last trusted fix, and never would be. A fix that fails only
  reachability, but is reachable from the fix just before it (itself in the region,
  itself doubted), is trusted: two fixes in a row agree on where the glider is, so it
  is there. The cycle journals that in one line. One fix alone never moves the glider.
- The forecast's value at the glider (its fix, at the fix time) is usable: the forecast
  was not issued in the future, its span holds the fix time, the glider is inside its
  domain, the value is a number (NaN, a fill or dry value is no data, never a zero
  current) and no faster than `max_current_mps` (50 m/s, or -99999 read as a speed,
  is a broken file or a wrong unit).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from datetime import datetime
from typing import Sequence

import numpy as np

from engine.checks.gate import CLOCK_AHEAD_TOLERANCE_S, _span
from engine.geo import LocalFrame, distance_m
from engine.checks.safety import point_in_polygon

# Two GPS fixes may each be a few hundred metres off (a poor fix, few satellites).
GPS_ERROR_M = 500.0
# On top of the strongest current: the glider's speed is an estimate too.
REACH_SLACK = 1.25
# The strongest current assumed however weak the ones reported so far: a shelf tide or a
# wind-driven jet the glider has not met yet (a western boundary current shows in its reports).
CURRENT_FLOOR_MPS = 1.0

# What the cycle records as `check` for each kind of failure.
VEHICLE, REGION, REACH = "vehicle", "region", "reach"

NEVER = "recorded, never planned from"


@dataclass(frozen=True)
class Fix:
    """A GPS fix: UTC time, decimal degrees."""

    time: datetime
    lat: float
    lon: float

    def where(self) -> str:
        return (f"{abs(self.lat):.4f} {'N' if self.lat >= 0 else 'S'} "
                f"{abs(self.lon):.4f} {'E' if self.lon >= 0 else 'W'}")

    def when(self) -> str:
        return f"{self.time:%Y-%m-%d %H:%M}Z"


@dataclass(frozen=True)
class Limits:
    """What the configuration says is possible for one glider."""

    speed_mps: float                            # the glider's through-water speed (glider.speed_mps)
    max_current_mps: float                      # safety.max_current_mps
    max_distance_from_deployment_m: float       # safety.max_distance_from_deployment_km, in metres
    operating_area: Sequence[tuple[float, float]] | None = None
    targets: tuple[tuple[float, float], ...] = ()
    reported_current_mps: float = 0.0           # the strongest current the glider or the forecast has given

    @property
    def current_mps(self) -> float:
        """The strongest current the glider may have met since its last trusted fix."""
        return min(self.max_current_mps, max(CURRENT_FLOOR_MPS, self.reported_current_mps))

    def reach_m(self, dt_s: float) -> float:
        """The farthest a glider gets in `dt_s` seconds (either way), GPS error included."""
        return GPS_ERROR_M + REACH_SLACK * (self.speed_mps + self.current_mps) * abs(dt_s)


def limits_of(cfg, reported_current_mps: float = 0.0) -> Limits:
    """The limits of a glider's configuration (engine.config.GliderConfig), with the strongest current seen."""
    s = cfg.safety
    return Limits(speed_mps=cfg.glider.speed_mps, max_current_mps=s.max_current_mps,
                  max_distance_from_deployment_m=s.max_distance_from_deployment_km * 1000.0,
                  operating_area=s.operating_area, targets=tuple(cfg.mission.targets),
                  reported_current_mps=reported_current_mps)


@dataclass(frozen=True)
class FixVerdict:
    """`problem`: why the fix must never be planned from (None: it may); `check`: which rule
    (VEHICLE, REGION, REACH); `note`: a trusted fix the pilot must hear of (it re-anchored)."""

    problem: str | None = None
    check: str | None = None
    note: str | None = None


# ---------------------------------------------------------------------------- the vehicle


def vehicle_problem(vehicle: str | None, glider: str) -> str | None:
    """Why a dialog is not this glider's (one line), or None when it is (or names no vehicle)."""
    if vehicle is None or vehicle == glider:
        return None
    return f"dialog names vehicle {vehicle}, not {glider} (another glider's dialog in {glider}'s folder?): {NEVER}"


# ---------------------------------------------------------------------------- the fix


def _km(metres: float) -> str:
    return f"{metres / 1000:,.1f} km"


def distance_outside_m(lat: float, lon: float, polygon: Sequence[tuple[float, float]]) -> float:
    """0 inside the polygon (or on its edge), else the distance to its nearest edge (m)."""
    if point_in_polygon(lat, lon, polygon):
        return 0.0
    frame = LocalFrame(lat, lon)
    xs, ys = frame.to_xy(np.array([p[0] for p in polygon], float), np.array([p[1] for p in polygon], float))
    best = math.inf
    for (ax, ay), (bx, by) in zip(zip(xs, ys), list(zip(xs, ys))[1:] + [(xs[0], ys[0])]):
        dx, dy = bx - ax, by - ay
        length2 = dx * dx + dy * dy
        u = 0.0 if length2 == 0 else min(1.0, max(0.0, -(ax * dx + ay * dy) / length2))
        best = min(best, math.hypot(ax + u * dx, ay + u * dy))
    return float(best)


def region_problem(fix: Fix, limits: Limits) -> str | None:
    """Why the fix is outside the deployment region (one line), or None."""
    if not (math.isfinite(fix.lat) and math.isfinite(fix.lon) and abs(fix.lat) <= 90 and abs(fix.lon) <= 180):
        return f"fix at ({fix.lat!r}, {fix.lon!r}) is not a position: {NEVER}"
    most = limits.max_distance_from_deployment_m
    setting = f"max_distance_from_deployment_km {most / 1000:g}"
    if limits.operating_area is not None:
        off = distance_outside_m(fix.lat, fix.lon, limits.operating_area)
        if off <= most:
            return None
        return (f"fix at {fix.where()} ({fix.when()}) is {_km(off)} outside safety.operating_area, more than "
                f"{setting}: {NEVER}")
    if not limits.targets:
        return None
    off = min(float(distance_m(fix.lat, fix.lon, lat, lon)) for lat, lon in limits.targets)
    if off <= most:
        return None
    return (f"fix at {fix.where()} ({fix.when()}) is {_km(off)} from the nearest mission target, more than "
            f"{setting} (no operating_area): {NEVER}")


def reach_problem(fix: Fix, source: Fix, limits: Limits, what: str = "the last trusted fix") -> str | None:
    """Why the glider cannot have gone from `source` to `fix` in the time between them (one line), or None."""
    gap = float(distance_m(fix.lat, fix.lon, source.lat, source.lon))
    dt_s = (fix.time - source.time).total_seconds()
    most = limits.reach_m(dt_s)
    if gap <= most:
        return None
    when = f"{_span(abs(dt_s))} {'earlier' if dt_s >= 0 else 'later'}"
    return (f"fix at {fix.where()} ({fix.when()}) is {_km(gap)} from {what} ({source.where()}, {when}): farther "
            f"than the glider can go in that time (at most {_km(most)} at speed_mps {limits.speed_mps:g} + a current "
            f"of {limits.current_mps:.2g} m/s): {NEVER}")


def judge_fix(fix: Fix, *, trusted: Fix | None, previous: Fix | None, limits: Limits) -> FixVerdict:
    """The verdict on a fix of this glider (its vehicle already checked).

    `trusted`: the newest fix planning may use (None: none yet); `previous`: the fix just
    before this one when that one was doubted (None otherwise), the other half of a re-anchoring.
    """
    why = region_problem(fix, limits)
    if why is not None:
        return FixVerdict(why, REGION)
    if trusted is None:
        return FixVerdict()
    why = reach_problem(fix, trusted, limits)
    if why is None:
        return FixVerdict()
    if previous is not None and region_problem(previous, limits) is None \
            and reach_problem(fix, previous, limits) is None:
        gap = float(distance_m(fix.lat, fix.lon, previous.lat, previous.lon))
        away = float(distance_m(fix.lat, fix.lon, trusted.lat, trusted.lon))
        return FixVerdict(note=(
            f"fix at {fix.where()} ({fix.when()}) is {_km(away)} from the last trusted fix ({trusted.when()}), "
            f"farther than the glider can go, but {_km(gap)} from the "
            f"doubted fix before it ({previous.when()}): two fixes in a row put the glider here, so it is trusted "
            "from now on"))
    return FixVerdict(why, REACH)


# ---------------------------------------------------------------------------- the forecast


@dataclass(frozen=True)
class ForecastAtGlider:
    """What a forecast says at the glider's fix, at the fix time (engine.flow.forecast.Forecast and a FlowSample)."""

    source: str
    issued: datetime
    valid_from: datetime
    valid_until: datetime
    u_mps: float
    v_mps: float
    status: str                  # engine.flow.base.status_name: ok, outside, no_data, out_of_time
    cycles: int = 1              # how many forecast files (cycles) were joined


def forecast_problem(f: ForecastAtGlider, fix: Fix, *, now: datetime, max_current_mps: float) -> str | None:
    """Why the forecast must not be planned on from this fix (one line), or None when it may."""
    head = f"forecast {f.source}"
    ahead_s = (f.issued - now).total_seconds()
    if ahead_s > CLOCK_AHEAD_TOLERANCE_S:
        return (f"{head} says it was issued {f.issued:%Y-%m-%d %H:%M}Z, {_span(ahead_s)} in the future (a wrong "
                "date in the file?): not planning on it")
    at = f"at the glider ({fix.where()}, {fix.when()})"
    if f.status == "out_of_time" or not f.valid_from <= fix.time <= f.valid_until:
        return (f"{head} has no usable value {at}: it is valid {f.valid_from:%Y-%m-%d %H:%M}Z to "
                f"{f.valid_until:%Y-%m-%d %H:%M}Z, not at the fix time: not planning on it")
    if f.status == "outside":
        return f"{head} has no usable value {at}: the glider is outside the forecast's domain: not planning on it"
    if f.status != "ok" or not (math.isfinite(f.u_mps) and math.isfinite(f.v_mps)):
        older = " (where cycles overlap the newest is used, never an older one)" if f.cycles > 1 else ""
        return (f"{head} has no usable value {at}: no data there (NaN, a fill or dry value), which is not a zero "
                f"current{older}: not planning on it")
    speed = math.hypot(f.u_mps, f.v_mps)
    if speed > max_current_mps:
        return (f"{head} gives {speed:.3g} m/s {at}, faster than max_current_mps {max_current_mps:g} (no ocean "
                "current is; a wrong unit or an unmarked fill value?): not planning on it")
    return None

