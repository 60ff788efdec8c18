"""The engine's alert watch: once per loop, what calls a pilot, journaled and handed to the channels.

The engine runs `check()` after every round of cycles (`run_once`) and, when it runs
headless, from its main thread every few seconds and at once after a surfacing or an
outage event (`on_event`). Never inside a glider's cycle: a slow mail server can never
delay a surfacing. For each glider: read the facts, evaluate the conditions, page
against the alerts still open (all pure), then journal the messages and their pending
deliveries in one transaction, log them, and hand them to the dispatcher's workers.
It never raises: a failure is logged (once per kind of failure) and retried next check.
"""
from __future__ import annotations

import logging
import os
import sqlite3
import time
from datetime import datetime
from typing import Callable, Iterable

from engine.journal import events as ev
from engine.alerts.alert import Alert, RAISED
from engine.alerts.conditions import ended, evaluate
from engine.alerts.delivery import Dispatcher, Retry, alert_of
from engine.alerts.facts import FactReader, expected_of
from engine.alerts.pager import Page, page
from engine.alerts.settings import AlertConfig, AlertSettings
from engine.journal.store import Journal, JournalError

log = logging.getLogger("genios.alerts")

CHECK_EVERY_S = 5.0        # headless: the conditions are looked at this often (and after every surfacing)
CLOSE_GRACE_S = 10.0       # on stop, deliveries due now get this long to go out (the rest stay pending)


def alert_config(config) -> AlertConfig:
    """The configuration's alerts; a configuration built in code without them gets the schema's defaults."""
    return getattr(config, "alerts", None) or AlertSettings().build()


def record_pages(journal: Journal, glider: str, pages: Iterable[Page], now: datetime, channels,
                 **extra_details) -> list[tuple[Alert, list[str]]]:
    """Journal each message with a pending delivery for each channel that takes its kind."""
    out = []
    for p in pages:
        names = [c.name for c in channels if c.takes(p.kind)]
        alert_id = journal.record_alert(glider, p.kind, p.key, p.event, p.state, p.text, now,
                                        {**p.details, **extra_details}, names)
        out.append((Alert(alert_id, p.kind, glider, now, p.state, p.text), names))
    return out


def log_alert(alert: Alert) -> None:
    (log.warning if alert.state == RAISED else log.info)("alert %s %s: %s", alert.kind, alert.state, alert.text)


class AlertWatch:
    """One engine's alerts for the gliders it flies."""

    def __init__(self, config, journal: Journal, *, clock: Callable[[], datetime], gliders, started_at: datetime):
        self.config = config
        self.settings = alert_config(config)
        self.journal = journal
        self.clock = clock
        self.gliders = list(gliders)
        self.readers = {g.name: FactReader(g, config.state_dir, started_at=started_at) for g in self.gliders}
        self.expected = {g.name: expected_of(g) for g in self.gliders}
        s = self.settings
        self.dispatcher = Dispatcher(s.channels, clock=clock,
                                     retry=Retry(s.retry_attempts, s.retry_first_s, s.retry_max_s))
        self._due = True
        self._next_s = 0.0
        self._failing: str | None = None
        for c in s.channels:
            trouble = c.problem()
            if trouble:
                log.error("alert channel %s (%s) cannot deliver: %s", c.name, c.describe(), trouble)
        self._resume_pending()

    def _resume_pending(self) -> None:
        """Deliveries a previous engine left pending go out now (nothing raised is lost)."""
        try:
            pending = self.journal.pending_deliveries([g.name for g in self.gliders])
        except (JournalError, sqlite3.Error) as exc:
            log.error("cannot read the pending alert deliveries: %s", exc)
            return
        for d in pending:
            if d["channel"] in self.dispatcher.channels:
                self.dispatcher.submit(alert_of(d["alert"]), [d["channel"]], attempts_made=d["attempts"])
            else:
                self.journal.record_delivery(d["alert_id"], d["channel"], "failed", d["attempts"],
                                             "the channel is no longer configured", self.clock())

    def on_event(self, event: ev.Event) -> None:
        """An event sink: a surfacing, an outage or a plan makes the next check come at once."""
        if event.kind in (ev.SURFACING, ev.HEALTH, ev.PLAN, ev.DECISION):
            self._due = True

    def check_if_due(self) -> list[Alert]:
        if self._due or time.monotonic() >= self._next_s:
            return self.check()
        self.record_deliveries()
        return []

    def record_deliveries(self) -> None:
        """Journal what the channel workers did since the last time (never raises: retried next time)."""
        try:
            self.dispatcher.record_results(self.journal)
        except Exception as exc:  # noqa: BLE001 - the journal's trouble is the cycle's outage to report
            log.debug("could not journal alert deliveries: %s", exc)

    def check(self) -> list[Alert]:
        """Evaluate every glider now; journal, log and dispatch what is due. Never raises."""
        self.record_deliveries()
        self._due = False
        self._next_s = time.monotonic() + CHECK_EVERY_S
        sent: list[Alert] = []
        for g in self.gliders:
            try:
                sent += self._check(g.name)
                self._failing = None
            except Exception as exc:  # noqa: BLE001 - an alert failure must not stop the engine
                what = f"{type(exc).__name__}: {exc}"
                if what != self._failing:
                    log.error("%s: cannot evaluate alerts: %s (retrying)", g.name, what)
                    log.debug("alert check failed", exc_info=True)
                self._failing = what
        return sent

    def _check(self, name: str) -> list[Alert]:
        now = self.clock()
        rules = self.settings.rules
        reader = self.readers[name]
        facts = reader.read(self.journal, now, rules.refused_in_a_row, engine_pid=os.getpid())
        if not reader.cycled and (now - reader.started_at).total_seconds() < rules.stalled_s:
            return []   # the first cycle has not caught up with the logs yet: "overdue" would be a false alarm
        expected = self.expected[name]
        conditions = evaluate(facts, expected, rules, now)

        def due(open_alerts):
            return page(conditions=conditions, open_alerts=open_alerts, now=now, reminder_s=self.settings.reminder_s,
                        ended=lambda a: ended(a, facts, expected, now))

        if not due(self.journal.open_alerts(name)):
            return []       # the usual case: nothing to send, and no write transaction for it
        with self.journal.transaction():     # again under the write lock: the watchdog may have paged meanwhile
            made = record_pages(self.journal, name, due(self.journal.open_alerts(name)), now, self.settings.channels,
                                by="engine")
        for alert, channels in made:
            log_alert(alert)
            self.dispatcher.submit(alert, channels)
        return [a for a, _ in made]

    def wait_for_deliveries(self, timeout_s: float, *, first_attempts_only: bool = False) -> bool:
        """Until every delivery is made or given up (or has had its first attempt), journaled; True if in time."""
        done = self.dispatcher.wait(timeout_s, first_attempts_only=first_attempts_only)
        self.record_deliveries()
        return done

    def close(self, grace_s: float = CLOSE_GRACE_S) -> None:
        self.dispatcher.close(grace_s)
        self.record_deliveries()

