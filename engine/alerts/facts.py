"""What the journal and the heartbeat files say about a glider, read for the alert conditions.

The I/O half of the alerts (engine.alerts.conditions is the pure half): the newest two
surfacings with their Because: line, ABORT HISTORY, devices: counts and sensors; the
glider's track of fixes (read incrementally: the journal only ever adds surfacings); the
outage in progress and the last finished cycle from the heartbeat file (engine.journal.heartbeat),
which is written even when the journal cannot be; the newest plans' states.
"""
from __future__ import annotations

import bisect
from datetime import datetime, timedelta, timezone
from pathlib import Path

from engine.alerts.conditions import Expected, ForecastFacts, GliderFacts, Outage, Report
from engine.config import GliderConfig
from engine.checks import gate
from engine.checks.gate import CLOCK_AHEAD_TOLERANCE_S
from engine.journal.heartbeat import heartbeat_path, read_heartbeat
from engine.journal.store import Journal, SurfacingRow
from engine.journal.outage import LABELS
from engine.checks.plausibility import vehicle_problem
from engine.utc import parse_utc


def expected_of(cfg: GliderConfig) -> Expected:
    """What the glider's configuration says it should be doing."""
    m = cfg.mission
    return Expected(dive_cycle_s=cfg.glider.surface_time_s + cfg.glider.surfacing_interval_s,
                    targets=tuple(tuple(t) for t in m.targets), line=m.kind == "line_control", radius_m=m.radius_m,
                    operating_area=cfg.safety.operating_area)


def report_of(row: SurfacingRow) -> Report:
    data = row.data or {}
    history = data.get("abort_history") or {}
    devices = data.get("devices") or {}
    sensors = row.numeric_sensors()
    abort_time = history.get("time")
    return Report(
        surfacing_id=row.id, fix_time=row.fix_time, lat=row.lat, lon=row.lon, because=data.get("because"),
        abort_total=history.get("total"), abort_cause=history.get("cause"), abort_details=history.get("details"),
        abort_time=parse_utc(abort_time) if abort_time else None,
        device_errors=(devices.get("errors") or [None])[0], device_warnings=(devices.get("warnings") or [None])[0],
        sensors=sensors,
    )


class FactReader:
    """One glider's facts, read again at every check; its track is kept and only extended."""

    def __init__(self, cfg: GliderConfig, state_dir: Path, *, started_at: datetime | None = None):
        self.cfg = cfg
        self.glider = cfg.name
        self.heartbeat_file = heartbeat_path(state_dir, cfg.name)
        self.started_at = started_at     # an engine that just started has not finished a cycle yet
        self.cycled = started_at is None  # a cycle has finished since: the journal has caught up
        self._track: tuple[tuple[int, float, float, float], ...] = ()   # by fix time, rebuilt when it grows
        self._times: list[float] = []
        self._last_id = 0

    def read(self, journal: Journal, now: datetime, refused_window: int, *, engine_running: bool = True,
             engine_pid: int | None = None) -> GliderFacts:
        ahead = (now + timedelta(seconds=CLOCK_AHEAD_TOLERANCE_S)).timestamp()
        # A fix in the future is a clock error: never the glider's latest surfacing; another vehicle's
        # dialog (in this glider's folder) says nothing of this glider's battery or aborts.
        recent = [r for r in journal.surfacings(self.glider, limit=6) if r.fix_time.timestamp() <= ahead
                  and vehicle_problem((r.data or {}).get("vehicle"), self.glider) is None][-3:]
        new = journal.fixes(self.glider, self._last_id)
        if new:
            self._track = tuple(sorted(self._track + tuple(new), key=lambda f: (f[1], f[0])))
            self._times = [f[1] for f in self._track]
            self._last_id = max(f[0] for f in new)
        track = self._track[:bisect.bisect_right(self._times, ahead)]
        live = read_heartbeat(self.heartbeat_file) or {}
        outage = live.get("outage") if live else journal.open_outage(self.glider)
        last_cycle = parse_utc(live["time"]) if isinstance(live.get("time"), str) else None
        if self.started_at is not None and (last_cycle is None or last_cycle < self.started_at):
            last_cycle = self.started_at
        elif last_cycle is not None:
            self.cycled = True
        plans = journal.plan_states(self.glider, refused_window)
        streak = 0
        for _, state, _ in plans:
            if state != "refused":
                break
            streak += 1
        return GliderFacts(
            glider=self.glider,
            latest=report_of(recent[-1]) if recent else None,
            previous=report_of(recent[-2]) if len(recent) > 1 else None,
            track=track,
            outage=_outage(outage),
            last_cycle=last_cycle,
            engine_running=engine_running,
            engine_pid=engine_pid,
            refused_streak=streak,
            last_refusal=plans[0][2] if streak else None,
            doubts=journal.get_state(self.glider, "doubts", None) or {},
            forecast=_forecast(live.get("forecast") if live else None, now, self.cfg.safety.max_forecast_age_h),
        )


def _forecast(beat, now: datetime, max_age_h: float) -> ForecastFacts | None:
    """The heartbeat's forecast judged by the gate at `now` (the forecast ages between cycles too)."""
    if not isinstance(beat, dict) or not isinstance(beat.get("source"), str):
        return None
    try:
        issued = parse_utc(beat["issued"]) if beat.get("issued") else None
        until = parse_utc(beat["valid_until"]) if beat.get("valid_until") else None
    except (TypeError, ValueError):
        return None
    problem = gate.forecast_problem(source=beat["source"], issued=issued, valid_until=until, now=now,
                                    max_forecast_age_s=max_age_h * 3600.0)
    fetch = beat.get("fetch")
    return ForecastFacts(beat["source"], issued, problem, fetch if isinstance(fetch, dict) else None)


def _outage(row: dict | None) -> Outage | None:
    if not isinstance(row, dict) or not row.get("started_at"):
        return None
    try:
        started = parse_utc(row["started_at"])
    except (TypeError, ValueError):
        return None
    if started.tzinfo is None:
        started = started.replace(tzinfo=timezone.utc)
    kind = row.get("kind") or "?"
    return Outage(what=LABELS.get(kind, kind), started_at=started, cycles=int(row.get("cycles") or 0),
                  error=str(row.get("last_error") or row.get("first_error") or ""))
