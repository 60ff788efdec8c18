"""The flow comparison of a mission as the journal holds it: the fields and fixes for engine.flow.compare.

`flow_comparison(mission)` is what `genios flow compare`, the control socket's
snapshot (the TUI's Flow comparison pane) and `genios report`'s flow figure all call.

Which fields: when the glider's `flow:` is GliADCIRC, "adcirc" is the forecast it
wraps (its `model`) and "gliadcirc" is it; when it is any other forecast, "adcirc" is
that forecast (labelled by what it is: "ADCIRC", "engine forecast (tide + uniform)")
and "gliadcirc" is GliADCIRC over it with its default settings, so a pilot always sees
what the correction would do. Either way GliADCIRC is rebuilt here from the journal's
glider estimates (a field of its own, never the running engine's object), so the
command, the pane and the figure agree with each other and with the journal.
"""
from __future__ import annotations

import copy

from engine.flow.compare import FlowComparison, Fix, compare_flow
from engine.flow.forecast import current_field
from engine.flow.gliadcirc import GliADCIRC
from engine.report.data import MissionRecord

NAMES = {"adcirc": "ADCIRC", "gliadcirc": "GliADCIRC"}


def forecast_name(flow_spec: dict) -> tuple[str, str]:
    """(source, legend name) of a configured forecast."""
    kind = str(flow_spec.get("type", "?"))
    if kind in NAMES:
        return kind, NAMES[kind]
    if kind == "sum":
        parts = " + ".join(str(f.get("type", "?")) for f in flow_spec.get("fields", []) if isinstance(f, dict))
        return "forecast", f"engine forecast ({parts or 'sum'})"
    return "forecast", f"engine forecast ({kind})"


def forecast_model(glider) -> tuple:
    """(the forecast, its spec as written, a GliADCIRC over it still to learn) of a glider's `flow:`.

    The forecast is what GliADCIRC wraps when `flow:` is GliADCIRC (and the GliADCIRC a
    copy of the configured one, its settings kept: the running engine's is never
    touched), else `flow:` itself with a GliADCIRC of the default settings over it.
    """
    flow = current_field(glider.flow)
    spec = glider.flow_spec
    if isinstance(flow, GliADCIRC):
        model_spec = spec.get("model") if isinstance(spec.get("model"), dict) else {}
        return flow.model, model_spec, copy.copy(flow)     # update() rebuilds all it learns
    return flow, spec, GliADCIRC(flow)


def comparison_fields(glider, mission: MissionRecord):
    """(model, GliADCIRC over it fed the journal's estimates, labels) for one glider."""
    model, model_spec, corrected = forecast_model(glider)
    _, name = forecast_name(model_spec)
    estimates = [{"surfacing_id": e.surfacing_id, "time": e.time, "lat": e.lat, "lon": e.lon, "u_mps": e.u_mps,
                  "v_mps": e.v_mps} for e in mission.estimates_of("glider")]
    corrected.update(estimates, mission.fixes, surface_time_s=glider.glider.surface_time_s,
                     longest_dive_s=glider.glider.longest_dive_s)
    gli = "GliADCIRC" if name == "ADCIRC" else f"GliADCIRC over {name}"
    return model, corrected, {"adcirc": name, "gliadcirc": gli}


def flow_comparison(mission: MissionRecord, **options) -> FlowComparison:
    """The comparison over the mission's fixes (rejected ones are not the track), with the next 12 h."""
    g = mission.glider
    estimates = {e.surfacing_id: (e.u_mps, e.v_mps) for e in mission.estimates_of("glider")}
    fixes = [Fix(s.id, s.fix_time.timestamp(), s.lat, s.lon, estimates.get(s.id)) for s in mission.fixes]
    model, corrected, labels = comparison_fields(g, mission)
    track, track_from = None, ""
    plan = mission.latest_plan
    if fixes and plan is not None and plan.made_from.id == fixes[-1].surfacing_id and len(plan.track) >= 2:
        track = [(p.time_s, p.lat, p.lon) for p in plan.track]
        track_from = f"along plan {plan.plan.id}'s predicted track"
    return compare_flow(fixes, model, corrected.correction_at, glider=g.name, labels=labels,
                        coast_angle_deg=g.coast_angle_deg, warning_mps=g.flow_warning_mps, surface_time_s=g.glider.surface_time_s,
                        longest_dive_s=g.glider.longest_dive_s, track=track, track_from=track_from, **options)
