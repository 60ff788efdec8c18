"""The whole loop in simulation: gsim's glider and the real engine on one virtual clock.

The simulated glider writes dialog logs into a dockserver folder and takes goto
files out of `to-glider`; the engine polls that folder through the same
LocalDockserver and LogWatcher it uses in the field. Nothing here talks to the
engine except through those files, so a mission flown here is a mission the
engine really flew.

The clock advances on the engine's poll grid (every `poll_interval_s`); quiet
underwater stretches, where a real engine would poll and find nothing, are
skipped in one step.
"""
from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from engine.config import GeniosConfig
from engine.errors import ConfigError
from engine.utc import from_epoch_s
from engine.geo import LocalFrame, distance_m, distance_to_polyline
from engine.run.loop import Engine
from engine.utc import utc_iso

TRACK_STEP_S = 300.0  # true-track sampling for the station-keeping and cross-track figures


@dataclass
class GliderRun:
    """What one simulated glider did, measured against its mission from the TRUE track."""

    name: str
    mission: str
    surfacings: list[dict]
    uploads: list[dict]
    track: list[tuple[float, float, float]]     # (time_s, lat, lon), every TRACK_STEP_S
    final_distance_m: float | None
    time_to_target_h: float | None
    mean_distance_m: float | None
    cross_track_rms_m: float | None = None
    legs_completed: int | None = None
    warnings: list[str] = field(default_factory=list)
    planner: str = "track"
    dive_errors: dict | None = None   # GliADCIRC's and its forecast's dive-averaged errors (engine.flow.gliadcirc)
    missed_calls: list[str] = field(default_factory=list)   # fix times of surfacings whose call failed (no log)

    def to_json(self) -> dict:
        out = {
            "glider": self.name, "mission": self.mission, "planner": self.planner,
            "surfacings": self.surfacings, "uploads": self.uploads,
            "final_distance_m": _round(self.final_distance_m), "time_to_target_h": _round(self.time_to_target_h, 2),
            "mean_distance_m": _round(self.mean_distance_m), "missed_calls": self.missed_calls,
        }
        if self.mission == "line_control":
            out["cross_track_rms_m"] = _round(self.cross_track_rms_m)
            out["legs_completed"] = self.legs_completed
        if self.dive_errors is not None:
            out["dive_errors"] = self.dive_errors
        return out


def prepare(config: GeniosConfig, workdir: Path, planner: str | None = None) -> GeniosConfig:
    """The same configuration, pointed at a fresh simulated dockserver and state folder (`planner`: every glider's)."""
    if config.simulation is None:
        raise ConfigError(f"{config.path}: no `simulation:` section: nothing to simulate")
    names = {g.name for g in config.simulation.gliders}
    missing = [g.name for g in config.gliders if g.name not in names]
    if missing:
        raise ConfigError(f"{config.path}: simulation.gliders has no entry for {', '.join(missing)}")
    gliders = tuple(
        dataclasses.replace(
            g, dockserver=dataclasses.replace(g.dockserver, path=workdir / "dockserver", sfmc=None),
            mission=dataclasses.replace(g.mission, planner=planner or g.mission.planner),
        )
        for g in config.gliders
    )
    return dataclasses.replace(config, gliders=gliders, state_dir=workdir / "state")


def fly_on_the_virtual_clock(engine, gliders, now: list, start_s: float, end_s: float, poll_s: float, *,
                             max_step_s: float = math.inf, advance=None, on_step=None, last_at_end: bool = True):
    """The simulated gliders and the engine on one virtual clock (`now[0]`, what the engine's clock reads).

    Each step the gliders fly to t (`advance(glider, t0, t)`, else `glider.advance(t)`), then the engine
    runs one cycle; while every glider is underwater with nothing to log the clock skips ahead in whole
    polls (at most `max_step_s`), so days fly in seconds yet no surfacing is polled late. `last_at_end`:
    one last cycle exactly at `end_s`.
    """
    t, last = start_s, start_s
    while t <= end_s:
        now[0] = t
        for g in gliders:
            if advance is None:
                g.advance(t)
            else:
                advance(g, last, t)
        engine.run_once()
        if on_step is not None:
            on_step(t, engine)
        last = t
        quiet_until = min(g.next_event_time_s() for g in gliders)
        step = poll_s if quiet_until <= t + poll_s else math.ceil((quiet_until - t) / poll_s) * poll_s
        step = min(step, max_step_s)
        t = min(t + step, end_s) if last_at_end and t < end_s else t + step


def simulate(config: GeniosConfig, hours: float, workdir: Path, *, planner: str | None = None) -> list[GliderRun]:
    """Fly `hours` of mission with the engine in the loop; returns one GliderRun per glider."""
    from engine.gsim.glider import SimulatedGlider

    cfg = prepare(config, Path(workdir), planner)
    sim = cfg.simulation
    start = sim.start_time_s
    end = start + hours * 3600.0
    gliders = [SimulatedGlider.from_config(sim, g.name, workdir / "dockserver") for g in cfg.gliders]
    # The engine's first cycle must find the folders the glider creates.
    now = [start]
    engine = Engine(cfg, clock=lambda: from_epoch_s(now[0])).open()
    try:
        fly_on_the_virtual_clock(engine, gliders, now, start, end, cfg.poll_interval_s)
        journal = engine.journal
        return [_measure(gc, g, journal, _resampled_track(g, start, end), start, end)
                for gc, g in zip(cfg.gliders, gliders)]
    finally:
        engine.close()


def _measure(gcfg, glider, journal, track, start_s: float, end_s: float) -> GliderRun:
    mission = gcfg.mission
    rows = journal.surfacings(gcfg.name)
    surfacings = []
    for rec in glider.surfacings:
        row = _row_for(rows, rec.time_s, rec.fix_lat, rec.fix_lon)
        surfacings.append({
            "time": utc_iso(from_epoch_s(rec.time_s)), "lat": round(rec.fix_lat, 6), "lon": round(rec.fix_lon, 6),
            "predicted_lat": None if row is None or row.predicted_lat is None else round(row.predicted_lat, 6),
            "predicted_lon": None if row is None or row.predicted_lon is None else round(row.predicted_lon, 6),
            "prediction_error_m": None if row is None or row.predicted_lat is None else round(float(
                distance_m(rec.fix_lat, rec.fix_lon, row.predicted_lat, row.predicted_lon)), 1),
            "water_vx": rec.water_vx, "water_vy": rec.water_vy,
            "to_target_m": round(float(distance_m(rec.fix_lat, rec.fix_lon, *mission.targets[0])), 1),
        })
    uploads = [{"plan_id": d["plan_id"], "time": d["time"]} for d in journal.decisions(gcfg.name, "plan verified")]
    warnings = sorted({w for p in journal.plans(gcfg.name) for w in p.details.get("warnings", [])})

    times = np.array([p[0] for p in track])
    lats = np.array([p[1] for p in track])
    lons = np.array([p[2] for p in track])
    target = mission.targets[0]
    dist = distance_m(lats, lons, target[0], target[1]) if len(track) else np.array([])
    run = GliderRun(
        name=gcfg.name, mission=mission.kind, surfacings=surfacings,
        uploads=uploads, track=track, final_distance_m=None, time_to_target_h=None, mean_distance_m=None,
        warnings=warnings, planner=mission.planner, dive_errors=_dive_errors(gcfg, journal),
        missed_calls=[utc_iso(from_epoch_s(rec.time_s)) for rec in glider.missed_calls],
    )
    if not len(track):
        return run
    if mission.kind == "virtual_mooring":
        run.final_distance_m = float(dist[-1])
        inside = np.nonzero(dist <= mission.radius_m)[0]
        run.time_to_target_h = None if not len(inside) else float((times[inside[0]] - start_s) / 3600.0)
        last_quarter = times >= start_s + 0.75 * (end_s - start_s)
        run.mean_distance_m = float(np.mean(dist[last_quarter])) if last_quarter.any() else None
    else:
        _measure_line(run, mission, times, lats, lons, start_s, end_s)
    return run


def _dive_errors(gcfg, journal) -> dict | None:
    """With the engine on GliADCIRC: its dive-averaged error beside its forecast's, over the whole run."""
    from engine.flow.forecast import current_field
    from engine.flow.gliadcirc import GliADCIRC, dive_errors

    flow = current_field(gcfg.flow)
    if not isinstance(flow, GliADCIRC):
        return None
    return dive_errors(flow.learn(journal, gcfg.name, gcfg.glider), gcfg.coast_angle_deg)


def _measure_line(run: GliderRun, mission, times, lats, lons, start_s: float, end_s: float) -> None:
    """Line control: legs completed (reaching the target it was heading for) and cross-track error."""
    targets = mission.targets
    active, legs, first_arrival = 0, 0, None
    for t, lat, lon in zip(times, lats, lons):
        if float(distance_m(lat, lon, *targets[active])) <= mission.radius_m:
            legs += 1
            first_arrival = t if first_arrival is None else first_arrival
            active = (active + 1) % len(targets)
    run.legs_completed = max(legs - 1, 0)  # the first arrival only reaches the line
    run.time_to_target_h = None if first_arrival is None else float((first_arrival - start_s) / 3600.0)
    frame = LocalFrame(*targets[0])
    px, py = frame.to_xy(lats, lons)
    # Distance from the line, every leg of it (A-B, B-C, ... and back to A), once the glider first reached it.
    cross = distance_to_polyline(px, py, [frame.to_xy(*t) for t in targets], closed=True)
    on_line = times >= (first_arrival if first_arrival is not None else end_s + 1)
    run.cross_track_rms_m = float(np.sqrt(np.mean(cross[on_line] ** 2))) if on_line.any() else None
    last_quarter = times >= start_s + 0.75 * (end_s - start_s)
    run.mean_distance_m = float(np.mean(cross[last_quarter])) if last_quarter.any() else None
    run.final_distance_m = float(cross[-1])


def _resampled_track(glider, start_s: float, end_s: float) -> list[tuple[float, float, float]]:
    """The glider's true path every TRACK_STEP_S, so figures do not depend on the integrator's steps."""
    t, lat, lon = glider.true_track()
    times = np.arange(start_s, end_s + 1e-6, TRACK_STEP_S)
    return list(zip(times.tolist(), np.interp(times, t, lat).tolist(), np.interp(times, t, lon).tolist()))


def _row_for(rows, t_s: float, lat: float, lon: float):
    best = None
    for row in rows:
        if abs(row.fix_time.timestamp() - t_s) <= 10 and abs(row.lat - lat) < 1e-4 and abs(row.lon - lon) < 1e-4:
            best = row
    return best


def _round(x, digits: int = 1):
    return None if x is None else round(x, digits)


def timed_simulation(config: GeniosConfig, hours: float, workdir: Path, *, planner: str | None = None):
    t0 = time.perf_counter()
    runs = simulate(config, hours, workdir, planner=planner)
    return runs, time.perf_counter() - t0
