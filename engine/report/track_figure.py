"""track.png: where the glider has been, what the engine predicted and sent, and the currents it met.

Drawn, back to front: the operating and exclusion areas, the target(s) with their
radius, every plan's predicted next surfacing joined to the fix the glider really
made there (the miss), the waypoints sent (the newest plan's numbered), the newest
plan's predicted track, the fixes, and the glider's depth-averaged current estimate
at the surfacings as arrows. The map is longitude/latitude in true shape.

When the mission's map is much larger than the target's surroundings and the
glider has been there (a transit, then station keeping), a second panel shows the
same layers near the target(s), where a pilot looks hardest.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib.patches import Polygon as PolygonPatch
from matplotlib.patches import Rectangle

from engine.geo import M_PER_DEG_LAT, distance_m
from engine.report.canvas import TRACK_PX, new_figure, save_png
from engine.report.data import MissionRecord
from engine.report.map_axes import circle, map_shape, north_arrow, scale_bar, setup_map
from engine.geo import point_in_polygon
from engine.utc import utc_iso

FIX, PREDICTED, WAYPOINT, TARGET, CURRENT = "#111111", "#ff7f0e", "#6a3d9a", "#d62728", "#1f77b4"
ARROW_OF_MAP = 0.05      # the strongest current is drawn this fraction of the map's longer side
MAX_ARROWS = 24          # current arrows per panel: the newest surfacings' (four days of 4-hour dives)
WIDE_MAP = 1.3           # a map wider than this (width/height) is laid out wide
NEAR_TARGET_M = 3000.0   # the second panel shows this far around the target(s) ...
ZOOM_WORTH = 4.0         # ... when the whole map is this many times larger
MIN_FIXES_NEAR = 3       # ... and the glider surfaced there at least this often


@dataclass(frozen=True)
class Layout:
    main: tuple[float, float, float, float]          # figure fractions: left, bottom, width, height
    near: tuple[float, float, float, float] | None   # the near-target panel, if any
    legend_at: tuple[float, float]                   # the legend's upper left corner, figure fractions
    legend_columns: int


def layout(wide: bool, near: bool) -> Layout:
    if near and wide:   # the whole mission across the top; near the target and the legend below
        return Layout((0.08, 0.50, 0.89, 0.40), (0.08, 0.05, 0.40, 0.37), (0.55, 0.42), 1)
    if near:            # the whole mission on the left; near the target and the legend on the right
        return Layout((0.07, 0.07, 0.45, 0.83), (0.58, 0.46, 0.39, 0.44), (0.58, 0.39), 1)
    if wide:
        return Layout((0.08, 0.26, 0.89, 0.64), None, (0.08, 0.18), 2)
    return Layout((0.09, 0.07, 0.62, 0.83), None, (0.73, 0.90), 1)


def draw_track(mission: MissionRecord, path: Path) -> Path:
    fig = new_figure(TRACK_PX)
    targets = mission.glider.mission.targets
    latest = mission.latest_plan
    sent = [p for p in mission.plans if p.sent]

    # The whole map: every fix, the newest plan's track and the waypoints it sent, the targets.
    lats = [s.lat for s in mission.surfacings] + [t[0] for t in targets]
    lons = [s.lon for s in mission.surfacings] + [t[1] for t in targets]
    if latest is not None:
        lats += [p.lat for p in latest.track]
        lons += [p.lon for p in latest.track]
    if sent:
        lats += [w[0] for w in sent[-1].waypoints]
        lons += [w[1] for w in sent[-1].waypoints]
    near_box = _near_target_box(mission, lats, lons)
    plan = layout(map_shape(lats, lons) > WIDE_MAP, near_box is not None)

    ax = fig.add_axes(plan.main)
    setup_map(ax, lats, lons)
    _layers(ax, mission, labels=True, skip_arrows_in=near_box)
    ax.set_title(_title(mission), fontsize=12, loc="left")
    if near_box is not None:
        (s, w), (n, e) = near_box
        ax.add_patch(Rectangle((w, s), e - w, n - s, fill=False, edgecolor="#444444", linewidth=1, zorder=10))
        zoom = fig.add_axes(plan.near)
        setup_map(zoom, [s, n], [w, e], margin=0.0)
        _layers(zoom, mission, labels=False)
        zoom.set_title(f"near the target{'s' if len(targets) > 1 else ''} (the box on the map)", fontsize=10,
                       loc="left")
    handles, labels = ax.get_legend_handles_labels()
    fig.legend(handles, labels, loc="upper left", bbox_to_anchor=plan.legend_at, ncol=plan.legend_columns,
               fontsize=9, frameon=False, borderaxespad=0)
    return save_png(fig, path)


def _near_target_box(mission: MissionRecord, lats, lons):
    """((south, west), (north, east)) around the targets, if a panel of it is worth drawing."""
    targets = mission.glider.mission.targets
    pad = max(NEAR_TARGET_M, 4 * mission.glider.mission.radius_m)
    lat0 = float(np.mean([t[0] for t in targets]))
    dlat = pad / M_PER_DEG_LAT
    dlon = pad / (M_PER_DEG_LAT * max(math.cos(math.radians(lat0)), 0.05))
    s, n = min(t[0] for t in targets) - dlat, max(t[0] for t in targets) + dlat
    w, e = min(t[1] for t in targets) - dlon, max(t[1] for t in targets) + dlon
    inside = [f for f in mission.fixes if s <= f.lat <= n and w <= f.lon <= e]
    whole = max(max(lats) - min(lats), (max(lons) - min(lons)) * math.cos(math.radians(lat0)))
    if len(inside) < MIN_FIXES_NEAR or whole < ZOOM_WORTH * (n - s):
        return None
    return (s, w), (n, e)


def _layers(ax, mission: MissionRecord, *, labels: bool, skip_arrows_in=None) -> None:
    """Every layer of the map on `ax` (labelled for the legend on the main panel only)."""
    g = mission.glider
    fixes = mission.fixes
    targets = g.mission.targets
    latest = mission.latest_plan
    sent = [p for p in mission.plans if p.sent]
    xlim, ylim = ax.get_xlim(), ax.get_ylim()

    def label(text):
        return text if labels else None

    rules = g.safety
    if rules.operating_area:
        corners = [(y, x) for x in xlim for y in ylim]
        beyond = all(point_in_polygon(lat, lon, rules.operating_area) for lat, lon in corners)
        ax.add_patch(PolygonPatch([(lon, lat) for lat, lon in rules.operating_area], closed=True, fill=False,
                                  edgecolor="#555555", linestyle="--", linewidth=1.2, zorder=1,
                                  label=label("operating area" + (" (all of this map)" if beyond else ""))))
    for i, area in enumerate(rules.exclusion_areas):
        ax.add_patch(PolygonPatch([(lon, lat) for lat, lon in area], closed=True, facecolor="#d6272833",
                                  edgecolor="#d62728", hatch="//", label=label("exclusion area") if i == 0 else None,
                                  zorder=1))

    for i, (lat, lon) in enumerate(targets):
        clat, clon = circle(lat, lon, g.mission.radius_m)
        ax.plot(clon, clat, color=TARGET, linewidth=1.2, zorder=12)
        ax.plot(lon, lat, marker="*", markersize=18, color=TARGET, markeredgecolor="white", linestyle="none",
                zorder=12,
                label=label(f"target{'s' if len(targets) > 1 else ''} and {g.mission.radius_m:g} m radius")
                if i == 0 else None)
        if len(targets) > 1:
            ax.annotate(f"T{i + 1}", (lon, lat), textcoords="offset points", xytext=(8, 8), color=TARGET,
                        fontsize=10, fontweight="bold", zorder=6, annotation_clip=True)
    if g.mission.kind == "line_control":
        loop = list(targets) + ([targets[0]] if len(targets) > 2 else [])
        ax.plot([t[1] for t in loop], [t[0] for t in loop], color=TARGET, linestyle=":", linewidth=1.2, zorder=3,
                label=label("the line"))

    # Each surfacing's prediction (from the plan flown before it) and where the glider really surfaced.
    offsets = mission.offsets
    for o in offsets:
        ax.plot([o.predicted[1], o.surfacing.lon], [o.predicted[0], o.surfacing.lat], color=PREDICTED,
                linewidth=0.8, zorder=4)
    if offsets:
        ax.plot([o.predicted[1] for o in offsets], [o.predicted[0] for o in offsets], marker="o", markersize=6,
                markerfacecolor="white", markeredgecolor=PREDICTED, linestyle="none", zorder=5,
                label=label("predicted surfacing (plan flown before it)"))

    # Waypoints sent: older ones faint, the newest plan's numbered in goto-list order.
    older = [w for p in sent[:-1] for w in p.waypoints]
    if older:
        ax.plot([w[1] for w in older], [w[0] for w in older], marker="x", markersize=5, color=WAYPOINT,
                alpha=0.35, linestyle="none", zorder=4, label=label("waypoints sent earlier"))
    if not sent and labels:
        ax.text(0.02, 0.93, "no goto file has reached the glider yet (plans withheld or refused)",
                transform=ax.transAxes, fontsize=9, color=WAYPOINT, va="top")
    if sent:
        newest = sent[-1]
        wps = newest.waypoints
        ax.plot([newest.made_from.lon] + [w[1] for w in wps], [newest.made_from.lat] + [w[0] for w in wps],
                color=WAYPOINT, linestyle=":", linewidth=1, zorder=4)
        ax.plot([w[1] for w in wps], [w[0] for w in wps], marker="X", markersize=9, color=WAYPOINT,
                linestyle="none", zorder=7, label=label(f"waypoints of plan {newest.plan.id} ({newest.plan.state})"))
        for n, (lat, lon) in enumerate(wps, start=1):
            ax.annotate(str(n), (lon, lat), textcoords="offset points", xytext=(6, -12), color=WAYPOINT,
                        fontsize=9, zorder=7, annotation_clip=True)

    if latest is not None:
        ax.plot([p.lon for p in latest.track], [p.lat for p in latest.track], color=PREDICTED, linewidth=2,
                zorder=6, label=label(f"plan {latest.plan.id}: predicted track ({_span_h(latest):.0f} h, "
                                      f"{latest.plan.state})"))
        ends = [p for p in latest.track[1:] if p.surfacing]
        ax.plot([p.lon for p in ends], [p.lat for p in ends], marker="o", markersize=5, color=PREDICTED,
                linestyle="none", zorder=6)

    if fixes:
        ax.plot([s.lon for s in fixes], [s.lat for s in fixes], color=FIX, linewidth=1, marker="o", markersize=4,
                zorder=8, label=label(f"surfacings: GPS fixes ({len(fixes)})"))
        ax.plot(fixes[0].lon, fixes[0].lat, marker="s", markersize=8, color=FIX, linestyle="none", zorder=8)
        ax.annotate("start", (fixes[0].lon, fixes[0].lat), textcoords="offset points", xytext=(-10, 8),
                    ha="right", fontsize=9, zorder=8, annotation_clip=True)
        last = fixes[-1]
        ax.plot(last.lon, last.lat, marker="o", markersize=10, markerfacecolor="none", markeredgecolor=FIX,
                markeredgewidth=2, linestyle="none", zorder=8)
        ax.annotate(f"last fix\n{last.fix_time:%d %b %H:%M}Z", (last.lon, last.lat), textcoords="offset points",
                    xytext=(10, 10), fontsize=9, zorder=11, annotation_clip=True,
                    bbox=dict(boxstyle="round,pad=0.2", facecolor="white", edgecolor="none", alpha=0.8))
    rejected = [s for s in mission.surfacings if s.rejected is not None]
    if rejected:
        ax.plot([s.lon for s in rejected], [s.lat for s in rejected], marker="x", markersize=8, color="#888888",
                linestyle="none", zorder=8, label=label(f"fixes never planned from ({len(rejected)})"))

    _current_arrows(ax, mission, xlim, ylim, labels, skip_arrows_in)
    ax.set_xlim(xlim)
    ax.set_ylim(ylim)
    scale_bar(ax, (ylim[0] + ylim[1]) / 2)
    north_arrow(ax)
    if labels:
        ax.set_xlabel("longitude")
        ax.set_ylabel("latitude")


def _current_arrows(ax, mission: MissionRecord, xlim, ylim, labels: bool, skip_in) -> None:
    """The glider's depth-averaged current at the newest surfacings in view (not those the other panel shows)."""
    def shown(r) -> bool:
        if not (xlim[0] <= r.lon <= xlim[1] and ylim[0] <= r.lat <= ylim[1]):
            return False
        if skip_in is not None:
            (s, w), (n, e) = skip_in
            return not (s <= r.lat <= n and w <= r.lon <= e)
        return True

    in_view = [r for r in mission.estimates_of("glider") if shown(r)]
    rows = in_view[-MAX_ARROWS:]
    if not mission.estimates_of("glider"):
        ax.text(0.02, 0.97, "no depth-averaged current reported yet", transform=ax.transAxes, fontsize=9,
                va="top", color=CURRENT)
    if not rows:
        return
    lat0 = (ylim[0] + ylim[1]) / 2
    u = np.array([r.u_mps for r in rows])
    v = np.array([r.v_mps for r in rows])
    strongest = max(float(np.nanmax(np.hypot(u, v))), 0.05)
    cos_lat = math.cos(math.radians(lat0))
    size_deg = max(ylim[1] - ylim[0], (xlim[1] - xlim[0]) * cos_lat)   # the map's longer side, in latitude degrees
    deg_per_mps = ARROW_OF_MAP * size_deg / strongest
    # In lon/lat units a metre east is 1/cos(lat) longer than a metre north: scale u to match.
    arrows = ax.quiver([r.lon for r in rows], [r.lat for r in rows], u / cos_lat, v, angles="xy", scale_units="xy",
                       scale=1.0 / deg_per_mps, color=CURRENT, width=0.004, zorder=9,
                       label=(f"current: glider's estimate, last dive{_newest(in_view, rows)}" if labels else None))
    key = _nice(strongest / 2)
    ax.quiverkey(arrows, 0.80, 0.05, key / cos_lat, f"{key:g} m/s", labelpos="N", coordinates="axes",
                 color=CURRENT, fontproperties={"size": 9})


def _newest(in_view, rows) -> str:
    return f" (newest {len(rows)})" if len(rows) < len(in_view) else ""


def _nice(x: float) -> float:
    for n in (0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0):
        if n >= x * 0.75:
            return n
    return 2.0


def _span_h(plan) -> float:
    return (plan.track[-1].time_s - plan.track[0].time_s) / 3600.0


def _title(mission: MissionRecord) -> str:
    g = mission.glider
    fixes = mission.fixes or mission.surfacings
    first, last = fixes[0], fixes[-1]
    target = g.mission.targets[0]
    away = float(distance_m(last.lat, last.lon, *target)) / 1000.0
    kind = g.mission.kind.replace("_", " ")
    count = f"{len(fixes)} surfacing{'s' if len(fixes) != 1 else ''}"
    return (f"{g.name}: {kind}, {count} {utc_iso(first.fix_time)[:16]}Z to "
            f"{utc_iso(last.fix_time)[:16]}Z\nlast fix {away:.2f} km from target 1; planner {g.mission.planner}; "
            f"drawn from {mission.journal_path.name} at {utc_iso(mission.now)[:16]}Z")
