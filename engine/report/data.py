"""What a report draws, read from the journal (read-only) and the glider's configuration.

Everything here is a plain record the figure, KML and CSV writers share, so they
all say the same thing: the fixes, the plans (each with its predicted surfacings and
the waypoints it sent), the glider's depth-averaged current estimates, the targets
and areas, and "now" (the journal's newest entry for this glider: the engine's own
time, so a simulated mission reads as it was flown, not as of the wall clock).
"""
from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime
from pathlib import Path

from engine.config import GliderConfig
from engine.geo import LocalFrame, distance_m
from engine.journal.store import DamagedRow, Journal, PlanRow, SurfacingRow
from engine.utc import parse_utc

# Plans whose goto file reached to-glider and stayed there: the glider has taken
# (delivered) or will take (verified) their waypoints. The others were never sent.
SENT_STATES = ("verified", "delivered")


class ReportError(Exception):
    """Nothing to draw (or nowhere to draw it): one line naming the journal or folder."""


@dataclass(frozen=True)
class PredictedPoint:
    """A point of a plan's predicted track: where the glider dives or surfaces, and when."""

    time_s: float
    lat: float
    lon: float
    surfacing: bool      # True: a predicted surfacing (a leg's end); False: a predicted dive position


@dataclass(frozen=True)
class PlanRecord:
    plan: PlanRow
    made_from: SurfacingRow
    track: tuple[PredictedPoint, ...]        # the fix, then each leg's dive position and surfacing
    waypoints: tuple[tuple[float, float], ...]

    @property
    def sent(self) -> bool:
        return self.plan.state in SENT_STATES


@dataclass(frozen=True)
class Offset:
    """A surfacing against the position the plan flown before it predicted."""

    surfacing: SurfacingRow
    plan_id: int | None
    predicted: tuple[float, float]
    offset_m: float
    east_m: float        # actual minus predicted
    north_m: float


@dataclass(frozen=True)
class FlowEstimate:
    """A journaled depth-averaged current at a surfacing: source "glider" is the glider's own
    estimate (its last dive's mean, m_water_vx/vy); other sources are what the engine journals
    beside it (a forecast averaged over the same dive, GliADCIRC)."""

    source: str
    surfacing_id: int
    time: datetime
    lat: float
    lon: float
    u_mps: float
    v_mps: float


@dataclass(frozen=True)
class MissionRecord:
    journal_path: Path
    glider: GliderConfig
    surfacings: tuple[SurfacingRow, ...]     # every fix, oldest first, rejected ones included
    plans: tuple[PlanRecord, ...]            # oldest first
    estimates: tuple[FlowEstimate, ...]      # every source, oldest first
    now: datetime | None                     # None only when there is no surfacing yet (mission_from)

    @property
    def fixes(self) -> tuple[SurfacingRow, ...]:
        """The fixes planning may use: the glider's track."""
        return tuple(s for s in self.surfacings if s.rejected is None)

    def estimates_of(self, source: str) -> tuple[FlowEstimate, ...]:
        return tuple(e for e in self.estimates if e.source == source)

    @property
    def offsets(self) -> tuple[Offset, ...]:
        out = []
        for s in self.surfacings:
            if s.predicted_lat is None or s.predicted_lon is None:
                continue
            x, y = LocalFrame(s.predicted_lat, s.predicted_lon).to_xy(s.lat, s.lon)
            out.append(Offset(s, s.predicted_from_plan, (s.predicted_lat, s.predicted_lon),
                              float(distance_m(s.lat, s.lon, s.predicted_lat, s.predicted_lon)), float(x), float(y)))
        return tuple(out)

    @property
    def latest_plan(self) -> PlanRecord | None:
        return self.plans[-1] if self.plans else None

    def plan_made_from(self, surfacing_id: int) -> PlanRecord | None:
        for p in self.plans:
            if p.plan.surfacing_id == surfacing_id:
                return p
        return None


def read_mission(journal_path: Path | str, glider: GliderConfig) -> MissionRecord:
    """Read one glider's mission from the journal, opened read-only (a running engine is never disturbed).

    JournalError (one line) when there is no journal or it is not ours; ReportError
    when it holds no surfacing of this glider.
    """
    journal_path = Path(journal_path)
    journal = Journal(journal_path, readonly=True)
    try:
        mission = mission_from(journal, glider)
    finally:
        journal.close()
    if not mission.surfacings:
        raise ReportError(f"the journal {journal_path} holds no surfacing of {glider.name} yet: nothing to "
                          "draw (has the engine seen the glider call in?)")
    return mission


def mission_from(journal: Journal, glider: GliderConfig) -> MissionRecord:
    """The mission as an open journal holds it; with no surfacing yet, empty (and `now` None)."""
    surfacings = tuple(journal.surfacings(glider.name))
    by_id = {s.id: s for s in surfacings}
    plans = tuple(plan_record(p, by_id[p.surfacing_id], journal.path) for p in journal.plans(glider.name)
                  if p.surfacing_id in by_id)
    estimates = tuple(
        FlowEstimate(r["source"], r["surfacing_id"], parse_utc(r["time"]), r["lat"], r["lon"], r["u_mps"],
                     r["v_mps"])
        for r in journal.flow_estimates(glider.name))
    decisions = journal.decisions(glider.name)
    times = [parse_utc(d["time"]) for d in decisions] + [s.recorded_at for s in surfacings]
    return MissionRecord(Path(journal.path), glider, surfacings, plans, estimates, max(times, default=None))


def plan_record(plan: PlanRow, made_from: SurfacingRow, journal_path: Path | str) -> PlanRecord:
    """The plan's predicted track and waypoints, from its details (DamagedRow when they are not what was written)."""
    track = [PredictedPoint(made_from.fix_time.timestamp(), made_from.lat, made_from.lon, True)]
    try:
        for leg in plan.details.get("legs", []):
            track.append(PredictedPoint(float(leg["start_time_s"]), *_latlon(leg["start"]), False))
            track.append(PredictedPoint(float(leg["end_time_s"]), *_latlon(leg["end"]), True))
        waypoints = tuple(_latlon(w) for w in plan.details.get("waypoints", []))
    except (KeyError, TypeError, ValueError) as exc:
        why = f"{exc} missing" if isinstance(exc, KeyError) else str(exc)
        raise DamagedRow(journal_path, "plans", plan.id, f"details do not hold its legs and waypoints: {why}") from None
    return PlanRecord(plan, made_from, tuple(track), waypoints)


def _latlon(pair) -> tuple[float, float]:
    lat, lon = (float(x) for x in pair)
    if not (abs(lat) <= 90 and abs(lon) <= 180):   # NaN too
        raise ValueError(f"[{lat:g}, {lon:g}] is not a position")
    return lat, lon
