"""What a pilot asks first: is it running, what mode, where is the glider, what did we send."""
from __future__ import annotations

from datetime import datetime, timezone

from engine.config import GeniosConfig
from engine.lock import GliderLock
from engine.store import Journal
from engine.utc import parse_utc, utc_iso


def engine_status(config: GeniosConfig, now: datetime | None = None) -> dict:
    now = now or datetime.now(timezone.utc)
    journal = Journal(config.journal_path) if config.journal_path.exists() else None
    gliders = []
    try:
        for g in config.gliders:
            gliders.append(_glider_status(config, g, journal, now))
    finally:
        if journal is not None:
            journal.close()
    return {"config": str(config.path), "journal": str(config.journal_path), "time": utc_iso(now),
            "gliders": gliders}


def _glider_status(config: GeniosConfig, g, journal: Journal | None, now: datetime) -> dict:
    lock = GliderLock(config.state_dir, g.name)
    running = lock.is_held_elsewhere()
    out: dict = {"name": g.name, "mode": g.mode, "mode_source": "config", "engine_running": running,
                 "engine_pid": lock.holder_pid() if running else None, "last_cycle": None, "last_cycle_error": None,
                 "last_surfacing": None, "last_plan": None, "last_upload": None, "outage": None, "health": None}
    if journal is None:
        out["health"] = "no journal yet: the engine has never run with this state folder"
        return out
    mode = journal.mode(g.name)
    if mode:
        out["mode"], out["mode_source"] = mode, "journal"
    heartbeat = journal.get_state(g.name, "heartbeat") or {}
    beat = heartbeat.get("time")
    out["last_cycle"] = beat
    out["last_cycle_error"] = heartbeat.get("error")
    s = journal.last_surfacing(g.name)
    if s is not None:
        out["last_surfacing"] = {"fix_time": utc_iso(s.fix_time), "lat": s.lat, "lon": s.lon,
                                 "log_file": s.log_file}
    p = journal.last_plan(g.name)
    if p is not None:
        out["last_plan"] = {"id": p.id, "state": p.state, "reason": p.reason, "controller": p.controller,
                            "created_at": utc_iso(p.created_at), "sha256": p.sha256,
                            "waypoints": p.details.get("waypoints", [])}
    uploads = [d for d in journal.decisions(g.name, "plan verified")]
    if uploads:
        u = uploads[-1]
        out["last_upload"] = {"plan_id": u["plan_id"], "time": u["time"], "reason": u["reason"]}
    outage = journal.open_outage(g.name)
    if outage is not None:
        out["outage"] = {"kind": outage["kind"], "since": outage["started_at"], "cycles": outage["cycles"],
                         "error": outage["last_error"]}
    out["health"] = _health(running, beat, out["outage"], config.poll_interval_s, now)
    return out


def _health(running: bool, beat: str | None, outage: dict | None, poll_s: float, now: datetime) -> str:
    trouble = ""
    if outage is not None:
        trouble = (f"degraded: {outage['kind']} failing since {outage['since']} "
                   f"({outage['cycles']} cycles): {outage['error']}")
    if not running:
        return ("stopped: no engine holds this glider" + (f" (last cycle {beat})" if beat else "")
                + (f"; when it stopped it was {trouble}" if trouble else ""))
    if beat is None:
        return "starting"
    age = (now - parse_utc(beat)).total_seconds()
    if age > max(3 * poll_s, 60):
        return f"stalled: last cycle {age:.0f} s ago"
    return trouble or "ok"


def format_status(status: dict) -> str:
    lines = [f"journal {status['journal']}"]
    for g in status["gliders"]:
        lines.append(f"{g['name']}: mode {g['mode']} ({g['mode_source']}), health {g['health']}")
        s = g["last_surfacing"]
        lines.append(f"  last surfacing: {s['fix_time']} at {s['lat']:.5f} {s['lon']:.5f}" if s
                     else "  last surfacing: none yet")
        p = g["last_plan"]
        lines.append(f"  last plan: #{p['id']} {p['state']} ({p['reason']})" if p else "  last plan: none yet")
        u = g["last_upload"]
        lines.append(f"  last upload: plan #{u['plan_id']} at {u['time']}" if u else "  last upload: none yet")
    return "\n".join(lines)
