"""The text of the Glider status, Surfacing log and Flow comparison panes, from a snapshot's glider.

Each function takes the glider's part of the engine's snapshot (engine.control.snapshot)
and the engine's "now", and returns rows of segments `(text, tag)`; a tag says why a
segment stands out ("alarm": out of its safe range, "warn": worth a look, "dim": less
important, None: plain). Widgets map the tags to colours; tests read the text.
"""
from __future__ import annotations

from datetime import datetime

from genios_tui.render import limits
from genios_tui.render import text as t

Segment = tuple[str, "str | None"]
MISSION_NAMES = {"virtual_mooring": "virtual mooring", "line_control": "line control"}


def plain(rows: list[list[Segment]]) -> list[str]:
    return ["".join(s for s, _ in row) for row in rows]


def _label(name: str) -> Segment:
    return (f"{name:<9}", "dim")


def status_rows(g: dict, now: datetime) -> list[list[Segment]]:
    mission = g.get("mission") or {}
    targets = mission.get("targets") or []
    which = f" to target {g.get('target_index', 0) % len(targets) + 1}" if len(targets) > 1 else ""
    rows: list[list[Segment]] = [[(g["name"], None), (f"  {MISSION_NAMES.get(mission.get('kind'), '-')}{which}",
                                                      "dim")]]
    s = g.get("surfacing")
    if s is None:
        rows.append([_label("fix"), ("no surfacing yet", "warn")])
    else:
        fix_age = t.seconds_between(s["fix_time"], now)
        rows.append([_label("fix"), (t.position(s["lat"], s["lon"]), None)])
        old = fix_age is not None and fix_age > g.get("max_fix_age_s", float("inf"))
        rows.append([_label(""), (f"{t.age(fix_age)} ago", "alarm" if old else None),
                     (f" ({t.utc_time(s['fix_time'])})", "dim")])
        rows.append([_label("next")] + _next_surfacing(g, s, now))
        uv = s.get("current")
        fast = uv is not None and t.speed_mps(*uv) > limits.FAST_CURRENT_MPS
        rows.append([_label("current"), (t.current(uv), "warn" if fast else None)])
        wp = s.get("waypoint")
        rows.append([_label("waypoint"), ((f"{t.distance(wp['range_m'])} at {wp['bearing_deg']:03.0f}T")
                                          if wp and wp.get("range_m") is not None else "-", None)])
        rows.append([_label("battery")] + _battery(s))
        rows.append([_label("leak")] + _leak_and_aborts(s))
    rows.append([_label("engine")] + _health(g))
    p = g.get("plan")
    if p is None:
        rows.append([_label("plan"), ("none yet", "dim")])
    else:
        tag = {"refused": "alarm", "proposed": "warn", "withdrawn": "warn"}.get(p["state"])
        by = f" ({p['planner']})" if p.get("planner") else ""   # naive, track or astar: what made it
        rows.append([_label("plan"), (f"#{p['id']} {p['state']}", tag), (by, None), (f" {p['reason']}", "dim")])
        if p.get("choice"):   # planner astar: the route or the baseline predicted to arrive sooner, and why
            rows.append([_label("planner"), (p["choice"], None)])
    # below the plan: a pane too short for them loses these first
    rows.append([_label("flying")] + _flying(g.get("flying")))
    v = g.get("vehicle")
    if v:
        rows.append([_label("vehicle"), (f"{v['speed_mps']:.2f} m/s", None),
                     (f" learned from {v['dives']} dives" if v.get("learned") else " as configured", "dim")])
    return rows


def _flying(f: dict | None) -> list[Segment]:
    """What the glider flies and who sent it: a list GENIoS did not send is worth a look."""
    if not f:
        return [("unknown", "dim")]
    what = {"echo": f"{f.get('file') or 'a list'} (it said so)", "genios": f"GENIoS plan #{f.get('plan_id')}",
            "continued": f"{f.get('file') or 'its list'}, still", "c_wpt": "its waypoint only"}.get(f["source"], "-")
    sent = f.get("sent_by") or ""
    ours = f.get("plan_id") is not None
    who = "GENIoS" if ours else "not GENIoS" if "not by GENIoS" in sent else "its own copy" if "own copy" in sent \
        else ""
    return [(what, None)] + ([("  ", None), (who, None if ours else "warn")] if who else [])


def _next_surfacing(g: dict, s: dict, now: datetime) -> list[Segment]:
    """When the glider should call in next: the plan's prediction, else the configured rhythm."""
    p = g.get("plan")
    expected = None
    if p and p.get("predicted") and p["predicted"][2] and p["state"] in ("verified", "delivered"):
        expected = t.seconds_between(p["predicted"][2], now)
    if expected is None:
        since = t.seconds_between(s["fix_time"], now)
        if since is None:
            return []
        expected = since - g.get("surface_time_s", 0) - g.get("surfacing_interval_s", 0)
    if expected < 0:
        return [(f"surfacing in {t.age(-expected)}", None)]
    if expected > limits.OVERDUE_S:
        return [(f"surfacing overdue by {t.age(expected)}", "alarm")]
    return [("surfacing due now", "warn")]


def _battery(s: dict) -> list[Segment]:
    out: list[Segment] = []
    v, pct, vac = s.get("battery_v"), s.get("charge_pct"), s.get("vacuum_inhg")
    out.append((f"{v:.1f} V" if v is not None else "- V", "alarm" if v is not None and v < limits.LOW_BATTERY_V
                else None))
    if pct is not None:
        out += [(" ", None), (f"{pct:.0f} %", "alarm" if pct < limits.LOW_CHARGE_PCT else None)]
    low, high = limits.VACUUM_INHG
    out += [("  vac ", "dim"), (f"{vac:.1f} inHg" if vac is not None else "-",
                                "alarm" if vac is not None and not low <= vac <= high else None)]
    return out


def _leak_and_aborts(s: dict) -> list[Segment]:
    leak = s.get("leak_v")
    out: list[Segment] = [(f"{leak:.2f} V" if leak is not None else "-",
                           "alarm" if leak is not None and leak < limits.LEAK_MIN_V else None)]
    # The dialog's "Because:" says why the glider surfaced: an abort now is the one to see.
    aborted = "abort" in (s.get("because") or "").lower()
    aborts = s.get("aborts_since_reset")
    out += [("  aborts ", "dim"), ("-" if aborts is None else str(aborts),
                                   "alarm" if aborted else "warn" if aborts else None)]
    errors = s.get("device_errors")     # total / this mission / this segment
    out += [("  errors ", "dim"), ("-" if not errors else str(errors[1]), "warn" if errors and errors[1] else None)]
    return out


def _health(g: dict) -> list[Segment]:
    health = g.get("health") or "-"
    word = health.split(":")[0]
    tag = None if word == "ok" else "alarm" if word in ("stopped", "stale") else "warn"
    outage = g.get("outage")
    if outage and outage.get("kind") == "dockserver":
        ds: Segment = (f"failing ({outage.get('cycles')} cycles)", "alarm")
    else:
        ds = ("ok", None)
    return [(word, tag), ("  dockserver ", "dim"), ds]


SURFACING_COLUMNS = ("fix (UTC)", "to target", "miss", "plan", "current", "position", "why")


def surfacing_rows(g: dict) -> list[list[Segment]]:
    """Newest first: one row per surfacing, with what became of the plan made from it."""
    rows = []
    for s in g.get("surfacings") or []:
        plan = s.get("plan")
        if s.get("rejected"):
            state, why, tag = ("not planned", s["rejected"], "warn")
        elif plan is None:
            state, why, tag = ("-", "", "dim")
        else:
            state, why = f"#{plan['id']} {plan['state']}", plan["reason"]
            tag = {"refused": "alarm", "withdrawn": "warn", "proposed": "warn"}.get(plan["state"])
        uv = s.get("current")
        fast = uv is not None and t.speed_mps(*uv) > limits.FAST_CURRENT_MPS
        rows.append([
            (t.utc_short(s["fix_time"]), None), (t.distance(s.get("to_target_m")), None),
            (t.distance(s.get("predicted_miss_m")), None), (state, tag),
            (t.short_current(uv), "warn" if fast else None), (t.short_position(s["lat"], s["lon"]), "dim"),
            (why, "dim"),
        ])
    return rows


FLOW_COLUMNS = (" fix", " glider", " GliADCIRC", " forecast")   # the pane has no cell padding: own spaces
AHEAD_EVERY_S = 3 * 3600.0      # the pane shows the next 12 h every 3 h


def flow_rows(g: dict) -> list[list[Segment]]:
    """The flow comparison (engine.flow.compare), along/cross-shore m/s, newest first.

    GliADCIRC's next 12 h on top ("+3h" ... "+12h", dim), then one row per surfacing:
    the glider's estimate, GliADCIRC and the forecast over the dive before it. A row where
    the glider and the prediction both exceed the configured threshold is marked "!"
    before its time, its values tagged "alarm".
    """
    c = g.get("flow_comparison") or {}
    rows: list[list[Segment]] = []
    ahead = c.get("forecast") or []
    if ahead:
        start = t.parse_seconds(ahead[0]["time"])
        for p in reversed(ahead):
            dt = t.parse_seconds(p["time"]) - start
            if dt <= 0 or round(dt) % round(AHEAD_EVERY_S):
                continue
            tag = "warn" if p.get("fast") else "dim"
            rows.append([(f"{'!' if p.get('fast') else ' '}+{dt / 3600:.0f}h", tag), ("", None),
                         (_along_cross(p.get("gliadcirc")), tag), (_along_cross(p.get("adcirc")), "dim")])
    for r in reversed(c.get("rows") or []):
        tag = "alarm" if r.get("warning") else None
        rows.append([(f"{'!' if r.get('warning') else ' '}{t.utc_time(r['time'])}", tag),
                     (_along_cross(r.get("glider")), tag), (_along_cross(r.get("gliadcirc")), tag),
                     (_along_cross(r.get("adcirc")), None if r.get("adcirc", {}).get("u") is not None else "dim")])
    return rows


def _along_cross(value: dict | None) -> str:
    """" +.14 -.07": along-shore then cross-shore (m/s), a space before each; "-" where there is no value."""
    if not value or value.get("along") is None:
        return " -"
    return "".join(f" {x:+.2f}".replace("0.", ".", 1) for x in (value["along"], value["cross"]))


def flow_subtitle(g: dict | None) -> str:
    c = (g or {}).get("flow_comparison") or {}
    comps = c.get("components") or {}
    what = "along/cross" if comps.get("coast_angle_deg") is not None else "north/east"
    return f"{what} m/s, ! both > {c.get('warning_mps', 0.3):g}"


def track_scene(g: dict):
    """The Track pane's scene: the glider's fixes, its plan and its mission."""
    from genios_tui.render.track import TrackScene

    fixes = tuple((s["lat"], s["lon"]) for s in reversed(g.get("surfacings") or []) if not s.get("rejected"))
    plan = g.get("plan") or {}
    mission = g.get("mission") or {}
    return TrackScene(
        fixes=fixes, predicted=tuple(tuple(p) for p in plan.get("track") or ()),
        waypoints=tuple(tuple(w) for w in plan.get("waypoints") or ()),
        targets=tuple(tuple(x) for x in mission.get("targets") or ()), radius_m=mission.get("radius_m"),
        area=tuple(tuple(p) for p in g["operating_area"]) if g.get("operating_area") else None,
        exclusions=tuple(tuple(tuple(p) for p in zone) for zone in g.get("exclusion_areas") or ()),
        route=tuple(tuple(p) for p in plan.get("route") or ()),
    )
