"""The watchdog: calls a pilot when no engine is flying a glider. Not the engine itself.

`genios engine watchdog --config F`, run by a systemd timer every few minutes
(config/genios-watchdog.timer) and by the engine unit's `OnFailure=` when systemd gives
up restarting it. For each glider it asks what `genios engine status` asks: does a
process hold the glider's lock (the kernel drops it when the engine dies, even by
SIGKILL), and when did its last cycle finish (the health file). No engine, or one whose
cycles stopped finishing, raises an `engine` alert; an engine running again clears it.

It pages like the engine does (engine.alerts.pager, against the same journal, in one
transaction, so the engine and the watchdog never send the same message twice) but
only about the engine: with no engine, the journal is frozen, and "overdue" would
blame the glider for the engine's silence. Its messages are sent at once, one attempt
per channel; a failure stays pending and is retried by the next run (with the same
backoff), or by the engine when it is back.
"""
from __future__ import annotations

import dataclasses
import socket
from dataclasses import dataclass
from datetime import datetime, timedelta, timezone

from engine.alerts.conditions import GliderFacts, ended, evaluate
from engine.alerts.delivery import Retry, alert_of, deliver_now
from engine.alerts.facts import expected_of
from engine.alerts.pager import page
from engine.alerts.watch import alert_config, log_alert, record_pages
from engine.config import GeniosConfig
from engine.journal.heartbeat import health_path, read_health
from engine.journal.store import Journal
from engine.run.lock import GliderLock
from engine.utc import parse_utc

# What the watchdog can see, and so may raise and clear: whether an engine runs, and finishes cycles.
WATCHED_KEYS = ("engine:process", "engine:stalled")


@dataclass(frozen=True)
class GliderWatch:
    glider: str
    running: bool
    pid: int | None
    last_cycle: datetime | None
    open: list[str]              # the texts of the watchdog's alerts still open for it
    sent: list                   # (Alert, [Attempt]) sent this run


def watch_engines(config: GeniosConfig, *, now: datetime | None = None) -> list[GliderWatch]:
    """Check every glider's engine; page, deliver and journal. JournalError if there is no journal."""
    settings = alert_config(config)
    clock = (lambda: now) if now is not None else (lambda: datetime.now(timezone.utc))
    t = clock()
    rules = dataclasses.replace(settings.rules, overdue=False, abort=False, health=False, off_mission=False)
    retry = Retry(settings.retry_attempts, settings.retry_first_s, settings.retry_max_s)
    out = []
    journal = Journal(config.journal_path, create=False)
    try:
        for g in config.gliders:
            lock = GliderLock(config.state_dir, g.name)
            running = lock.is_held_elsewhere()
            pid = lock.holder_pid()
            live = read_health(health_path(config.state_dir, g.name)) or {}
            last_cycle = parse_utc(live["time"]) if isinstance(live.get("time"), str) else None
            facts = GliderFacts(glider=g.name, last_cycle=last_cycle, engine_running=running, engine_pid=pid)
            expected = expected_of(g)
            conditions = [c for c in evaluate(facts, expected, rules, t) if c.key in WATCHED_KEYS]
            with journal.transaction():
                pages = page(conditions=conditions, open_alerts=journal.open_alerts(g.name), now=t,
                             reminder_s=settings.reminder_s, ended=lambda a: ended(a, facts, expected, t),
                             scope=lambda key: key in WATCHED_KEYS)
                made = record_pages(journal, g.name, pages, t, settings.channels, by="watchdog",
                                    host=socket.gethostname())
            sent = []
            for alert, names in made:
                log_alert(alert)
                chosen = [c for c in settings.channels if c.name in names]
                sent.append((alert, deliver_now(alert, chosen, journal=journal, clock=clock, retry=retry)))
            if not running:
                _retry_pending(journal, g.name, settings.channels, retry, clock, skip={a.id for a, _ in made})
            still = [a["text"] for a in journal.open_alerts(g.name) if a["key"] in WATCHED_KEYS]
            out.append(GliderWatch(g.name, running, pid if running else None, last_cycle, still, sent))
    finally:
        journal.close()
    return out


def _retry_pending(journal: Journal, glider: str, channels, retry: Retry, clock, skip: set) -> None:
    """With no engine to retry them, the watchdog does: each pending delivery whose backoff is over."""
    by_name = {c.name: c for c in channels}
    now = clock()
    for d in journal.pending_deliveries([glider]):
        channel = by_name.get(d["channel"])
        if channel is None or d["alert_id"] in skip:
            continue
        if d["attempts"] and now < parse_utc(d["updated_at"]) + timedelta(seconds=retry.delay_s(d["attempts"])):
            continue
        deliver_now(alert_of(d["alert"]), [channel], journal=journal, attempts_made={channel.name: d["attempts"]},
                    clock=clock, retry=retry)
