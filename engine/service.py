"""The engine cycle for one glider: poll, record, plan, guard, gate, upload, confirm.

    poll logs -> surfacings -> journal -> plan (tracking) -> goto text
        -> parse back + safety rules -> gate by mode -> upload -> read back -> journal
    archive/ and the logs -> delivered

Every step writes the journal before it acts on the world, so a crash at any
point is repaired by the next cycle: a surfacing without a plan gets one, a plan
left `uploading` is reconciled by reading the remote file back, and a plan that
reached `verified` is never uploaded again.
"""
from __future__ import annotations

import hashlib
import logging
from dataclasses import dataclass, field
from datetime import datetime, timedelta
from typing import Callable

from engine.config import GliderConfig
from engine.dockserver.base import Dockserver, DockserverError
from engine.dockserver.watch import LogWatcher
from engine.geo import distance_m
from engine.safety import check_goto_text
from engine.slocum.dialog import surfacing_to_json
from engine.slocum.goto import GOTO_FILE_NAME, format_goto, make_goto
from engine.slocum.surfacing import Surfacing
from engine.store import Journal, PlanRow, SurfacingRow
from engine.utc import utc_iso

log = logging.getLogger("genios.engine")

@dataclass
class CycleReport:
    glider: str
    new_surfacings: list[SurfacingRow] = field(default_factory=list)
    plans: list[PlanRow] = field(default_factory=list)
    uploads: list[PlanRow] = field(default_factory=list)
    delivered: list[PlanRow] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    error: str | None = None


class GliderEngine:
    """Owns one glider's cycle. Everything with a side effect is passed in."""

    def __init__(
        self, cfg: GliderConfig, journal: Journal, dockserver: Dockserver, *,
        clock: Callable[[], datetime], horizon_h: float,
    ):
        self.cfg = cfg
        self.name = cfg.name
        self.journal = journal
        self.dockserver = dockserver
        self.clock = clock
        self.horizon_s = horizon_h * 3600.0
        self.watcher = LogWatcher(dockserver, skip=self._already_read, now=clock)
        self._log_states_written: dict[str, tuple] = {}
        if journal.mode(self.name) is None:
            journal.set_mode(self.name, cfg.mode, clock(), by="config", reason=f"initial mode {cfg.mode} from the configuration")

    @property
    def mode(self) -> str:
        return self.journal.mode(self.name) or self.cfg.mode

    # --- the cycle ---------------------------------------------------------------------

    def cycle(self) -> CycleReport:
        report = CycleReport(self.name)
        now = self.clock()
        try:
            self._reconcile_uploads(report)
            update = self.watcher.poll()
            for w in update.warnings:
                report.warnings.append(str(w))
                log.warning("%s: %s", self.name, w)
            for s in update.surfacings:
                self._record_surfacing(s, report)
            self._remember_log_files()
            self._plan_latest(report)
            self._upload_ready(report)
            self._confirm_delivery(report, sent=[f.name for f in update.files_sent])
            for m in update.mafiles_reread:
                self.journal.record_decision(now, self.name, "mafiles re-read",
                                             f"the glider re-read its mafiles ({m.log_file}:{m.line})")
        except DockserverError as exc:
            report.error = str(exc)
            log.error("%s: dockserver: %s", self.name, exc)
            self.journal.record_decision(now, self.name, "dockserver error", str(exc))
        except Exception as exc:  # a bug must not stop an unattended engine catching surfacings
            report.error = f"internal error: {type(exc).__name__}: {exc}"
            log.exception("%s: %s (the cycle was abandoned; the next one retries)", self.name, report.error)
            self.journal.record_decision(now, self.name, "internal error", report.error)
        self.journal.set_state(self.name, "heartbeat", {"time": utc_iso(self.clock()), "error": report.error})
        return report

    # --- surfacings --------------------------------------------------------------------

    def _already_read(self, remote) -> bool:
        return self.journal.log_file_complete(self.name, remote.name, remote.identity, remote.size)

    def _remember_log_files(self) -> None:
        """Logs older than the newest are closed connections: a restart need not read them again.

        The newest may still be mid-dialog, so it is always read again after a restart.
        """
        states = self.watcher.file_states()
        newest = max(states, default=None)
        for name, (identity, consumed) in states.items():
            row = (identity, consumed, name != newest)
            if self._log_states_written.get(name) != row:  # one fsync'd write per change, not per poll
                self.journal.record_log_file(self.name, name, identity, consumed, complete=row[2])
                self._log_states_written[name] = row

    def _record_surfacing(self, s: Surfacing, report: CycleReport) -> None:
        now = self.clock()
        row, is_new = self.journal.record_surfacing(
            self.name, s.fix_time, s.lat, s.lon, s.log_file, surfacing_to_json(s), now
        )
        if not is_new:
            return
        report.new_surfacings.append(row)
        current = s.depth_averaged_current
        if current is not None:
            self.journal.record_flow_estimate(self.name, row.id, "glider", s.fix_time, s.lat, s.lon, *current)
        flown = self._plan_flown_before(s.fix_time)
        offset = ""
        if flown is not None and flown.predicted_lat is not None:
            self.journal.set_surfacing_prediction(row.id, flown.predicted_lat, flown.predicted_lon, flown.id)
            miss = float(distance_m(s.lat, s.lon, flown.predicted_lat, flown.predicted_lon))
            offset = f", {miss:.0f} m from the position plan {flown.id} predicted"
        target = self._target()
        to_target = float(distance_m(s.lat, s.lon, *target))
        message = (f"surfacing at {s.lat:.5f} {s.lon:.5f} (fix {utc_iso(s.fix_time)}), "
                   f"{to_target / 1000:.2f} km from target {self._target_index() + 1}{offset}")
        log.info("%s: %s", self.name, message)
        self.journal.record_decision(now, self.name, "surfacing", message, surfacing_id=row.id)

    def _plan_flown_before(self, fix_time: datetime) -> PlanRow | None:
        """The plan the glider was flying on the dive that ended with this fix."""
        interval = timedelta(seconds=self.cfg.glider.surfacing_interval_s)
        for plan in reversed(self.journal.plans(self.name, ("delivered",))):
            if plan.created_at < fix_time and plan.predicted_time is not None:
                if abs(plan.predicted_time - fix_time) <= interval:
                    return plan
                return None
        return None

    # --- planning ----------------------------------------------------------------------

    def _target_index(self) -> int:
        return int(self.journal.get_state(self.name, "target_index", 0))

    def _target(self) -> tuple[float, float]:
        targets = self.cfg.mission.targets
        return targets[self._target_index() % len(targets)]

    def _plan_latest(self, report: CycleReport) -> None:
        """Plan once for the newest surfacing; older ones caught up after downtime are history."""
        latest = self.journal.last_surfacing(self.name)
        if latest is None or self.journal.plan_for_surfacing(latest.id) is not None:
            return
        now = self.clock()
        plan = self._make_plan(latest)
        # The planner says whether the list loops (a station point) or is flown once.
        goto = make_goto(
            plan.waypoints, num_legs_to_run=plan.num_legs_to_run, initial_wpt=0,
            list_when_wpt_dist_m=self.cfg.glider.waypoint_radius_m,
            comment=f"GENIoS {plan.controller} plan for {self.name}, surfacing {utc_iso(latest.fix_time)}",
            written_at=now,
        )
        text = format_goto(goto)
        sha = hashlib.sha256(text.encode()).hexdigest()
        verdict = check_goto_text(text, last_fix=(latest.lat, latest.lon), rules=self.cfg.safety,
                                  source=GOTO_FILE_NAME)
        predicted = _predicted(plan)
        details = _plan_details(plan)
        if not verdict.ok:
            reason = "refused by the safety check: " + "; ".join(verdict.problems)
            row = self._record_plan(latest, plan, sha, text, "refused", reason, predicted, details)
            log.error("%s: plan %d %s", self.name, row.id, reason)
            report.plans.append(row)
            return
        mode = self.mode
        if mode == "dry_run":
            state, reason = "withheld", "dry run: checked and kept, never written to the dockserver"
        elif mode == "manual":
            state, reason = "proposed", "manual mode: waiting for the pilot's approval (genios plan approve)"
        else:
            state, reason = "proposed", "autonomous mode: passed the safety check, uploading"
        for old in self.journal.plans(self.name, ("proposed", "approved")):
            self.journal.set_plan_state(old.id, "superseded", "a newer surfacing was planned", now)
        row = self._record_plan(latest, plan, sha, text, state, reason, predicted, details)
        self.journal.set_state(self.name, "target_index", plan.target_index)
        for warning in plan.warnings:
            log.warning("%s: plan %d: %s", self.name, row.id, warning)
        log.info("%s: plan %d (%s, %d waypoints) %s", self.name, row.id, plan.controller,
                 len(plan.waypoints), reason)
        report.plans.append(row)

    def _make_plan(self, s: SurfacingRow):
        from engine.gplan import plan_genios, plan_naive

        fix, t = (s.lat, s.lon), s.fix_time.timestamp()
        index = self._target_index()
        if self.cfg.controller == "naive":
            return plan_naive(fix, t, self.cfg.mission, index, self.cfg.glider, horizon_s=self.horizon_s,
                              rules=self.cfg.safety)
        sensors = s.data.get("sensors") or {}
        vx, vy = (sensors.get(k, {}).get("value") for k in ("m_water_vx", "m_water_vy"))
        current = (vx, vy) if vx is not None and vy is not None else None
        return plan_genios(fix, t, self.cfg.mission, index, self.cfg.glider, self.cfg.flow,
                           horizon_s=self.horizon_s, glider_current=current, rules=self.cfg.safety)

    def _record_plan(self, s, plan, sha, text, state, reason, predicted, details) -> PlanRow:
        return self.journal.record_plan(
            self.name, s.id, created_at=self.clock(), controller=plan.controller, sha256=sha, goto_text=text,
            state=state, reason=reason, target_index=plan.target_index, predicted=predicted, details=details,
        )

    # --- the gate and the upload ---------------------------------------------------------

    def _upload_ready(self, report: CycleReport) -> None:
        mode = self.mode
        ready = self.journal.plans(self.name, ("approved",))
        if mode == "autonomous":
            ready += self.journal.plans(self.name, ("proposed",))
        if not ready or mode == "dry_run":
            return
        newest = max(ready, key=lambda p: p.id)
        if self.journal.last_plan(self.name).id != newest.id:
            return  # a newer plan (refused, or for a newer surfacing) came after it
        uploaded = self.upload(newest)
        if uploaded is not None:
            report.uploads.append(uploaded)

    def upload(self, plan: PlanRow) -> PlanRow | None:
        """Upload one checked plan: intent, upload, read back, verify. Never twice."""
        now = self.clock()
        if plan.state not in ("proposed", "approved", "uploading"):
            raise ValueError(f"plan {plan.id} is {plan.state}: only proposed or approved plans are uploaded")
        last = self.journal.surfacing(plan.surfacing_id)
        verdict = check_goto_text(plan.goto_text, last_fix=(last.lat, last.lon), rules=self.cfg.safety,
                                  source=GOTO_FILE_NAME)
        if not verdict.ok:  # the rules changed since it was made: never send it
            self.journal.set_plan_state(plan.id, "refused", "refused at upload: " + "; ".join(verdict.problems), now)
            return None
        self.journal.set_plan_state(plan.id, "uploading", f"uploading {GOTO_FILE_NAME} to to-glider", now)
        digest = self.dockserver.upload_to_glider(GOTO_FILE_NAME, plan.goto_text.encode())
        return self._verified(plan, digest)

    def _verified(self, plan: PlanRow, digest: str) -> PlanRow:
        now = self.clock()
        for old in self.journal.plans(self.name, ("verified",)):
            if old.id != plan.id:
                self.journal.set_plan_state(old.id, "superseded", f"replaced in to-glider by plan {plan.id}", now)
        row = self.journal.set_plan_state(plan.id, "verified", f"in to-glider, read back with SHA-256 {digest[:12]}",
                                          now, sha256=digest)
        log.info("%s: plan %d uploaded and verified (%s)", self.name, plan.id, digest[:12])
        return row

    def _reconcile_uploads(self, report: CycleReport) -> None:
        """A plan left `uploading` by a crash: read the remote file back before doing anything."""
        for plan in self.journal.plans(self.name, ("uploading",)):
            remote = self.dockserver.read_to_glider(GOTO_FILE_NAME)
            if remote is not None and hashlib.sha256(remote).hexdigest() == plan.sha256:
                report.uploads.append(self._verified(plan, plan.sha256))
            elif self._archived_sha(plan.sha256):  # sent before the read-back could see it
                self._verified(plan, plan.sha256)
                self.journal.set_plan_state(plan.id, "delivered", "the glider took it: found in archive/ "
                                            "after an interrupted upload", self.clock())
            elif self.journal.last_plan(self.name).id == plan.id and self.mode != "dry_run":
                log.warning("%s: plan %d was being uploaded when the engine stopped; uploading it again",
                            self.name, plan.id)
                uploaded = self.upload(plan)
                if uploaded is not None:
                    report.uploads.append(uploaded)
            else:
                self.journal.set_plan_state(plan.id, "superseded", "interrupted upload of an outdated plan",
                                            self.clock())

    # --- delivery ------------------------------------------------------------------------

    def _archived_sha(self, sha: str) -> bool:
        for f in self.dockserver.list_archive():
            if f.name.endswith("_" + GOTO_FILE_NAME) and hashlib.sha256(
                    self.dockserver.read_archive(f.name)).hexdigest() == sha:
                return True
        return False

    def _confirm_delivery(self, report: CycleReport, sent: list[str]) -> None:
        """The dockserver archives what it sent: a verified plan found in archive/ was delivered."""
        waiting = self.journal.plans(self.name, ("verified",))
        if not waiting:
            return
        seen = self.journal.get_state(self.name, "archive_seen", "")
        newest = seen
        digests: dict[str, str] = {}
        for f in self.dockserver.list_archive():
            if f.name <= seen or not f.name.endswith("_" + GOTO_FILE_NAME):
                continue
            digests[hashlib.sha256(self.dockserver.read_archive(f.name)).hexdigest()] = f.name
            newest = max(newest, f.name)
        if newest != seen:
            self.journal.set_state(self.name, "archive_seen", newest)
        for plan in waiting:
            archived = digests.get(plan.sha256)
            if archived is None:
                continue
            how = f"archived as {archived}"
            if GOTO_FILE_NAME in sent:
                how += " and logged as sent"
            row = self.journal.set_plan_state(plan.id, "delivered", f"the glider took it: {how}", self.clock())
            log.info("%s: plan %d delivered (%s)", self.name, plan.id, how)
            report.delivered.append(row)


def _predicted(plan) -> tuple[float, float, datetime]:
    from engine.flow.base import from_epoch_s

    lat, lon, t = plan.predicted_surfacing
    return lat, lon, from_epoch_s(t)


def _plan_details(plan) -> dict:
    return {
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
