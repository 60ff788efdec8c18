"""track.kml: the mission as Google Earth layers, in OGC KML 2.2 (no Google extensions).

Folders: the surfacings (a Placemark per fix, time-stamped, and the track through
them), the predicted tracks (one per plan, shown for the time it was the newest plan),
the waypoints sent (one folder per plan that reached to-glider), the targets and the
areas. Google Earth's time slider steps through the fixes and plans. Written with the
standard library's ElementTree in the schema's element order (tests validate it
against the OGC schema); coordinates are `lon,lat,0` as KML wants.
"""
from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from pathlib import Path

from engine.utc import from_epoch_s
from engine.geo import distance_m
from engine.report.data import MissionRecord, PlanRecord
from engine.report.files import replace_atomically
from engine.utc import utc_iso

KML_NS = "http://www.opengis.net/kml/2.2"
# Google Earth's own icons; colours are aabbggrr.
ICON = "http://maps.google.com/mapfiles/kml/shapes/"
STYLES = {
    "fix": dict(icon="placemark_circle.png", color="ff000000", scale=0.8),
    "rejected-fix": dict(icon="cross-hairs.png", color="ff888888", scale=0.8),
    "waypoint": dict(icon="target.png", color="ff9a3d6a", scale=1.0),
    "target": dict(icon="star.png", color="ff2827d6", scale=1.3),
    "track": dict(line="ff000000", width=2),
    "predicted": dict(line="ff0e7fff", width=2),
    "area": dict(line="ff555555", width=2, fill="00ffffff"),
    "exclusion": dict(line="ff2827d6", width=2, fill="552827d6"),
}


# Characters XML 1.0 cannot carry at all (ElementTree would write them and break the file): a log
# file's name or a reason quoted from a dialog could hold one.
_NOT_XML = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ud800-\udfff\ufffe\uffff]")


def xml_text(text: str) -> str:
    return _NOT_XML.sub("\ufffd", text)


def _el(parent, tag: str, text: str | None = None, **attrs) -> ET.Element:
    e = ET.SubElement(parent, f"{{{KML_NS}}}{tag}", attrs)
    if text is not None:
        e.text = xml_text(text)
    return e


def _coords(points) -> str:
    return " ".join(f"{lon:.6f},{lat:.6f},0" for lat, lon in points)


def _placemark(parent, name: str, *, description: str = "", when=None, span=None, style: str) -> ET.Element:
    """A Placemark's Feature elements in KML 2.2's order: name, description, time, styleUrl."""
    pm = _el(parent, "Placemark")
    _el(pm, "name", name)
    if description:
        _el(pm, "description", description)
    if when is not None:
        _el(_el(pm, "TimeStamp"), "when", utc_iso(when))
    elif span is not None:
        ts = _el(pm, "TimeSpan")
        _el(ts, "begin", utc_iso(span[0]))
        if span[1] is not None:
            _el(ts, "end", utc_iso(span[1]))
    _el(pm, "styleUrl", f"#{style}")
    return pm


def _point(pm, lat: float, lon: float) -> None:
    _el(_el(pm, "Point"), "coordinates", _coords([(lat, lon)]))


def _line(pm, points) -> None:
    ls = _el(pm, "LineString")
    _el(ls, "tessellate", "1")
    _el(ls, "coordinates", _coords(points))


def _polygon(pm, ring) -> None:
    ring = list(ring)
    if ring[0] != ring[-1]:
        ring.append(ring[0])   # a LinearRing closes on its first point
    outer = _el(_el(pm, "Polygon"), "outerBoundaryIs")
    _el(_el(outer, "LinearRing"), "coordinates", _coords(ring))


def _styles(doc) -> None:
    for sid, s in STYLES.items():
        style = _el(doc, "Style", id=sid)
        if "icon" in s:       # IconStyle, LabelStyle, LineStyle, PolyStyle: the schema's order
            icon_style = _el(style, "IconStyle")
            _el(icon_style, "color", s["color"])
            _el(icon_style, "scale", f"{s['scale']:g}")
            _el(_el(icon_style, "Icon"), "href", ICON + s["icon"])
        if "line" in s:
            line = _el(style, "LineStyle")
            _el(line, "color", s["line"])
            _el(line, "width", f"{s['width']:g}")
        if "fill" in s:
            _el(_el(style, "PolyStyle"), "color", s["fill"])


def build_kml(mission: MissionRecord) -> ET.ElementTree:
    g = mission.glider
    root = ET.Element(f"{{{KML_NS}}}kml")
    doc = _el(root, "Document")
    _el(doc, "name", f"GENIoS: {g.name}")
    _el(doc, "open", "1")
    _el(doc, "description", f"{g.mission.kind.replace('_', ' ')} with the {g.mission.planner} planner, from the "
                            f"journal {mission.journal_path} as of {utc_iso(mission.now)}")
    _styles(doc)

    fixes_folder = _el(doc, "Folder")
    _el(fixes_folder, "name", f"Surfacings ({len(mission.surfacings)} GPS fixes)")
    for s in mission.surfacings:
        pm = _placemark(fixes_folder, f"{s.fix_time:%d %b %H:%M}Z", description=_fix_text(mission, s),
                        when=s.fix_time, style="rejected-fix" if s.rejected else "fix")
        _point(pm, s.lat, s.lon)
    fixes = mission.fixes
    if len(fixes) >= 2:
        span = f"{utc_iso(fixes[0].fix_time)} to {utc_iso(fixes[-1].fix_time)}"
        pm = _placemark(fixes_folder, "track through the fixes", style="track",
                        description=f"{len(fixes)} fixes, {span}")
        _line(pm, [(s.lat, s.lon) for s in fixes])

    predicted = _el(doc, "Folder")
    _el(predicted, "name", f"Predicted tracks ({len(mission.plans)} plans)")
    for i, p in enumerate(mission.plans):
        pm = _placemark(predicted, f"plan {p.plan.id} ({p.plan.state})", description=_plan_text(p),
                        span=_shown(mission.plans, i), style="predicted")
        if len(p.track) >= 2:
            _line(pm, [(q.lat, q.lon) for q in p.track])
        else:   # a plan with no legs predicted nothing beyond its fix
            _point(pm, p.made_from.lat, p.made_from.lon)

    sent = [(i, p) for i, p in enumerate(mission.plans) if p.sent]
    waypoints = _el(doc, "Folder")
    _el(waypoints, "name", f"Waypoints sent ({len(sent)} plans)")
    for i, p in sent:
        folder = _el(waypoints, "Folder")
        _el(folder, "name", f"plan {p.plan.id}")
        for n, (lat, lon) in enumerate(p.waypoints, start=1):
            pm = _placemark(folder, f"plan {p.plan.id} waypoint {n}", span=_shown(mission.plans, i),
                            description=f"{lat:.5f} {lon:.5f}; {p.plan.state}", style="waypoint")
            _point(pm, lat, lon)

    targets = _el(doc, "Folder")
    _el(targets, "name", "Targets")
    for n, (lat, lon) in enumerate(g.mission.targets, start=1):
        pm = _placemark(targets, f"target {n}", style="target",
                        description=f"{lat:.5f} {lon:.5f}, radius {g.mission.radius_m:g} m")
        _point(pm, lat, lon)

    rules = g.safety
    if rules.operating_area or rules.exclusion_areas:
        areas = _el(doc, "Folder")
        _el(areas, "name", "Areas")
        if rules.operating_area:
            _polygon(_placemark(areas, "operating area", style="area"), rules.operating_area)
        for n, area in enumerate(rules.exclusion_areas, start=1):
            _polygon(_placemark(areas, f"exclusion area {n}", style="exclusion"), area)
    ET.indent(root, space=" ")
    return ET.ElementTree(root)


def _shown(plans: tuple[PlanRecord, ...], i: int):
    """A plan is on show from its fix until the next plan's fix (the newest: from its fix on)."""
    begin = plans[i].made_from.fix_time
    end = plans[i + 1].made_from.fix_time if i + 1 < len(plans) else from_epoch_s(plans[i].track[-1].time_s)
    return begin, end


def _fix_text(mission: MissionRecord, s) -> str:
    parts = [f"{s.lat:.5f} {s.lon:.5f}, fix {utc_iso(s.fix_time)} ({s.log_file})"]
    if s.rejected:
        parts.append(f"never planned from: {s.rejected}")
    if s.predicted_lat is not None:
        miss = float(distance_m(s.lat, s.lon, s.predicted_lat, s.predicted_lon))
        parts.append(f"{miss:.0f} m from the position plan {s.predicted_from_plan} predicted")
    for e in mission.estimates:
        if e.surfacing_id == s.id:
            parts.append(f"{e.source} current u {e.u_mps:+.3f} v {e.v_mps:+.3f} m/s")
    return "; ".join(parts)


def _plan_text(p: PlanRecord) -> str:
    nxt = next((q for q in p.track[1:] if q.surfacing), None)
    text = f"{p.plan.planner} plan from the fix at {utc_iso(p.made_from.fix_time)}: {p.plan.reason}"
    if nxt is not None:
        text += f"; next surfacing predicted at {nxt.lat:.5f} {nxt.lon:.5f}, {utc_iso(from_epoch_s(nxt.time_s))}"
    return text


def write_kml(mission: MissionRecord, path: Path) -> Path:
    ET.register_namespace("", KML_NS)
    tree = build_kml(mission)
    with replace_atomically(path) as tmp:
        tree.write(tmp, encoding="UTF-8", xml_declaration=True)
    return path
