"""What a client needs to draw a glider's panes, read from the journal (read-only) in one go.

The status `genios engine status --json` prints (engine.run.status), plus per glider: the
newest surfacing's dialog values, the recent surfacings with the plan made from each,
the newest plan (goto file, waypoints, predicted track), the last uploaded goto file
(for a diff), the depth-averaged current estimates and the flow comparison (engine.flow.compare:
the glider's estimate beside the forecast and GliADCIRC per surfacing, and the next 12 h), the
mission and the operating area.
A snapshot is rebuilt when an event arrives or the heartbeat files change; `time` is the
engine's clock (a simulation's clock runs `clock_rate` times faster than the wall).
"""
from __future__ import annotations

import logging
from datetime import datetime

from engine.config import GeniosConfig
from engine.geo import distance_m
from engine.journal.store import Journal, JournalError
from engine.run.status import engine_status
from engine.utc import utc_iso

RECENT_SURFACINGS = 50      # rows a Surfacing log can show; older ones are in `genios log`/the journal
RECENT_FLOW_ESTIMATES = 50
log = logging.getLogger(__name__)
# The newest flow comparison of each glider and what it was computed from: rebuilt only when a
# surfacing, an estimate, a plan or the forecast changes, not at every look for news (every 2 s).
_COMPARISONS: dict[tuple, tuple[tuple, dict]] = {}


def build_snapshot(config: GeniosConfig, *, now: datetime, clock_rate: float = 1.0, engine_pid: int | None = None,
                   last_event_id: int = 0) -> dict:
    status = engine_status(config, now)
    try:
        journal = Journal(config.journal_path, create=False, readonly=True)
    except JournalError:
        journal = None
    try:
        gliders = [_glider(config, g, s, journal) for g, s in zip(config.gliders, status["gliders"])]
    finally:
        if journal is not None:
            journal.close()
    return {"time": status["time"], "clock_rate": clock_rate, "engine_pid": engine_pid, "running": status["running"],
            "journal": status["journal"], "journal_error": status["journal_error"], "last_event_id": last_event_id,
            "gliders": gliders}


def _glider(config: GeniosConfig, g, status: dict, journal: Journal | None) -> dict:
    mission = g.mission
    out = dict(status)
    out.update({
        "mission": {"kind": mission.kind, "targets": [list(t) for t in mission.targets], "radius_m": mission.radius_m},
        "operating_area": [list(p) for p in g.safety.operating_area] if g.safety.operating_area else None,
        "exclusion_areas": [[list(p) for p in area] for area in g.safety.exclusion_areas],
        "surfacing_interval_s": g.glider.surfacing_interval_s, "surface_time_s": g.glider.surface_time_s,
        "max_fix_age_s": g.safety.max_fix_age_h * 3600.0,
        "target_index": 0, "surfacing": None, "surfacings": [], "plan": None, "previous_goto": None,
        "flow_estimates": [], "flow_comparison": None,
    })
    if journal is None:
        return out
    target_index = int(journal.get_state(g.name, "target_index", 0))
    out["target_index"] = target_index
    target = mission.targets[target_index % len(mission.targets)]
    plans_by_surfacing = {}
    for s in reversed(journal.surfacings(g.name, limit=RECENT_SURFACINGS)):
        plan = journal.plan_for_surfacing(s.id)
        plans_by_surfacing[s.id] = plan
        current = _current(s)
        miss = (None if s.predicted_lat is None else
                round(float(distance_m(s.lat, s.lon, s.predicted_lat, s.predicted_lon)), 1))
        out["surfacings"].append({
            "id": s.id, "fix_time": utc_iso(s.fix_time), "lat": s.lat, "lon": s.lon, "current": current,
            "to_target_m": round(float(distance_m(s.lat, s.lon, *target)), 1), "predicted_miss_m": miss,
            "rejected": s.rejected, "log_file": s.log_file,
            "plan": None if plan is None else {"id": plan.id, "state": plan.state, "reason": plan.reason},
        })
    latest = journal.last_surfacing(g.name)
    if latest is not None:
        out["surfacing"] = _dialog_values(latest)
    plan = journal.last_plan(g.name)
    if plan is not None:
        out["plan"] = {
            "id": plan.id, "state": plan.state, "reason": plan.reason, "planner": plan.planner,
            "created_at": utc_iso(plan.created_at), "goto_text": plan.goto_text, "sha256": plan.sha256,
            "waypoints": plan.details.get("waypoints", []), "warnings": plan.details.get("warnings", []),
            "predicted": None if plan.predicted_lat is None else
            [plan.predicted_lat, plan.predicted_lon, utc_iso(plan.predicted_time) if plan.predicted_time else None],
            "track": _predicted_track(plan.details.get("legs", [])),
            "route": [[q["lat"], q["lon"]] for q in (plan.details.get("route") or {}).get("path", [])],
            "arrival": (plan.details.get("route") or {}).get("arrival"),
        }
        choice = ((plan.details.get("route") or {}).get("choice") or {}).get("reason")
        if choice:   # planner astar: the route or the baseline predicted to arrive sooner, and why
            out["plan"]["choice"] = choice
    # The goto file last put in to-glider (whatever became of it since), for the approval's diff.
    uploaded = [d["plan_id"] for d in journal.decisions(g.name, "plan verified")
                if plan is None or d["plan_id"] != plan.id]
    if uploaded:
        last = journal.plan(uploaded[-1])
        out["previous_goto"] = {"plan_id": last.id, "state": last.state, "goto_text": last.goto_text}
    estimates = journal.flow_estimates(g.name, "glider")[-RECENT_FLOW_ESTIMATES:]
    out["flow_estimates"] = [{"time": e["time"], "lat": e["lat"], "lon": e["lon"], "u_mps": e["u_mps"],
                              "v_mps": e["v_mps"], "source": e["source"]} for e in reversed(estimates)]
    out["flow_comparison"] = _flow_comparison(config, g, journal, (
        out["surfacings"][0]["id"] if out["surfacings"] else None, len(estimates),
        estimates[-1]["id"] if estimates else None, plan.id if plan is not None else None))
    return out


def _flow_comparison(config: GeniosConfig, g, journal: Journal, news: tuple) -> dict | None:
    """The Flow comparison pane's rows (the newest RECENT_SURFACINGS of them), or None with the reason logged."""
    from engine.flow.forecast import forecast_of
    from engine.report.data import mission_from
    from engine.report.flow_compare import flow_comparison, forecast_model

    key = (str(config.path), g.name)
    try:
        model = forecast_model(g)[0]      # a new forecast cycle in a watched folder is news too
        news = (id(g), id(model), getattr(forecast_of(model), "issued_s", None), news)
        cached = _COMPARISONS.get(key)
        if cached is not None and cached[0] == news:
            return cached[1]
        found = flow_comparison(mission_from(journal, g)).to_json(last=RECENT_SURFACINGS)
    except Exception as exc:  # noqa: BLE001 - a forecast that cannot be read must not take the other panes with it
        log.warning("%s: no flow comparison for the TUI: %s: %s", g.name, type(exc).__name__, exc)
        found = None
    _COMPARISONS[key] = (news, found)
    return found


def _current(s) -> list[float] | None:
    current = s.depth_averaged_current
    return None if current is None else list(current)


# The dialog's sensor lines a pilot reads at every surfacing (name in the snapshot: sensor name).
DIALOG_SENSORS = {
    "battery_v": "m_battery",
    "charge_pct": "m_lithium_battery_relative_charge",
    "vacuum_inhg": "m_vacuum",
    "leak_v": "m_leakdetect_voltage",
    "coulomb_amphr_total": "m_coulomb_amphr_total",
}


def _dialog_values(s) -> dict:
    values = {key: s.sensor_value(name) for key, name in DIALOG_SENSORS.items()}
    devices = s.data.get("devices") or {}
    aborts = s.data.get("abort_history") or {}
    return {
        "fix_time": utc_iso(s.fix_time), "lat": s.lat, "lon": s.lon, "current": _current(s),
        "connection_start": s.data.get("connection_start"), "because": s.data.get("because"),
        "mission_name": s.data.get("mission_name"), "waypoint": s.data.get("waypoint"),
        "device_errors": devices.get("errors"), "device_warnings": devices.get("warnings"),
        "aborts_since_reset": aborts.get("total"), "last_abort_cause": aborts.get("cause"), **values,
    }


def _predicted_track(legs: list[dict]) -> list[list[float]]:
    """The plan's predicted path: where each leg starts, and where the last one ends."""
    points = [list(leg["start"]) for leg in legs if leg.get("start")]
    if legs and legs[-1].get("end"):
        points.append(list(legs[-1]["end"]))
    return points
