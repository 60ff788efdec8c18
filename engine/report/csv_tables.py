"""surfacings.csv and flow.csv: the report's numbers, for a spreadsheet.

surfacings.csv has one row per fix in the journal (rejected ones too, with the
reason): where and when, the prediction it is measured against and the offset, the
glider's current estimate, the waypoint line of its dialog, the distance to the
target and the plan made from it. flow.csv has one row per point of every series of
the flow figure (engine.report.flow_series), so the figure can be redrawn anywhere.
Times are UTC ISO 8601; an empty cell is a value the journal does not have.
"""
from __future__ import annotations

import csv
import math
from pathlib import Path

from engine.utc import from_epoch_s
from engine.geo import distance_m, toward_deg
from engine.report.data import MissionRecord
from engine.report.files import replace_atomically
from engine.report.flow_series import components, flow_series
from engine.utc import utc_iso

SURFACING_COLUMNS = (
    "surfacing_id", "fix_time_utc", "lat", "lon", "rejected", "log_file", "mission_name",
    "predicted_lat", "predicted_lon", "predicted_by_plan", "offset_m", "offset_east_m", "offset_north_m",
    "current_u_mps", "current_v_mps", "current_speed_mps", "current_toward_deg",
    "target", "to_target_m", "waypoint_lat", "waypoint_lon", "waypoint_range_m", "waypoint_bearing_deg",
    "battery_v", "plan_id", "plan_state", "plan_waypoints",
)
FLOW_COLUMNS = (
    "time_utc", "source", "series", "lat", "lon", "u_mps", "v_mps", "speed_mps", "toward_deg",
    "along_shore_mps", "cross_shore_mps",
)


def _num(x, digits: int) -> str:
    if x is None:
        return ""
    x = float(x)
    return "" if not math.isfinite(x) else f"{x:.{digits}f}"


def surfacing_rows(mission: MissionRecord) -> list[dict]:
    offsets = {o.surfacing.id: o for o in mission.offsets}
    currents = {e.surfacing_id: e for e in mission.estimates_of("glider")}
    targets = mission.glider.mission.targets
    rows = []
    for s in mission.surfacings:
        o, c, plan = offsets.get(s.id), currents.get(s.id), mission.plan_made_from(s.id)
        index = (plan.plan.target_index if plan is not None else 0) % len(targets)
        wpt = s.data.get("waypoint") or {}
        battery = s.sensor_value("m_battery")
        rows.append({
            "surfacing_id": s.id, "fix_time_utc": utc_iso(s.fix_time), "lat": _num(s.lat, 6), "lon": _num(s.lon, 6),
            "rejected": s.rejected or "", "log_file": s.log_file, "mission_name": s.data.get("mission_name") or "",
            "predicted_lat": _num(s.predicted_lat, 6), "predicted_lon": _num(s.predicted_lon, 6),
            "predicted_by_plan": "" if s.predicted_from_plan is None else s.predicted_from_plan,
            "offset_m": _num(o and o.offset_m, 1), "offset_east_m": _num(o and o.east_m, 1),
            "offset_north_m": _num(o and o.north_m, 1),
            "current_u_mps": _num(c and c.u_mps, 4), "current_v_mps": _num(c and c.v_mps, 4),
            "current_speed_mps": _num(c and math.hypot(c.u_mps, c.v_mps), 4),
            "current_toward_deg": _num(c and toward_deg(c.u_mps, c.v_mps), 1),
            "target": index + 1, "to_target_m": _num(float(distance_m(s.lat, s.lon, *targets[index])), 1),
            "waypoint_lat": _num(wpt.get("lat"), 6), "waypoint_lon": _num(wpt.get("lon"), 6),
            "waypoint_range_m": _num(wpt.get("range_m"), 0), "waypoint_bearing_deg": _num(wpt.get("bearing_deg"), 0),
            "battery_v": _num(battery, 3),
            "plan_id": "" if plan is None else plan.plan.id, "plan_state": "" if plan is None else plan.plan.state,
            "plan_waypoints": "" if plan is None else len(plan.waypoints),
        })
    return rows


def flow_rows(mission: MissionRecord) -> list[dict]:
    comp = components(mission.glider.coast_angle_deg)
    rows = []
    for s in flow_series(mission):
        along, cross = comp.split(s.u_mps, s.v_mps)
        for k in range(len(s.time_s)):
            u, v = float(s.u_mps[k]), float(s.v_mps[k])
            have = math.isfinite(u) and math.isfinite(v)
            rows.append({
                "time_utc": utc_iso(from_epoch_s(s.time_s[k])), "source": s.source, "series": s.kind,
                "lat": _num(s.lat[k], 6), "lon": _num(s.lon[k], 6), "u_mps": _num(u, 4), "v_mps": _num(v, 4),
                "speed_mps": _num(math.hypot(u, v) if have else None, 4),
                "toward_deg": _num(toward_deg(u, v) if have else None, 1),
                "along_shore_mps": _num(along[k] if comp.coast_angle_deg is not None else None, 4),
                "cross_shore_mps": _num(cross[k] if comp.coast_angle_deg is not None else None, 4),
            })
    return rows


def _write(path: Path, columns, rows) -> Path:
    with replace_atomically(path) as tmp:
        with open(tmp, "w", newline="", encoding="utf-8", errors="replace") as f:   # a log name may not be UTF-8
            writer = csv.DictWriter(f, fieldnames=columns)
            writer.writeheader()
            writer.writerows(rows)
    return path


def write_surfacings_csv(mission: MissionRecord, path: Path) -> Path:
    return _write(path, SURFACING_COLUMNS, surfacing_rows(mission))


def write_flow_csv(mission: MissionRecord, path: Path) -> Path:
    return _write(path, FLOW_COLUMNS, flow_rows(mission))
