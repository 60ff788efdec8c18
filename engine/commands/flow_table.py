"""`genios flow compare`'s table (for a pilot in a terminal) and CSV, from engine.flow.compare's result."""
from __future__ import annotations

import csv
import io

from engine.utc import from_epoch_s
from engine.flow.compare import FlowComparison, Value
from engine.utc import utc_iso

TABLE_AHEAD_STEP_S = 2 * 3600.0     # the table shows the next 12 h every 2 h (--json/--csv: every 30 min)
SOURCES = ("glider", "adcirc", "gliadcirc")
CSV_COLUMNS = ("glider", "kind", "time_utc", "surfacing_id", "lat", "lon") + tuple(
    f"{source}_{x}" for source in SOURCES for x in ("u_mps", "v_mps", "along_mps", "cross_mps", "status")) + (
    "warning", "why")


def _when(t_s: float) -> str:
    return from_epoch_s(t_s).strftime("%Y-%m-%d %H:%MZ")


def _pair(v: Value | None) -> str:
    if v is None or not v.ok:
        return f"{'-':>6} {'-':>6}"
    return f"{v.along:+6.3f} {v.cross:+6.3f}"


def comparison_table(c: FlowComparison) -> str:
    comp = c.components
    a_name, g_name = c.labels["adcirc"], c.labels["gliadcirc"]
    lines = [f"{c.glider}: depth-averaged current over each dive, m/s: {comp.first} / {comp.second}",
             f"  forecast: {a_name}; GliADCIRC: {g_name}",
             f"  ! = the glider and the prediction (GliADCIRC) both faster than {c.warning_mps:g} m/s"]
    if comp.coast_angle_deg is None:
        lines.append("  (no gliders[].coast_angle_deg: north / east instead of along-shore / cross-shore)")
    if not c.rows:
        lines.append("  no surfacing in the journal yet: nothing to compare")
        return "\n".join(lines)
    width = 13
    lines.append("")
    lines.append(f"  {'fix (UTC)':<18}  {'glider':<{width}}  {'forecast':<{width}}  {'GliADCIRC':<{width}}")
    head = "along  cross"
    lines.append(f"  {'':<18}  {head:>{width}}  {head:>{width}}  {head:>{width}}")
    for r in c.rows:
        note = ""
        if r.warning:
            note = "! both fast"
        elif r.glider is None:
            note = "the glider reported no estimate"
        if not r.adcirc.ok:
            note = (note + "; " if note else "") + r.adcirc.why
        elif not r.gliadcirc.ok:
            note = (note + "; " if note else "") + f"GliADCIRC: {r.gliadcirc.why}"
        mark = "!" if r.warning else " "
        lines.append(f"{mark} {_when(r.time_s):<18}  {_pair(r.glider)}  {_pair(r.adcirc)}  {_pair(r.gliadcirc)}"
                     f"  {note}".rstrip())
    if c.forecast:
        lines.append("")
        lines.append(f"  next 12 h from the last fix, {c.forecast_from} (every {TABLE_AHEAD_STEP_S / 3600:g} h):")
        start = c.forecast[0].time_s
        for p in c.forecast:
            if round(p.time_s - start) % round(TABLE_AHEAD_STEP_S):
                continue
            note = "" if p.gliadcirc.ok else p.gliadcirc.why
            mark = "!" if p.fast else " "
            lines.append(f"{mark} {_when(p.time_s):<18}  {'':<{width}}  {_pair(p.adcirc)}  {_pair(p.gliadcirc)}"
                         f"  {note}".rstrip())
    lines.append("")
    lines.append(summary_line(c))
    return "\n".join(lines)


def summary_line(c: FlowComparison) -> str:
    s = c.summary
    if not s.dives:
        return (f"  no dive with the glider's estimate, the forecast and GliADCIRC all known yet; "
                f"{s.warnings} warning(s)")
    a, g = s.adcirc, s.gliadcirc
    return (f"  mean |glider - forecast| {a.speed:.3f} m/s (along {a.along:.3f}, cross {a.cross:.3f}); "
            f"mean |glider - GliADCIRC| {g.speed:.3f} m/s (along {g.along:.3f}, cross {g.cross:.3f}); "
            f"over {s.dives} dive(s); {s.warnings} warning(s)")


def _cells(source: str, v: Value | None) -> dict:
    if v is None:
        return {f"{source}_status": "missing"}
    out = {f"{source}_status": v.status}
    if v.ok:
        out.update({f"{source}_u_mps": f"{v.u:.4f}", f"{source}_v_mps": f"{v.v:.4f}",
                    f"{source}_along_mps": f"{v.along:.4f}", f"{source}_cross_mps": f"{v.cross:.4f}"})
    return out


def comparison_csv(comparisons: list[FlowComparison]) -> str:
    out = io.StringIO()
    writer = csv.DictWriter(out, fieldnames=CSV_COLUMNS, restval="", lineterminator="\n")
    writer.writeheader()
    for c in comparisons:
        for r in c.rows:
            why = next((v.why for v in (r.adcirc, r.gliadcirc) if not v.ok), "")
            writer.writerow({"glider": c.glider, "kind": "surfacing", "time_utc": utc_iso(from_epoch_s(r.time_s)),
                             "surfacing_id": r.surfacing_id, "lat": f"{r.lat:.6f}",
                             "lon": f"{r.lon:.6f}", **_cells("glider", r.glider), **_cells("adcirc", r.adcirc),
                             **_cells("gliadcirc", r.gliadcirc), "warning": int(r.warning),
                             "why": why})
        for p in c.forecast:
            writer.writerow({"glider": c.glider, "kind": "forecast", "time_utc": utc_iso(from_epoch_s(p.time_s)),
                             "lat": f"{p.lat:.6f}", "lon": f"{p.lon:.6f}",
                             **_cells("adcirc", p.adcirc), **_cells("gliadcirc", p.gliadcirc),
                             "warning": int(p.fast), "why": p.gliadcirc.why})
    return out.getvalue()
