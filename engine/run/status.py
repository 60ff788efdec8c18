"""What a pilot asks first: is it running, what mode, where is the glider, what did we send."""
from __future__ import annotations

from datetime import datetime, timezone

from engine.config import GeniosConfig
from engine.checks.forecast_trust import DISTRUSTED, trust_status
from engine.journal.heartbeat import heartbeat_path, read_heartbeat
from engine.run.lock import GliderLock
from engine.journal.store import ID_MARKER, Journal, JournalError
from engine.utc import parse_utc, utc_iso


def engine_status(config: GeniosConfig, now: datetime | None = None, *, wall: datetime | None = None) -> dict:
    """Every glider's status; read-only, so a pilot account that cannot write the journal can ask.

    `now` is the engine's clock (a simulation's, in a live simulation); `wall` the wall clock,
    by which a heartbeat's age is told (both default to the wall clock now).
    """
    now = now or datetime.now(timezone.utc)
    wall = wall or datetime.now(timezone.utc)
    journal, problem = None, None
    try:
        journal = Journal(config.journal_path, create=False, readonly=True)
    except JournalError as exc:
        if config.journal_path.exists() or (config.journal_path.parent / ID_MARKER).exists():
            problem = str(exc)
    gliders = []
    try:
        for g in config.gliders:
            gliders.append(_glider_status(config, g, journal, now, wall, problem))
    finally:
        if journal is not None:
            journal.close()
    # "running": an engine holds at least one of the configured gliders (its lock is taken).
    return {"config": str(config.path), "journal": str(config.journal_path), "journal_error": problem,
            "time": utc_iso(now), "running": any(g["engine_running"] for g in gliders), "gliders": gliders}


def _glider_status(config: GeniosConfig, g, journal: Journal | None, now: datetime, wall: datetime,
                   problem: str | None) -> dict:
    lock = GliderLock(config.state_dir, g.name)
    running = lock.is_held_elsewhere()
    out: dict = {"name": g.name, "mode": g.mode, "mode_source": "config", "engine_running": running,
                 "engine_pid": lock.holder_pid() if running else None, "last_cycle": None, "last_cycle_error": None,
                 "last_surfacing": None, "last_rejected_fix": None, "last_plan": None, "last_upload": None,
                 "outage": None, "health": None, "forecast": None, "predictions": None,
                 "gliadcirc": None, "flying": None, "vehicle": None}
    # "Now" comes from the engine's heartbeat file, written after every cycle even when the
    # journal cannot be (engine.journal.heartbeat); the journal holds the history.
    live = read_heartbeat(heartbeat_path(config.state_dir, g.name)) or {}
    out["last_cycle"] = live.get("time")
    clock = _engine_clock(live, now)
    # A simulation's engine runs on the simulated clock: how long ago it cycled is told by the wall.
    beat, beat_now = (live.get("wall_time"), wall) if live.get("wall_time") else (None, now)
    out["last_cycle_error"] = live.get("error")
    outage = live.get("outage")
    if journal is None:
        out["forecast"] = forecast_status(g, clock)
        if outage is None and problem:
            outage = {"kind": "journal", "started_at": None, "cycles": 0, "last_error": problem}
        out["outage"] = _outage(outage)
        out["health"] = (_health(running, beat or out["last_cycle"], out["outage"], config.poll_interval_s, beat_now)
                         if problem or live else "no journal yet: the engine has never run with this state folder")
        return out
    mode = journal.mode(g.name)
    if mode:
        out["mode"], out["mode_source"] = mode, "journal"
    s = journal.last_surfacing(g.name)
    if s is not None:
        out["last_surfacing"] = {"fix_time": utc_iso(s.fix_time), "lat": s.lat, "lon": s.lon,
                                 "log_file": s.log_file}
    out["forecast"] = forecast_status(g, clock, s)
    rejected = journal.surfacings(g.name, limit=1, rejected=True)
    # A rejected fix matters while it claims to be newer than the one planned from (a clock
    # ahead), or came in after it (a fix too old, recorded since).
    if rejected and (s is None or rejected[0].fix_time > s.fix_time or rejected[0].recorded_at >= s.recorded_at):
        r = rejected[0]
        out["last_rejected_fix"] = {"fix_time": utc_iso(r.fix_time), "lat": r.lat, "lon": r.lon,
                                    "log_file": r.log_file, "why": r.rejected}
    p = journal.last_plan(g.name)
    if p is not None:
        out["last_plan"] = {"id": p.id, "state": p.state, "reason": p.reason, "planner": p.planner,
                            "created_at": utc_iso(p.created_at), "sha256": p.sha256,
                            "waypoints": p.details.get("waypoints", [])}
        route = p.details.get("route")
        if route:
            out["last_plan"]["route"] = {k: route.get(k) for k in ("feasible", "reason", "arrival_time_h", "arrival",
                                                                   "route_arrival_time_h", "compute_s")}
            out["last_plan"]["route"]["points"] = [[q["lat"], q["lon"]] for q in route.get("path", [])]
            out["last_plan"]["route"]["choice"] = (route.get("choice") or {}).get("reason")
    out["predictions"] = trust_status(journal, g.name, g.trust)
    # what the glider flies and who sent it (engine.run.flying), the vehicle as learned (engine.glider.vehicle)
    flying = (journal.get_state(g.name, "flying", None) or {}).get("now")
    out["flying"] = None if not flying else {k: flying.get(k) for k in ("source", "file", "sent_by", "line",
                                                                         "plan_id", "waypoints", "index")}
    out["vehicle"] = journal.get_state(g.name, "vehicle", None)
    if p is not None and p.details.get("gliadcirc"):
        out["gliadcirc"] = {"plan_id": p.id, **p.details["gliadcirc"]}
    uploads = [d for d in journal.decisions(g.name, "plan verified")]
    if uploads:
        u = uploads[-1]
        out["last_upload"] = {"plan_id": u["plan_id"], "time": u["time"], "reason": u["reason"]}
    if not live:
        outage = journal.open_outage(g.name)
    out["outage"] = _outage(outage)
    out["health"] = _health(running, beat or out["last_cycle"], out["outage"], config.poll_interval_s, beat_now)
    return out


def _engine_clock(live: dict, now: datetime) -> datetime:
    """The time the gate judges a forecast's age at: a simulated engine's last cycle (its clock is not the
    wall's: a 2023 demo forecast is not "4 years old" to it), the wall otherwise."""
    try:
        engine_time, wall_time = parse_utc(live["time"]), parse_utc(live["wall_time"])
    except (KeyError, TypeError, ValueError):
        return now
    return engine_time if abs((engine_time - wall_time).total_seconds()) > 60.0 else now


def forecast_status(g, now: datetime, at=None) -> dict | None:
    """The forecast the engine would plan on now, and the gate's word on it (None: an analytic flow); with
    `at`, the glider's last trusted fix, also the plausibility of its value there (what the cycle asks)."""
    from engine.checks import gate
    from engine.run.cycle import forecast_doubt
    from engine.flow.forecast import current_field, forecast_facts, forecast_of

    flow = current_field(g.flow)
    facts = forecast_facts(flow)
    if facts is None:
        return None
    info = forecast_of(flow)
    out = info.describe() if info is not None else {"source": facts["source"]}
    if info is not None:
        out["age_h"] = round(info.age_s(now.timestamp()) / 3600.0, 1)
    out["problem"] = gate.forecast_problem(**facts, now=now, max_forecast_age_s=g.safety.max_forecast_age_h * 3600.0)
    if out["problem"] is None and at is not None and g.mission.planner != "naive":
        out["problem"] = forecast_doubt(flow, at, now, g.safety)
    return out


def _outage(row: dict | None) -> dict | None:
    if row is None:
        return None
    return {"kind": row["kind"], "since": row.get("started_at"), "cycles": row.get("cycles"),
            "error": row.get("last_error")}


def _health(running: bool, beat: str | None, outage: dict | None, poll_s: float, now: datetime) -> str:
    trouble = ""
    if outage is not None:
        since = f" since {outage['since']} ({outage['cycles']} cycles)" if outage.get("since") else ""
        trouble = f"degraded: {outage['kind']} failing{since}: {outage['error']}"
    if not running:
        return ("stopped: no engine holds this glider" + (f" (last cycle {beat})" if beat else "")
                + (f"; when it stopped it was {trouble}" if trouble else ""))
    if beat is None:
        return "starting"
    age = (now - parse_utc(beat)).total_seconds()
    if age > stale_after_s(poll_s):
        return (f"stale: last heartbeat {age:.0f} s ago (cycles every {poll_s:g} s): the engine's cycles have "
                "stopped or cannot write its state folder" + (f"; when last heard it was {trouble}" if trouble else ""))
    if age < -stale_after_s(poll_s):     # a heartbeat from the future says nothing about now
        return f"stale: last heartbeat {-age:.0f} s in the future (a clock set back?)"
    return trouble or "ok"


def stale_after_s(poll_s: float) -> float:
    """A heartbeat older than this is not news of a running engine: three polls (a slow cycle's time with them)."""
    return max(3 * poll_s, 30.0)


def format_status(status: dict) -> str:
    lines = [f"journal {status['journal']}"]
    for g in status["gliders"]:
        lines.append(f"{g['name']}: mode {g['mode']} ({g['mode_source']}), health {g['health']}")
        s = g["last_surfacing"]
        lines.append(f"  last surfacing: {s['fix_time']} at {s['lat']:.5f} {s['lon']:.5f}" if s
                     else "  last surfacing: none yet")
        r = g["last_rejected_fix"]
        if r:
            lines.append(f"  rejected fix: {r['fix_time']} at {r['lat']:.5f} {r['lon']:.5f} ({r['log_file']}): {r['why']}")
        p = g["last_plan"]
        lines.append(f"  last plan: #{p['id']} {p['state']}, planner {p['planner']} ({p['reason']})" if p
                     else "  last plan: none yet")
        route = (p or {}).get("route")
        if route:
            lines.append(f"  route: arrives {route['arrival']} ({route['arrival_time_h']:g} h after the fix), "
                         f"{len(route['points'])} points" if route["feasible"] and route["arrival"] else
                         f"  route: {'no arrival predicted' if route['feasible'] else 'infeasible'}: {route['reason']}")
            if route.get("choice"):
                lines.append(f"  planner: {route['choice']}")
        f = g.get("forecast")
        if f:
            when = f" issued {f['issued']} ({f['age_h']:g} h ago), valid {f['valid_from']} to {f['valid_until']}" \
                if "issued" in f else ""
            lines.append(f"  forecast: {f['source']}{when}" + (f": {f['problem']}" if f["problem"] else ""))
        if g.get("flying"):
            lines.append(f"  flying: {g['flying']['line']}")
        if g.get("vehicle"):
            lines.append(f"  vehicle: {g['vehicle']['line']}")
        lines.extend(_prediction_lines(g))
        u = g["last_upload"]
        lines.append(f"  last upload: plan #{u['plan_id']} at {u['time']}" if u else "  last upload: none yet")
    return "\n".join(lines)


def _prediction_lines(g: dict) -> list[str]:
    """Predicted vs actual, the forecast's trust and GliADCIRC's correction: what the pilot reads of the forecast."""
    lines = []
    p = g.get("predictions")
    if p and p["misses_m"]:
        misses = ", ".join(f"{m:.0f}" for m in p["misses_m"])
        lines.append(f"  prediction misses (latest last): {misses} m; forecast {p['trust']}"
                     + (f" since {p['since']}" if p["trust"] == DISTRUSTED else ""))
        if p["trust"] == DISTRUSTED and p["reason"]:
            reason = p["reason"]   # the engine's one line (forecast_trust.STEERING_AS_NAIVE ...); older journals' without it
            lines.append(f"  {reason}" if reason.startswith("forecast distrusted") else f"  forecast distrusted: {reason}")
        elif p["message"]:
            lines.append(f"  {p['message']}")
    c = g.get("gliadcirc")
    if c and "correction_mps" in c:
        du, dv = c["correction_mps"]
        lines.append(f"  GliADCIRC correction: {du:+.3f} east, {dv:+.3f} north m/s (plan #{c['plan_id']}, "
                     f"from {c['dives_used']} dives)")
    return lines
