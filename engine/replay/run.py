"""`genios replay`: what GENIoS would have done on a recorded deployment, surfacing by surfacing.

A replay is a simulation whose glider is a recording. The real engine runs on a virtual
clock set to the logs' own time, in dry run, on a dockserver folder of its own: each log is
put there when its connection began and the engine runs its cycle then, as it would have
live (plausibility, planning, the gate, alerts); between logs it cycles every `IDLE_STEP_S`
so that time passes for the alerts (an overdue glider is noticed between calls, not at the
next one). Nothing is ever written to a dockserver, no alert leaves (no channels), and the
same logs give the same answer, byte for byte: every time comes from the logs.

What is read back, from the replay's journal, per surfacing: the fix; the list the glider
was flying into it and who sent it (`engine.run.flying`); the engine's prediction of it made at
the fix before, and the miss; the baselines' misses (`engine.replay.baselines`); the plan
GENIoS would have made from it and the gate's decision; the alerts it would have raised.
"""
from __future__ import annotations

import dataclasses
import json
import shutil
from datetime import datetime, timedelta
from pathlib import Path

from engine.alerts.watch import alert_config
from engine.config import GeniosConfig
from engine.errors import ConfigError
from engine.geo import distance_m
from engine.run.loop import Engine
from engine.replay import baselines as b
from engine.replay.logs import Recording
from engine.utc import utc_iso

IDLE_STEP_S = 3600.0          # between two logs the engine cycles this often (alerts need time to pass)
GLIDER_FOLDERS = ("logs", "to-glider", "from-glider", "archive")


def prepare(config: GeniosConfig, glider: str, workdir: Path) -> GeniosConfig:
    """The configuration of `glider` alone, in dry run, on a dockserver folder and state folder in `workdir`."""
    try:
        g = config.glider(glider)
    except ConfigError:
        names = ", ".join(x.name for x in config.gliders)
        raise ConfigError(f"{config.path}: no glider named {glider!r} to replay the logs of (configured: {names}); "
                          "the logs' vehicle must be a configured glider") from None
    dockserver = dataclasses.replace(g.dockserver, path=workdir / "dockserver", ssh=None, sfmc=None)
    g = dataclasses.replace(g, dockserver=dockserver, mode="dry_run")
    for folder in GLIDER_FOLDERS:
        (dockserver.path / g.name / folder).mkdir(parents=True, exist_ok=True)
    alerts = dataclasses.replace(alert_config(config), channels=())    # what would have called a pilot: recorded
    return dataclasses.replace(config, gliders=(g,), state_dir=workdir / "state", simulation=None, report=None,
                               alerts=alerts)


def replay(config: GeniosConfig, recordings: list[Recording], workdir: Path, *, progress=None) -> dict:
    """Feed `recordings` (one glider's, oldest first) to the engine on their own clock; the replay's record."""
    cfg = prepare(config, recordings[0].vehicle, Path(workdir))
    g = cfg.gliders[0]
    logs = g.dockserver.path / g.name / "logs"
    now = [recordings[0].started]
    engine = Engine(cfg, clock=lambda: now[0]).open()
    try:
        arrivals = []
        idle = timedelta(seconds=IDLE_STEP_S)
        for i, rec in enumerate(recordings):
            t = now[0] + idle
            while t < rec.started:
                now[0] = t
                engine.run_once()
                t += idle
            now[0] = rec.started
            shutil.copyfile(rec.path, logs / rec.path.name)
            engine.run_once()
            arrivals.append(rec.started)
            if progress is not None:
                progress(i + 1, len(recordings), rec.path.name)
        return _record(engine.journal, g, cfg, arrivals, str(workdir))
    finally:
        engine.close()


# --- reading the replay back ---------------------------------------------------------------

def _record(journal, g, cfg, arrivals: list[datetime], workdir: str) -> dict:
    rows = sorted(journal.surfacings(g.name), key=lambda r: (r.fix_time, r.id))
    said = {}
    for d in journal.decisions(g.name, "surfacing"):
        details = json.loads(d["details"] or "{}")
        said[details.get("surfacing_id")] = details
    alerts = journal.alerts(g.name)
    model = g.glider
    surfacings, pairs = [], []
    trusted_before = None
    for k, row in enumerate(rows):
        details = said.get(row.id) or {}
        predicted = details.get("predicted")
        out = {"fix_time": utc_iso(row.fix_time), "lat": round(row.lat, 6), "lon": round(row.lon, 6),
               "rejected": row.rejected, "flying": _flying(details.get("flying")),
               "predicted": None if not predicted else {"lat": round(predicted[0], 6), "lon": round(predicted[1], 6)},
               "miss_m": None if not predicted else round(float(distance_m(row.lat, row.lon, *predicted)), 1),
               "baselines": None, "plan": None, "decision": None, "alerts": []}
        if row.rejected is None:
            if trusted_before is not None:
                a, z = _pair_fix(trusted_before), _pair_fix(row)
                if b.is_pair(a, z):
                    m = b.misses(a, z, model.speed_mps, model.surface_time_s)
                    out["baselines"] = {"straight": _r(m["straight"]), "persistence": _r(m["persistence"])}
                    pairs.append((out["miss_m"], m))
            trusted_before = row
        plan = journal.plan_for_surfacing(row.id)
        if plan is not None:
            out["plan"] = {"id": plan.id, "planner": plan.planner, "sha256": plan.sha256,
                           "waypoints": [[round(x, 6) for x in w] for w in plan.details.get("waypoints", [])],
                           "predicted": None if plan.predicted_lat is None else
                           {"lat": round(plan.predicted_lat, 6), "lon": round(plan.predicted_lon, 6)}}
            # the replay's own folder is named relative to itself: the same logs, the same bytes
            out["decision"] = {"state": plan.state, "reason": plan.reason.replace(workdir.rstrip("/") + "/", "")}
        surfacings.append(out)
    _attach_alerts(surfacings, rows, alerts)
    return {"surfacings": surfacings, "summary": _summary(pairs, alerts, journal.get_state(g.name, "vehicle", None))}


def _flying(f: dict | None) -> dict | None:
    if not f:
        return None
    return {"source": f["source"], "file": f.get("file"), "sent_by": f.get("sent_by"),
            "waypoints": [[round(x, 6) for x in w] for w in f["waypoints"]], "heading_for": f.get("index")}


def _pair_fix(row) -> b.PairFix:
    vx, vy, wlat, wlon = (row.sensor_value(n) for n in ("m_water_vx", "m_water_vy", "c_wpt_lat", "c_wpt_lon"))
    return b.PairFix(row.fix_time.timestamp(), row.lat, row.lon,
                     current=(vx, vy) if vx is not None and vy is not None else None,
                     aim=(wlat, wlon) if wlat is not None and wlon is not None else None)


def _attach_alerts(surfacings: list[dict], rows, alerts: list[dict]) -> None:
    """Each alert goes with the surfacing the engine had last recorded when it raised it."""
    recorded = [(r.recorded_at, i) for i, r in enumerate(rows)]
    for a in alerts:
        when = a["time"]
        at = [i for t, i in recorded if utc_iso(t) <= when]
        target = max(at, key=lambda i: (rows[i].recorded_at, rows[i].id)) if at else 0
        if surfacings:
            surfacings[target]["alerts"].append({"id": a["id"], "kind": a["kind"], "glider": a["glider"],
                                                 "time": a["time"], "state": a["state"], "text": a["text"]})


def _r(x):
    return None if x is None else round(float(x), 1)


def _stats(values) -> dict:
    v = [x for x in values if x is not None]
    return {"median_m": _r(b.quantile(v, 0.5)), "p90_m": _r(b.quantile(v, 0.9))}


def _summary(pairs, alerts, vehicle) -> dict:
    # the same pairs for every figure: those where the engine and every baseline made a prediction
    same = [(miss, m) for miss, m in pairs if miss is not None and None not in (m["straight"], m["persistence"],
                                                                               m["floor"])]
    kinds: dict[str, int] = {}
    for a in alerts:
        if a["state"] == "raised":
            kinds[a["kind"]] = kinds.get(a["kind"], 0) + 1
    engine = _stats(miss for miss, _ in same)
    return {"dive_pairs": len(same), "miss_median_m": engine["median_m"], "miss_p90_m": engine["p90_m"],
            "baselines": {name: _stats(m[name] for _, m in same) for name in ("straight", "persistence", "floor")},
            "alerts": dict(sorted(kinds.items())), "vehicle": vehicle}

