"""The engine cycle for one glider: poll, record, plan, check, confirm, gate, act.

    poll logs -> surfacings -> journal -> plan (tracking) -> goto text
        -> parse back + safety rules -> journal (proposed | refused)
    archive/ and the logs -> delivered
    every open plan -> the gate (engine.checks.gate) -> upload | hold | withdraw | withhold | ...

Every step writes the journal before it acts on the world, so a crash at any
point is repaired by the next cycle: a surfacing without a plan gets one, a plan
left `uploading` is found in to-glider (or archive/) or uploaded again, and a plan
that reached `verified` is never uploaded again.
"""
from __future__ import annotations

import dataclasses
import hashlib
import json
import logging
import math
import os
import sqlite3
from dataclasses import dataclass, field
from datetime import datetime, timedelta, timezone
from pathlib import Path
from typing import Callable

import numpy as np

from engine.run import flying
from engine.checks import arrival, forecast_trust
from engine.checks import gate
from engine.journal import outage
from engine.checks import plausibility
from engine.config import GliderConfig
from engine.dockserver.base import Dockserver, DockserverError, UploadVerifyError, parse_archive_name
from engine.dockserver.dryrun import DryRunDockserver
from engine.dockserver.watch import LogWatcher
from engine.flow.base import FlowStatus
from engine.flow.forecast import current_field, fetch_state, forecast_at, forecast_facts, forecast_of
from engine.flow.gliadcirc import GliADCIRC
from engine.journal.heartbeat import heartbeat_path, write_heartbeat
from engine.run.lease import LeaseConflict, Lease
from engine.journal.outage import Outages
from engine.geo import LocalFrame, distance_m
from engine.glider import vehicle
from engine.glider.goto_list import WaypointListError
from engine.gplan.next_fix import NextFix, predict_next_fix
from engine.checks.safety import check_goto_text
from engine.slocum.dialog import surfacing_to_json
from engine.slocum.dialog_loads import goto_loaded_to_json, transfer_to_json
from engine.slocum.goto import GOTO_FILE_NAME, format_goto, make_goto
from engine.slocum.surfacing import Surfacing
from engine.journal.store import Journal, JournalError, PlanRow, SurfacingRow
from engine.utc import parse_utc, utc_iso

log = logging.getLogger("genios.engine")

RECENT_FIXES = 20   # how far back the fix just before a new one is looked for (a re-anchoring's other half)

@dataclass
class CycleReport:
    glider: str
    new_surfacings: list[SurfacingRow] = field(default_factory=list)
    plans: list[PlanRow] = field(default_factory=list)
    uploads: list[PlanRow] = field(default_factory=list)
    withdrawn: list[PlanRow] = field(default_factory=list)
    delivered: list[PlanRow] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    error: str | None = None


class GliderCycle:
    """Owns one glider's cycle. Everything with a side effect is passed in.

    `connect` builds the glider's dockserver backend; it is called inside the cycle,
    lazily, and again after a dockserver failure, so a dockserver that is missing at
    start-up (or goes away) makes this glider degraded without stopping the engine.
    """

    def __init__(
        self, cfg: GliderConfig, journal: Journal, connect: Callable[[], Dockserver], *,
        clock: Callable[[], datetime], horizon_h: float, state_dir: Path, poll_interval_s: float = 10.0,
    ):
        self.cfg = cfg
        self.name = cfg.name
        self.journal = journal
        self._connect = connect
        self.dockserver: Dockserver | None = None
        self.clock = clock
        self.horizon_s = horizon_h * 3600.0
        self.dry_run_dir = Path(state_dir) / "dry-run" / cfg.name
        self.heartbeat_file = heartbeat_path(state_dir, cfg.name)
        # A lease not refreshed for this long is an engine that died (it refreshes every third of it).
        self.lease = Lease(journal.id, Path(state_dir).resolve(), ttl_s=max(6 * poll_interval_s, 120.0))
        self.watcher: LogWatcher | None = None
        self.outages = Outages(journal, cfg.name)
        self._log_states_written: dict[str, tuple] = {}
        self._held: set[int] = set()
        self._kept_targets: set[tuple] = set()      # targets kept station at (GliderCycle._kept): once, for good
        self._forecast_refusals: set[str] = set()   # "surfacing id, forecast" already journaled
        self._unrecorded = False     # log bytes read but their surfacings not yet in the journal
        self._impossible_stamps: set[str] = set()   # archive/ names stamped in the future, said once
        self._predicted_at: tuple | None = None     # (latest surfacing, last decision) the prediction was made at
        if journal.mode(self.name) is None:
            journal.set_mode(self.name, cfg.mode, clock(), by="config", reason=f"initial mode {cfg.mode} from the configuration")

    @property
    def mode(self) -> str:
        return self.journal.mode(self.name) or self.cfg.mode

    def close(self, *, release: bool = False) -> None:
        """Drop the dockserver connection; `release` also gives up the lease (a clean stop)."""
        if self.dockserver is not None:
            try:
                if release:
                    self.lease.release(self.dockserver)
            except DockserverError:
                pass
            finally:
                try:
                    self.dockserver.close()
                finally:
                    self.dockserver = None

    # --- the cycle ---------------------------------------------------------------------

    def cycle(self) -> CycleReport:
        """One poll of this glider, never raising: a failure is reported, journaled once and retried."""
        report = CycleReport(self.name)
        now = self.clock()
        kind = None
        try:
            self.journal.check_still_there()
            ds = self._connected()
            mode = self.mode
            update = self.watcher.poll()
            self._unrecorded = True
            for w in update.warnings:
                report.warnings.append(str(w))
                log.warning("%s: %s", self.name, w)
            # The journal is the commit point: the poll's surfacings and the log-file states that
            # say they were read go in together, or not at all (and are read again next cycle).
            with self.journal.transaction():
                for s in update.surfacings:
                    self._record_surfacing(s, report)
                self._record_loads(update, now)
                self._remember_log_files()
            self._unrecorded = False
            self._plan_latest(report)
            self._confirm_delivery(ds, report, sent=[f.name for f in update.files_sent])
            if mode != "dry_run":   # only an engine that may write holds the glider's lease (a dry run never writes)
                self.lease.hold(ds, now)
            conflict = self._gate(ds, report, mode)
            self._predict_next()
            for m in update.mafiles_reread:
                self.journal.record_decision(now, self.name, "mafiles re-read",
                                             f"the glider re-read its mafiles ({m.log_file}:{m.line})")
            if conflict:
                kind, report.error = outage.CONFLICT, conflict
        except LeaseConflict as exc:
            kind, report.error = outage.CONFLICT, str(exc)
        except DockserverError as exc:
            kind, report.error = outage.DOCKSERVER, str(exc)
            self.close()   # a backend that failed is rebuilt next cycle, never reused
        except JournalError as exc:
            kind, report.error = outage.JOURNAL, str(exc)
        except sqlite3.Error as exc:
            kind, report.error = outage.JOURNAL, f"cannot write the journal {self.journal.path}: {exc}"
        except Exception as exc:  # a bug must not stop an unattended engine catching surfacings
            kind, report.error = outage.INTERNAL, f"internal error: {type(exc).__name__}: {exc}"
            log.debug("%s: %s", self.name, report.error, exc_info=True)
        if self._unrecorded:   # read but not recorded: forget the reading, so nothing is lost
            self.watcher, self._unrecorded = None, False
            self._log_states_written.clear()
        self._settle(kind, report.error, now)
        return report

    def _settle(self, kind: str | None, error: str | None, now: datetime) -> None:
        """Outage bookkeeping and the heartbeat file; never raises (this runs when things are failing)."""
        try:
            if kind is None:
                self.outages.cleared(self.clock())
            else:
                self.outages.failed(kind, error, now)
        except Exception:  # noqa: BLE001
            log.debug("%s: outage bookkeeping failed", self.name, exc_info=True)
        # wall_time beside the engine's clock: a simulation's clock is not the wall's, and status
        # tells a stalled engine by the wall.
        write_heartbeat(self.heartbeat_file, {"glider": self.name, "time": utc_iso(self.clock()), "pid": os.getpid(),
                                        "error": error, "outage": self.outages.current,
                                        "forecast": self._forecast_beat(),
                                        "wall_time": utc_iso(datetime.now(timezone.utc))})

    def _forecast_beat(self) -> dict | None:
        """The forecast the next plan would be made on, and its fetch, for the heartbeat: the `engine` alert calls a
        pilot once the gate would refuse it, between surfacings too. None when plans use no forecast read from files
        (the naive planner, an analytic field). Never raises (this runs when things are failing)."""
        if self.cfg.mission.planner == "naive":
            return None
        try:
            facts = forecast_facts(self.cfg.flow)     # a watched folder: its newest cycle, looked at now
            if facts is None:
                return None
            issued, until = facts["issued"], facts["valid_until"]
            return {"source": facts["source"], "issued": utc_iso(issued) if issued is not None else None,
                    "valid_until": utc_iso(until) if until is not None else None, "fetch": fetch_state(self.cfg.flow)}
        except Exception:  # noqa: BLE001
            log.debug("%s: cannot describe the forecast for the heartbeat", self.name, exc_info=True)
            return None

    def _connected(self) -> Dockserver:
        if self.dockserver is None:
            self.dockserver = self._connect()
        if self.watcher is None:
            self.watcher = LogWatcher(self.dockserver, skip=self._already_read, now=self.clock)
        else:
            self.watcher.dockserver = self.dockserver   # after a reconnect what was read so far still stands
        return self.dockserver

    # --- surfacings --------------------------------------------------------------------

    def _already_read(self, remote) -> bool:
        return self.journal.log_file_complete(self.name, remote.name, remote.identity, remote.size, remote.mtime)

    def _remember_log_files(self) -> None:
        """Logs older than the newest are closed connections: a restart need not read them again.

        The newest may still be mid-dialog, so it is always read again after a restart.
        """
        states = self.watcher.file_states()
        newest = max(states, default=None)
        for name, (identity, consumed, mtime) in states.items():
            row = (identity, consumed, mtime, name != newest)
            if self._log_states_written.get(name) != row:  # one fsync'd write per change, not per poll
                self.journal.record_log_file(self.name, name, identity, consumed, complete=row[3], mtime=mtime)
                self._log_states_written[name] = row

    def _record_surfacing(self, s: Surfacing, report: CycleReport) -> None:
        now = self.clock()
        verdict = plausibility.FixVerdict()
        if self.journal.find_surfacing(self.name, s.fix_time, s.lat, s.lon) is None:   # judged once, when new
            rejected = plausibility.vehicle_problem(s.vehicle, self.name)
            if rejected is not None:
                verdict = plausibility.FixVerdict(rejected, plausibility.VEHICLE)
            else:
                rejected = gate.fix_problem(s.fix_time, now, self.cfg.safety.max_fix_age_h * 3600.0)
                if rejected is None:
                    verdict = self._judge_fix(s)
                    rejected = verdict.problem
        else:
            rejected = None   # known: its row keeps the verdict it had
        row, is_new = self.journal.record_surfacing(
            self.name, s.fix_time, s.lat, s.lon, s.log_file, surfacing_to_json(s), now, rejected=rejected,
        )
        if not is_new:
            return
        report.new_surfacings.append(row)
        if verdict.check != plausibility.VEHICLE:
            self._doubt("vehicle", None, now)
        if row.rejected:
            log.warning("%s: surfacing at %.5f %.5f (%s:%d): %s", self.name, s.lat, s.lon, s.log_file, s.line,
                        row.rejected)
            self.journal.record_decision(now, self.name, "fix rejected", row.rejected, surfacing_id=row.id,
                                         **({"check": verdict.check} if verdict.check else {}))
            if verdict.check is not None:
                # another vehicle's, or a position the glider cannot be at: neither its current estimate
                # nor a prediction miss is this glider's
                self._doubt("vehicle" if verdict.check == plausibility.VEHICLE else "fix", str(row.id), now,
                            row.rejected)
                return
            if s.fix_time > now:
                return   # its time is wrong: neither its current estimate nor a prediction miss can be trusted
        else:
            self._doubt("fix", None, now)
            if verdict.note:
                log.warning("%s: %s", self.name, verdict.note)
                self.journal.record_decision(now, self.name, "fix re-anchored", verdict.note, surfacing_id=row.id)
        current = s.depth_averaged_current
        if current is not None:
            self.journal.record_flow_estimate(self.name, row.id, "glider", s.fix_time, s.lat, s.lon, *current)
        if row.rejected:
            return
        offset, miss = "", None
        predicted = self._prediction_for(row)
        if predicted is not None:
            (plat, plon), made = predicted
            self.journal.set_surfacing_prediction(row.id, plat, plon, made.get("plan_id"))
            miss = float(distance_m(s.lat, s.lon, plat, plon))
            offset = f", {miss:.0f} m from where the engine predicted it ({made['flying']['source']})"
            self._check_arrival(row, made, now)
        target = self._target()
        to_target = float(distance_m(s.lat, s.lon, *target))
        message = (f"surfacing at {s.lat:.5f} {s.lon:.5f} (fix {utc_iso(s.fix_time)}), "
                   f"{to_target / 1000:.2f} km from target {self._target_index() + 1}{offset}")
        log.info("%s: %s", self.name, message)
        said = {}
        if predicted is not None:
            said = {"miss_m": round(miss, 1), "predicted": [plat, plon],
                    **{k: made.get(k) for k in ("flying", "speed_mps", "current_mps", "heading_bias_deg",
                                                 "overrun_speed_fraction")}}
            said.update(_dive_against_model(made, self.journal.surfacing(made["surfacing_id"]), row, (plat, plon)))
            if made.get("naive"):
                nlat, nlon = NextFix.from_json(made["naive"]).at(row.fix_time.timestamp())
                said["naive_miss_m"] = round(float(distance_m(s.lat, s.lon, nlat, nlon)), 1)
        self.journal.record_decision(now, self.name, "surfacing", message, surfacing_id=row.id, **said)
        if miss is not None and self.cfg.mission.planner != "naive":   # naive predicts in still water: no forecast
            self._judge_forecast(row, now)

    def _check_arrival(self, row: SurfacingRow, made: dict, now: datetime) -> None:
        """Line control on GENIoS's plans: the target the plan flown into this fix counted as reached on the dive,
        unless the fixes say the glider never came within its radius (engine.checks.arrival): then it is the
        active target again. Naive's plans are left as they are (the baseline: a pilot pointing at the target)."""
        mission = self.cfg.mission
        if mission.kind != "line_control" or mission.planner == "naive" or not made.get("plan_id"):
            return
        plan = self.journal.plan(made["plan_id"])
        legs = (plan.details or {}).get("legs") or []
        if not legs or legs[0].get("target_index") is None:
            return
        passed = int(legs[0]["target_index"])
        if passed == plan.target_index or self._target_index() != plan.target_index:
            return      # the plan counted nothing reached on its first dive, or the engine has moved on since
        start = self.journal.surfacing(made["surfacing_id"])
        waypoints = (plan.details or {}).get("waypoints") or []
        before, after = start.depth_averaged_current, row.depth_averaged_current
        if not waypoints or after is None or None in after or not made.get("speed_mps"):
            return      # nothing to rebuild the dive from: the plan's word stands
        target = mission.targets[passed % len(mission.targets)]
        closest = arrival.closest_approach_m(
            (start.lat, start.lon, start.fix_time.timestamp()), (row.lat, row.lon, row.fix_time.timestamp()),
            tuple(waypoints[0]), before if before is not None and None not in before else (0.0, 0.0), after,
            float(made["speed_mps"]), float(made.get("surface_s") or 0.0), target)
        if closest <= mission.radius_m:
            return
        reason = (f"target {passed + 1} not reached: by the glider's fixes its dive passed {closest:.0f} m from it "
                  f"(radius {mission.radius_m:g} m), not through it as plan {plan.id} predicted; heading for it again")
        log.warning("%s: %s", self.name, reason)
        self.journal.set_state(self.name, "target_index", passed)
        self.journal.record_decision(now, self.name, arrival.NOT_REACHED, reason, plan.id, surfacing_id=row.id,
                                     closest_m=round(closest, 1))

    def _judge_fix(self, s: Surfacing) -> plausibility.FixVerdict:
        """The plausibility stage's word on a new fix of this glider, against the fixes the journal holds."""
        trusted = self.journal.last_surfacing(self.name)
        previous = None
        for row in reversed(self.journal.surfacings(self.name, limit=RECENT_FIXES)):
            if row.fix_time < s.fix_time and plausibility.vehicle_problem(row.data.get("vehicle"), self.name) is None:
                previous = row if row.rejected else None   # the fix just before: doubted, it may confirm this one
                break
        return plausibility.judge_fix(plausibility.Fix(s.fix_time, s.lat, s.lon),
                                      trusted=_fix_of(trusted), previous=_fix_of(previous),
                                      limits=plausibility.limits_of(self.cfg, self._strongest_current(trusted)))

    def _strongest_current(self, trusted: SurfacingRow | None) -> float:
        """The strongest current the glider has reported, or the forecast gives at its last trusted fix (m/s)."""
        speeds = [math.hypot(e["u_mps"], e["v_mps"]) for e in self.journal.flow_estimates(self.name, "glider")]
        if trusted is not None:
            try:
                s = current_field(self.cfg.flow).velocity(trusted.lat, trusted.lon, trusted.fix_time.timestamp())
                if int(np.ravel(s.status)[0]) == FlowStatus.OK:
                    speeds.append(math.hypot(float(np.ravel(s.u)[0]), float(np.ravel(s.v)[0])))
            except Exception:  # noqa: BLE001 - a forecast that cannot be read says nothing of the currents
                log.debug("%s: no forecast value at the last trusted fix", self.name, exc_info=True)
        return max((v for v in speeds if math.isfinite(v)), default=0.0)

    def _doubt(self, what: str, event: str | None, now: datetime, text: str | None = None) -> None:
        """Open (`event` given) or close one of the glider's doubts: "vehicle", "fix", "forecast".

        The journal state `doubts` is what the `implausible` alerts read (engine.alerts.facts):
        one open doubt per kind, its event telling a new occurrence from the same one.
        """
        doubts = dict(self.journal.get_state(self.name, "doubts", None) or {})
        if event is None:
            if doubts.pop(what, None) is None:
                return
        elif (doubts.get(what) or {}).get("event") == event:
            return
        else:
            doubts[what] = {"event": event, "text": text, "since": utc_iso(now)}
        self.journal.set_state(self.name, "doubts", doubts)

    # --- predicted vs actual: the forecast's trust (engine.checks.forecast_trust) ----------------

    def _trust(self) -> dict:
        return self.journal.get_state(self.name, "forecast_trust", None) or {"state": forecast_trust.TRUSTED}

    def _judge_forecast(self, row: SurfacingRow, now: datetime) -> None:
        """After a surfacing with a miss: say so when misses stay large; switch the trust (journaled) when due."""
        rules = self.cfg.trust or forecast_trust.TrustRules()
        pairs = forecast_trust.recent_pairs(self.journal, self.name, rules.misses)
        misses = [f for f, _ in pairs]
        before = self._trust()
        verdict = forecast_trust.judge(misses, before["state"], rules, autonomous=self.mode == "autonomous",
                                       naive_misses=[n for _, n in pairs])
        after = {**before, "large": verdict.line is not None}
        if verdict.line:
            log.warning("%s: %s", self.name, verdict.line)
            if not before.get("large") and not verdict.changed:   # said once per spell of large misses
                self.journal.record_decision(now, self.name, "predictions missed", verdict.line,
                                             surfacing_id=row.id, mean_m=round(verdict.mean_m, 1))
        if verdict.changed:
            said = forecast_trust.miss_line(misses[-rules.misses:])
            if verdict.naive_mean_m is not None:
                said += f" ({verdict.naive_mean_m / 1000:.1f} km predicted on the glider's own current)"
            if verdict.state == forecast_trust.DISTRUSTED:
                kind, reason = "forecast distrusted", f"{forecast_trust.STEERING_AS_NAIVE}: {said}"
            elif self.mode != "autonomous" or not rules.enabled:
                kind, reason = "forecast trusted", f"mode {self.mode}: steering on the forecast (the pilot decides)"
            else:
                kind, reason = "forecast trusted", f"{forecast_trust.TRUSTED_AGAIN}: {said}"
            (log.warning if verdict.state == forecast_trust.DISTRUSTED else log.info)("%s: %s", self.name, reason)
            self.journal.record_decision(now, self.name, kind, reason, surfacing_id=row.id,
                                         mean_m=round(verdict.mean_m, 1),
                                         **({} if verdict.naive_mean_m is None else
                                            {"naive_mean_m": round(verdict.naive_mean_m, 1)}))
            after.update(state=verdict.state, since=utc_iso(now), reason=reason)
        if after != before:
            self.journal.set_state(self.name, "forecast_trust", after)

    # --- what the glider flies, the vehicle, and where it will surface (engine.run.flying, engine.glider.vehicle) --

    def _record_loads(self, update, now: datetime) -> None:
        """The lists the glider echoed reading and the files SFMC sent, each journaled once beside its surfacing."""
        if not update.goto_loaded and not update.transfers:
            return       # most polls bring neither: the history is not read (it grows all deployment)
        known = {(d["log_file"], d["line"], d["complete"]) for d in (
            json.loads(r["details"] or "{}") for r in self.journal.decisions(self.name, "goto loaded"))}
        for g in update.goto_loaded:
            row = self._row_of(g.fix)
            if row is None or (g.log_file, g.line, g.complete) in known:
                continue
            details = {**goto_loaded_to_json(g), "fix": None}
            state = "" if g.complete else f" (incomplete: {'; '.join(g.problems)})"
            self.journal.record_decision(now, self.name, "goto loaded", (
                f"the glider read {g.file_name or 'a goto list'} after the fix at {utc_iso(row.fix_time)}: "
                f"{len(g.waypoints)} waypoints, heading for #{g.initial_wpt}{state} ({g.log_file}:{g.line})"),
                surfacing_id=row.id, **details)
        sent = {(d["log_file"], d["line"]) for d in (
            json.loads(r["details"] or "{}") for r in self.journal.decisions(self.name, "file sent"))}
        for t in update.transfers:
            row = self._row_of(t.fix)
            if (t.log_file, t.line) in sent:
                continue
            self.journal.record_decision(now, self.name, "file sent", (
                f"the dockserver sent {t.name} ({t.status or 'status unread'}"
                + (f", archived as {t.archived_as}" if t.archived_as else "") + f") ({t.log_file}:{t.line})"),
                surfacing_id=None if row is None else row.id, **{**transfer_to_json(t), "fix": None})

    def _row_of(self, fix) -> SurfacingRow | None:
        return None if fix is None else self.journal.find_surfacing(self.name, fix.fix_time, fix.lat, fix.lon)

    def _vehicle(self) -> vehicle.VehicleEstimate:
        """The vehicle as learned from the glider's trusted fixes; the configured model until enough dives."""
        g = self.cfg.glider
        against = {}
        for d in self.journal.decisions(self.name, "surfacing"):
            details = json.loads(d["details"] or "{}")
            against[details.get("surfacing_id")] = details
        fixes = [_learner_fix(r, against.get(r.id) or {}) for r in self.journal.surfacings(self.name, rejected=False)]
        return vehicle.learn(fixes, prior_speed_mps=g.speed_mps, prior_interval_s=g.surfacing_interval_s
                             + g.surface_time_s, prior_surface_s=g.surface_time_s)

    def _model(self, estimate: vehicle.VehicleEstimate | None = None):
        """The glider model planning and prediction fly: the configured one, with what was learned."""
        return (estimate or self._vehicle()).model(self.cfg.glider)

    def _flying(self, latest: SurfacingRow, before: flying.Flying | None) -> flying.Flying | None:
        """What the glider flies on the dive after `latest`; `before`: what it flew into it."""
        loads = [json.loads(d["details"] or "{}") for d in self.journal.decisions(self.name, "goto loaded")]
        echo = next((d for d in reversed(loads) if d.get("surfacing_id") == latest.id and d.get("complete")), None)
        sent = [json.loads(d["details"] or "{}") for d in self.journal.decisions(self.name, "file sent")]
        lat, lon = latest.sensor_value("c_wpt_lat"), latest.sensor_value("c_wpt_lon")
        return flying.resolve(surfacing_id=latest.id, echo=echo, plan=self.journal.plan_for_surfacing(latest.id),
                              before=before, c_wpt=(lat, lon) if lat is not None and lon is not None else None,
                              plans=self.journal.plans(self.name),
                              transfers=[t for t in sent if t.get("log_file") == latest.log_file],
                              radius_m=self.cfg.glider.waypoint_radius_m)

    def _predict_next(self) -> None:
        """Where the glider will surface next, flying what it flies: kept until the next fix measures it.

        The journal state `flying` holds what it flies after the latest surfacing (`now`) and what
        it flew into it (`before`): a list goes on from one dive to the next unless it loads another.
        """
        latest = self.journal.last_surfacing(self.name)
        if latest is None:
            return
        news = (latest.id, self.journal.last_decision_id())   # nothing new in the journal: nothing to redo
        if news == self._predicted_at:
            return
        self._predicted_at = news
        kept = self.journal.get_state(self.name, "flying", None) or {}
        if kept.get("now") and kept["now"].get("surfacing_id") != latest.id:
            kept = {"before": kept["now"]}
        now_flying = self._flying(latest, flying.Flying.from_json(kept["before"]) if kept.get("before") else None)
        if now_flying is None:
            return
        estimate = self._vehicle()
        model = self._model(estimate)
        if kept.get("now") != now_flying.to_json():
            self.journal.set_state(self.name, "flying", {**kept, "now": now_flying.to_json()})
        if self.journal.get_state(self.name, "vehicle", None) != estimate.to_json():
            self.journal.set_state(self.name, "vehicle", estimate.to_json())
        try:
            wlist = now_flying.waypoint_list()
        except WaypointListError as exc:
            log.warning("%s: cannot predict the next fix: %s", self.name, exc)
            return
        # what the prediction is flown from: the same list learned another way (a plan assumed taken, then
        # its echo read) is the same prediction, said to come from what is now known
        key = _sha(json.dumps([latest.id, dataclasses.asdict(wlist), estimate.to_json(), model.__dict__],
                              sort_keys=True, default=str).encode())
        made = self.journal.get_state(self.name, "prediction", None)
        if made and made.get("key") == key:
            if made.get("flying") != now_flying.to_json():
                self.journal.set_state(self.name, "prediction", {
                    **made, "plan_id": now_flying.plan_id, "flying": now_flying.to_json()})
            return
        flow = self._learned(current_field(self.cfg.flow))
        if self._forecast_problem(flow, latest) is not None:
            return      # never a prediction on a forecast the gate would not plan on: its misses would mislead
        current = latest.depth_averaged_current
        flown = _with_compass(model, flow)
        nxt = predict_next_fix((latest.lat, latest.lon), latest.fix_time.timestamp(), wlist, flown, flow, current)
        # the same list predicted on what naive steers by: its miss says whether the forecast beats no forecast
        # (its belief, the glider's own estimate, already holds the glider's compass error)
        belief = forecast_trust.naive_belief(current)
        naive = None if belief is None else predict_next_fix(
            (latest.lat, latest.lon), latest.fix_time.timestamp(), wlist, model, belief, current)
        here = flow.velocity(latest.lat, latest.lon, latest.fix_time.timestamp()) if flow is not None else None
        u, v = (math.nan, math.nan) if here is None else (float(np.ravel(here.u)[0]), float(np.ravel(here.v)[0]))
        self.journal.set_state(self.name, "prediction", {
            "key": key, "surfacing_id": latest.id, "plan_id": now_flying.plan_id, "flying": now_flying.to_json(),
            "speed_mps": model.speed_mps, "surface_s": model.surface_time_s, "heading_bias_deg": flown.heading_bias_deg,
            "overrun_speed_fraction": model.overrun_speed_fraction,
            "current_mps": [round(u, 4), round(v, 4)] if math.isfinite(u) and math.isfinite(v) else None,
            **nxt.to_json(), "naive": None if naive is None else naive.to_json()})

    def _prediction_for(self, row: SurfacingRow):
        """((lat, lon) predicted at this fix's time, the prediction), when one was made at the fix just before."""
        made = self.journal.get_state(self.name, "prediction", None)
        if not made:
            return None
        earlier = [r for r in self.journal.surfacings(self.name, limit=RECENT_FIXES, rejected=False)
                   if r.fix_time < row.fix_time]
        if not earlier or earlier[-1].id != made.get("surfacing_id"):
            return None
        expected_s = made["surfacing"][0] - earlier[-1].fix_time.timestamp()
        if row.fix_time.timestamp() - earlier[-1].fix_time.timestamp() > vehicle.LONGEST_DIVE * expected_s:
            return None     # it surfaced unheard in between (a failed call): no forecast error to measure
        return NextFix.from_json(made).at(row.fix_time.timestamp()), made

    # --- planning ----------------------------------------------------------------------

    def _target_index(self) -> int:
        return int(self.journal.get_state(self.name, "target_index", 0))

    def _target(self) -> tuple[float, float]:
        targets = self.cfg.mission.targets
        return targets[self._target_index() % len(targets)]

    def _plan_latest(self, report: CycleReport) -> None:
        """Plan once for the newest surfacing; older ones caught up after downtime are history.

        The plan is recorded `proposed` (or `refused` when its parsed-back text fails the
        safety check); what then happens to it is the gate's decision.
        """
        latest = self.journal.last_surfacing(self.name)
        if latest is None or self.journal.plan_for_surfacing(latest.id) is not None:
            return
        now = self.clock()
        flow = self._learned(current_field(self.cfg.flow))   # a forecast folder's newest cycle, or the field
        if self._forecast_refused(flow, latest, now):
            return
        plan = self._make_plan(latest, flow)
        # The planner says whether the list loops (a station point) or is flown once.
        goto = make_goto(
            plan.waypoints, num_legs_to_run=plan.num_legs_to_run, initial_wpt=0,
            list_when_wpt_dist_m=self.cfg.glider.waypoint_radius_m,
            comment=f"GENIoS {plan.planner} plan for {self.name}, surfacing {utc_iso(latest.fix_time)}",
            written_at=now,
        )
        text = format_goto(goto)
        sha = hashlib.sha256(text.encode()).hexdigest()
        problems = self._judge(text, latest)
        if problems:
            state, reason = "refused", "refused by the safety check: " + "; ".join(problems)
        else:
            state, reason = "proposed", f"passed the safety check ({len(plan.waypoints)} waypoints)"
            if plan.planner == "naive" != self.cfg.mission.planner and plan.choice is None:
                reason += f"; {forecast_trust.STEERING_AS_NAIVE}"   # not the A* choice picking naive as fastest
        row = self.journal.record_plan(
            self.name, latest.id, created_at=now, planner=plan.planner, sha256=sha, goto_text=text,
            state=state, reason=reason, target_index=plan.target_index, predicted=_predicted(plan),
            details={**_plan_details(plan), **_forecast_details(flow, latest),
                     "forecast_trust": self._trust()["state"], **self._station_at(plan)},
        )
        if plan.choice is not None:
            self.journal.record_decision(now, self.name, "planner choice", plan.choice.reason, row.id,
                                         chosen=plan.choice.chosen)
            log.info("%s: plan %d: %s", self.name, row.id, plan.choice.reason)
        for warning in plan.warnings:
            log.warning("%s: plan %d: %s", self.name, row.id, warning)
        (log.error if problems else log.info)("%s: plan %d (%s, %d waypoints) %s", self.name, row.id,
                                              plan.planner, len(plan.waypoints), reason)
        report.plans.append(row)

    def _learned(self, flow):
        """A GliADCIRC forecast learns from every glider estimate the journal holds, before each plan."""
        return flow.learn(self.journal, self.name, self.cfg.glider) if isinstance(flow, GliADCIRC) else flow

    def _forecast_refused(self, flow, latest: SurfacingRow, now: datetime) -> bool:
        """The gate's word on the forecast a plan would use; refusals journaled once per surfacing.

        Only forecasts read from files have a life (analytic fields have none); the
        naive planner ignores the flow, so it never waits for a forecast.
        """
        facts = forecast_facts(flow)
        if self.cfg.mission.planner == "naive" or facts is None:
            return False
        why = gate.forecast_problem(**facts, now=now, max_forecast_age_s=self.cfg.safety.max_forecast_age_h * 3600.0)
        doubted = None
        if why is None:   # a forecast the gate lets through: its value at the glider must be a current
            why = doubted = forecast_doubt(flow, latest, now, self.cfg.safety)
        self._doubt("forecast", f"{facts['source']} {facts['issued']}" if doubted else None, now, doubted)
        if why is None:
            return False
        # said once per surfacing and forecast, across restarts too (not per reason: the age grows each poll)
        which = f"{latest.id} {facts['source']} {facts['issued']}"
        if which not in self._forecast_refusals:
            self._forecast_refusals.add(which)
            if not any(json.loads(d["details"] or "{}").get("which") == which
                       for d in self.journal.decisions(self.name, "forecast refused")):
                self.journal.record_decision(now, self.name, "forecast refused", why, surfacing_id=latest.id,
                                             which=which)
                log.warning("%s: %s", self.name, why)
        return True

    def _forecast_problem(self, flow, latest: SurfacingRow) -> str | None:
        """The gate's and the plausibility stage's word on a forecast read from files (None: usable, or analytic)."""
        facts = forecast_facts(flow)
        if facts is None:
            return None
        now = self.clock()
        return (gate.forecast_problem(**facts, now=now, max_forecast_age_s=self.cfg.safety.max_forecast_age_h * 3600.0)
                or forecast_doubt(flow, latest, now, self.cfg.safety))

    def _make_plan(self, s: SurfacingRow, flow=None):
        import engine.gplan.naive as naive
        import engine.gplan.tracking as tracking

        fix, t = (s.lat, s.lon), s.fix_time.timestamp()
        index = self._target_index()
        current = s.depth_averaged_current
        model = self._model()
        if self.cfg.mission.planner == "naive":
            return naive.plan_naive(fix, t, self.cfg.mission, index, model, horizon_s=self.horizon_s,
                                    glider_current=current, rules=self.cfg.safety)
        flow = flow if flow is not None else self.cfg.flow
        model = _with_compass(model, flow)
        if self.mode == "autonomous" and self._trust()["state"] == forecast_trust.DISTRUSTED:
            # steering as naive: nothing of the forecast (its misses keep measuring it, engine.run.flying)
            return naive.plan_naive(fix, t, self.cfg.mission, index, model, horizon_s=self.horizon_s,
                                    flow=flow, glider_current=current, rules=self.cfg.safety)
        if self.cfg.mission.planner == "astar":
            from engine.gplan.choice import plan_fastest

            # the route, or a baseline its own prediction says arrives sooner (engine.gplan.choice)
            return plan_fastest(fix, t, self.cfg.mission, index, model, flow, self.horizon_s, current,
                                rules=self.cfg.safety, previous_route=self._last_route(index))
        mooring = self.cfg.mission.kind == "virtual_mooring"
        trust = self.cfg.trust or forecast_trust.TrustRules()
        if trust.enabled:
            from engine.gplan.choice import plan_transit

            # a mooring's transit, or naive's when its own prediction says naive gets there sooner; a line's
            # first dive naive's, before the glider has an estimate (engine.gplan.choice); with the trust
            # switch off the engine never steers as naive on its own
            if mooring:
                measured = self.mode != "autonomous" or forecast_trust.measured(
                    forecast_trust.recent_pairs(self.journal, self.name, trust.misses), trust)
            else:
                measured = self.mode != "autonomous" or forecast_trust.naive_belief(current) is not None
            return plan_transit(fix, t, self.cfg.mission, index, model, flow, self.horizon_s, current,
                                rules=self.cfg.safety, getting_there=mooring and not self._kept(index),
                                forecast_measured=measured)
        return tracking.plan_genios(fix, t, self.cfg.mission, index, model, flow,
                                    horizon_s=self.horizon_s, glider_current=current, rules=self.cfg.safety,
                                    getting_there=mooring and not self._kept(index))

    def _station_at(self, plan) -> dict:
        """A mooring's station-keeping plan (the tracker's looped list) names its target: `_kept` reads it."""
        if self.cfg.mission.kind != "virtual_mooring" or plan.planner != "track" or plan.num_legs_to_run != -1:
            return {}
        return {"station_at": [round(c, 6) for c in self.cfg.mission.targets[plan.target_index]]}

    def _kept(self, index: int) -> bool:
        """Has the glider been keeping station at this target: has it taken a station-keeping plan for it?

        Once it has, it always has: remembered, so a week on station does not read every plan at every plan."""
        target = [round(c, 6) for c in self.cfg.mission.targets[index]]
        if tuple(target) not in self._kept_targets and any(
                p.details.get("station_at") == target for p in self.journal.plans(self.name, ("delivered",))):
            self._kept_targets.add(tuple(target))
        return tuple(target) in self._kept_targets

    def _last_route(self, index: int):
        """The route the last plan found to target `index` ((lat, lon, POSIX s) points), or None.

        A plan from the next fix refines it too (`engine.gplan.astar._optimise_headings`): from
        there its own grid route can lead the refinement into a slower basin.
        """
        last = self.journal.last_plan(self.name)
        route = (last.details or {}).get("route") if last is not None else None
        if not route or not route.get("feasible") or len(route.get("path") or ()) < 2:
            return None
        path = [(p["lat"], p["lon"], parse_utc(p["time"]).timestamp()) for p in route["path"]]
        target = self.cfg.mission.targets[index]
        # its end is on this target's circle (a line's earlier target, or a moved one, is not this route)
        if distance_m(path[-1][0], path[-1][1], *target) > self.cfg.mission.radius_m + 100.0:
            return None
        return path

    def _judge(self, text: str, made_from: SurfacingRow) -> tuple[str, ...]:
        """The safety check of a goto file's parsed-back text, against the fix it was made from."""
        return check_goto_text(text, last_fix=(made_from.lat, made_from.lon), rules=self.cfg.safety,
                               source=GOTO_FILE_NAME).problems

    # --- the gate ----------------------------------------------------------------------

    def _gate(self, ds: Dockserver, report: CycleReport, mode: str) -> str | None:
        """Ask the gate about every plan still open, newest first, and do what it says.

        Newest first: in autonomous mode the current plan is uploaded over an outdated one
        before the outdated one is considered, so it is replaced rather than withdrawn.
        to-glider is read every cycle: a goto file there that GENIoS did not write is a
        conflict (returned as one line), and nothing of ours replaces it.
        """
        in_to_glider = _sha(ds.read_to_glider(GOTO_FILE_NAME))
        foreign = in_to_glider is not None and not self.journal.knows_plan_sha(self.name, in_to_glider)
        plans = self.journal.plans(self.name, gate.OPEN_STATES)
        latest = self.journal.last_surfacing(self.name)
        max_age_s = self.cfg.safety.max_fix_age_h * 3600.0
        for plan in reversed(plans):
            plan = self.journal.plan(plan.id)   # an action on a newer plan may have moved this one
            made_from = self.journal.surfacing(plan.surfacing_id)
            facts = gate.PlanFacts(plan.id, plan.state, plan.surfacing_id, made_from.fix_time, plan.sha256,
                                   _sha(plan.goto_text.encode()), steering=_steering(plan))
            head = gate.Latest(latest.id, latest.fix_time) if latest is not None \
                else gate.Latest(made_from.id, made_from.fix_time)
            problems = None if plan.state == "verified" else self._judge(plan.goto_text, made_from)
            decision = gate.decide(mode=mode, plan=facts, verdict_problems=problems, to_glider_sha=in_to_glider,
                                   latest=head, now=self.clock(), max_fix_age_s=max_age_s, foreign=foreign)
            in_to_glider = self._act(ds, plan, decision, mode, in_to_glider, report)
        if foreign and mode != "dry_run":
            return (f"to-glider holds a {GOTO_FILE_NAME} that GENIoS did not write (SHA-256 {in_to_glider[:12]}): "
                    "not replacing it until it is gone")
        return None

    def _act(self, ds: Dockserver, plan: PlanRow, d: gate.Decision, mode: str, in_to_glider: str | None,
             report: CycleReport) -> str | None:
        """Carry out one decision; returns the SHA-256 of what to-glider holds afterwards."""
        now = self.clock()
        if d.action == gate.KEEP:
            return in_to_glider
        if d.action == gate.HOLD:
            if plan.id not in self._held:   # said once, not every poll while the pilot thinks
                self._held.add(plan.id)
                self.journal.record_decision(now, self.name, "plan held", d.reason, plan.id)
                log.info("%s: plan %d: %s", self.name, plan.id, d.reason)
            return in_to_glider
        if d.action == gate.UPLOAD:
            return self._upload(ds, plan, d.reason, mode, in_to_glider, report)
        if d.action == gate.WITHDRAW:
            if not ds.withdraw_from_to_glider(GOTO_FILE_NAME):
                return None   # gone already (sent, most likely): archive/ will tell
            row = self.journal.set_plan_state(plan.id, "withdrawn", d.reason, now)
            report.withdrawn.append(row)
            log.warning("%s: plan %d %s", self.name, plan.id, d.reason)
            return None
        row = self.journal.set_plan_state(plan.id, d.new_state, d.reason, now)
        (log.error if d.action == gate.REFUSE else log.info)("%s: plan %d %s: %s", self.name, plan.id,
                                                              d.new_state, d.reason)
        if d.action == gate.CONFIRM:
            self._now_in_to_glider(row)
            report.uploads.append(row)
        return in_to_glider

    def _upload(self, ds: Dockserver, plan: PlanRow, reason: str, mode: str, in_to_glider: str | None,
                report: CycleReport) -> str | None:
        """Intent, upload (to the dry-run recorder in dry run), read back, verify. Never twice."""
        writer = DryRunDockserver(ds, self.dry_run_dir) if mode == "dry_run" else ds
        if plan.state != "uploading":
            self.journal.set_plan_state(plan.id, "uploading", f"{reason}; uploading {GOTO_FILE_NAME} to "
                                        f"{writer.location}", self.clock())
        self.journal.check_still_there()   # the intent must be where every other reader sees it before we act
        digest = writer.upload_to_glider(GOTO_FILE_NAME, plan.goto_text.encode())
        if digest != plan.sha256:   # the gate checked the text's hash; this is the file that arrived
            raise UploadVerifyError(f"{GOTO_FILE_NAME} in to-glider reads back as SHA-256 {digest[:12]}, not plan "
                                  f"{plan.id}'s {plan.sha256[:12]}")
        if writer is not ds:
            row = self.journal.set_plan_state(
                plan.id, "withheld", f"dry run: would have uploaded {GOTO_FILE_NAME} (SHA-256 {digest[:12]}); "
                f"recorded in {writer.recorded(GOTO_FILE_NAME)}, nothing written to the dockserver", self.clock())
            self.journal.set_state(self.name, "target_index", plan.target_index)
            log.info("%s: plan %d %s", self.name, plan.id, row.reason)
            report.plans.append(row)
            return in_to_glider
        row = self.journal.set_plan_state(plan.id, "verified", f"in to-glider, read back with SHA-256 {digest[:12]}",
                                          self.clock(), sha256=digest)
        self._now_in_to_glider(row)
        log.info("%s: plan %d uploaded and verified (%s)", self.name, plan.id, digest[:12])
        report.uploads.append(row)
        return digest

    def _now_in_to_glider(self, plan: PlanRow) -> None:
        """`plan` is what to-glider holds: the plans it replaced there are superseded."""
        for old in self.journal.plans(self.name, ("verified",)):
            if old.id != plan.id:
                self.journal.set_plan_state(old.id, "superseded", f"replaced in to-glider by plan {plan.id}",
                                            self.clock())
        self.journal.set_state(self.name, "target_index", plan.target_index)

    # --- delivery ------------------------------------------------------------------------

    def _confirm_delivery(self, ds: Dockserver, report: CycleReport, sent: list[str]) -> None:
        """The dockserver archives what it sent: a plan found in archive/ was delivered.

        Plans still `uploading` count too: the dockserver may send a file in the instant
        between its rename into to-glider and the read-back.
        """
        waiting = self.journal.plans(self.name, ("verified", "uploading"))
        if not waiting:
            return
        now = self.clock()
        latest_true = now + timedelta(seconds=gate.CLOCK_AHEAD_TOLERANCE_S)
        seen = self.journal.get_state(self.name, "archive_seen", "")
        if _archive_stamp(seen) is not None and _archive_stamp(seen) > latest_true:
            seen = ""   # a cursor an impossible stamp once moved: it would hide every real delivery
        newest = seen
        # A stamp cannot be true before the oldest plan waiting was made (the clocks' tolerance aside).
        earliest_true = min(plan.created_at for plan in waiting) - timedelta(seconds=gate.CLOCK_AHEAD_TOLERANCE_S)
        digests: dict[str, str] = {}
        sizes = {len(plan.goto_text.encode()) for plan in waiting}   # names and sizes first: a read costs bytes
        for f in ds.list_archive():
            stamp = _archive_stamp(f.name)
            if stamp is None or f.name <= seen:
                continue
            if stamp > latest_true:
                if f.name not in self._impossible_stamps:   # said once
                    self._impossible_stamps.add(f.name)
                    log.warning("%s: archive/%s is stamped in the future: not taken as a delivery", self.name, f.name)
                continue
            newest = max(newest, f.name)
            if stamp >= earliest_true and f.size in sizes:
                digests[hashlib.sha256(ds.read_archive(f.name)).hexdigest()] = f.name
        if newest != seen:
            self.journal.set_state(self.name, "archive_seen", newest)
        for plan in waiting:
            archived = digests.get(plan.sha256)
            if archived is None:
                continue
            how = f"archived as {archived}"
            if GOTO_FILE_NAME in sent:
                how += " and logged as sent"
            if plan.state == "uploading":
                how += " (sent before its read-back)"
            row = self.journal.set_plan_state(plan.id, "delivered", f"the glider took it: {how}", self.clock())
            log.info("%s: plan %d delivered (%s)", self.name, plan.id, how)
            report.delivered.append(row)


def _steering(plan: PlanRow) -> str:
    """What the gate says of a plan made while the forecast was distrusted (engine.checks.forecast_trust)."""
    distrusted = (plan.details or {}).get("forecast_trust") == forecast_trust.DISTRUSTED
    return forecast_trust.STEERING_AS_NAIVE if distrusted and plan.planner == "naive" else ""


def _learner_fix(row: SurfacingRow, against: dict | None = None) -> vehicle.Fix:
    """A trusted surfacing as the vehicle learner reads it."""
    data = row.data or {}
    last = data.get("last_dialog_time")
    aborted = (data.get("abort_history") or {}).get("time")
    return vehicle.Fix(row.fix_time.timestamp(), row.lat, row.lon, current=row.depth_averaged_current,
                       current_age_s=row.sensor("m_water_vx").get("age_s"),
                       last_dialog_s=parse_utc(last).timestamp() if last else None,
                       abort_s=_epoch_or_none(aborted), heading_miss_deg=(against or {}).get("heading_miss_deg"),
                       run_fraction=(against or {}).get("run_fraction"), miss_m=(against or {}).get("miss_m"),
                       surface_drift_m=tuple((against or {}).get("surface_drift_m") or ()) or None)


def _epoch_or_none(text) -> float | None:
    try:
        return parse_utc(text).timestamp() if text else None
    except (TypeError, ValueError):
        return None


def _with_compass(model, flow):
    """The glider model with the compass error GliADCIRC fitted from its estimates (engine.flow.gliadcirc): what
    it truly flies, beside what it believes it flies. The vehicle learner cannot see that error (it measures
    the glider's motion through its estimate, which absorbs it); GliADCIRC takes it out of the current."""
    if not isinstance(flow, GliADCIRC) or not flow.compass_error_deg:
        return model
    return dataclasses.replace(model, heading_bias_deg=model.heading_bias_deg + flow.compass_error_deg)


def _dive_against_model(made: dict, start: SurfacingRow, end: SurfacingRow,
                        predicted: tuple[float, float]) -> dict:
    """The dive flown against the one the model predicted, for the vehicle learner (engine.glider.vehicle):

    `run_fraction`: the predicted through-water distance over what a straight run would have flown in that
    time (1: a straight run all dive; less: a waypoint reached, a turn, holding station),
    `heading_miss_deg`: degrees from the predicted through-water motion (without the bias it was flown with)
    to the one flown, and `surface_drift_m`: where the prediction had the flow carry it at the surface before
    it dived. Empty when unknown.
    """
    c2 = end.depth_averaged_current
    surface_s = float(made.get("surface_s") or 0.0)
    underwater = end.fix_time.timestamp() - start.fix_time.timestamp() - surface_s
    if c2 is None or underwater <= 0 or not made.get("speed_mps"):
        return {}
    path = NextFix.from_json(made)
    pw = path.water_at(end.fix_time.timestamp())
    dives_at = start.fix_time.timestamp() + surface_s
    x, y = (float(v) for v in LocalFrame(start.lat, start.lon).to_xy(*path.at(dives_at)))
    wx, wy = path.water_at(dives_at)                # none yet: it dives then
    drift = (round(x - wx, 1), round(y - wy, 1))
    w = vehicle.water_motion((start.lat, start.lon), (end.lat, end.lon), c2, underwater, drift)
    # straight, it flies its speed to the expected end of the dive and the learned fraction of it past that
    expected = max(float(made["surfacing"][0]) - dives_at, 0.0)
    late = float(made.get("overrun_speed_fraction", 1.0))
    straight = vehicle.flown_s(underwater, expected, late)
    out = {"run_fraction": round(math.hypot(*pw) / (made["speed_mps"] * max(straight, 1.0)), 3),
           "surface_drift_m": list(drift)}
    if math.hypot(*pw) >= 1.0 and math.hypot(*w) >= 1.0:
        miss = math.degrees(math.atan2(w[0], w[1]) - math.atan2(pw[0], pw[1])) + float(made.get("heading_bias_deg")
                                                                                       or 0.0)
        out["heading_miss_deg"] = round((miss + 180.0) % 360.0 - 180.0, 2)
    return out


def _archive_stamp(name: str) -> datetime | None:
    """When the dockserver sent a goto file it archived as `name` (None: not an archived goto file)."""
    parsed = parse_archive_name(name)
    return parsed[0] if parsed is not None and parsed[1] == GOTO_FILE_NAME else None


def _fix_of(row: SurfacingRow | None) -> plausibility.Fix | None:
    return None if row is None else plausibility.Fix(row.fix_time, row.lat, row.lon)


def forecast_doubt(flow, at: SurfacingRow, now: datetime, safety) -> str | None:
    """Why the forecast's value at the glider's fix cannot be planned on (engine.checks.plausibility), or None."""
    sample = forecast_at(flow, at.lat, at.lon, at.fix_time)
    if sample is None:
        return None
    return plausibility.forecast_problem(plausibility.ForecastAtGlider(**sample), _fix_of(at), now=now,
                                         max_current_mps=safety.max_current_mps)


def _sha(data: bytes | None) -> str | None:
    return None if data is None else hashlib.sha256(data).hexdigest()


def _predicted(plan) -> tuple[float, float, datetime]:
    from engine.utc import from_epoch_s

    lat, lon, t = plan.predicted_surfacing
    return lat, lon, from_epoch_s(t)


def _forecast_details(flow, made_from: SurfacingRow) -> dict:
    """Which forecast a plan used (for fields read from files) and GliADCIRC's correction, in the plan's details."""
    info = forecast_of(flow)
    out = {"forecast": info.describe()} if info is not None else {}
    if isinstance(flow, GliADCIRC):
        out["gliadcirc"] = flow.describe(made_from.fix_time.timestamp())
    return out


def _plan_details(plan) -> dict:
    from engine.gplan.route import route_json

    route = route_json(plan)
    return {
        **({"route": route} if route else {}),
        "waypoints": [list(w) for w in plan.waypoints],
        "warnings": list(plan.warnings),
        "legs": [
            {"start": list(leg.start), "end": list(leg.end), "heading_deg": leg.heading_deg,
             "waypoint": list(leg.waypoint), "target_index": leg.target_index,
             "feasible": leg.feasible, "note": leg.note,
             "start_time_s": leg.start_time_s, "end_time_s": leg.end_time_s}
            for leg in plan.legs
        ],
    }
