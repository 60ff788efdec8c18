"""Delivering alerts off the engine's threads: one worker per channel, retries with backoff, all journaled.

The engine only journals an alert (with a `pending` delivery row per channel) and hands
it to the `Dispatcher`; it never waits for a mail server. Each channel has its own
worker thread, so a dead SMTP server delays neither a cycle nor the webhook. A failed
attempt is retried after `first_s`, then twice as long each time up to `max_s`, until
`attempts` are spent. Every attempt's outcome (state, attempts, last error) comes back
through `take_results()` and the engine writes it into the delivery's journal row from
its own thread (engine.alerts.watch): the workers never open the journal, whose writes
from a second connection slowed the engine's next cycle (bench_alerts.py). Deliveries
still pending when the engine stops are sent by the next engine
(`Journal.pending_deliveries`), so an alert raised a moment before a crash still goes
out (a delivery made but not yet journaled when the engine died goes out again).
"""
from __future__ import annotations

import heapq
import itertools
import logging
import queue
import threading
import time
from dataclasses import dataclass
from datetime import datetime
from typing import Callable

from engine.alerts.alert import Alert
from engine.alerts.channels import DeliveryError
from engine.journal.store import Journal
from engine.utc import parse_utc

log = logging.getLogger("genios.alerts")


@dataclass(frozen=True)
class Retry:
    attempts: int = 8
    first_s: float = 30.0
    max_s: float = 900.0

    def delay_s(self, failed: int) -> float:
        """How long after the `failed`-th failed attempt the next one comes."""
        return min(self.first_s * 2 ** (failed - 1), self.max_s)


def alert_of(row: dict) -> Alert:
    """The Alert a journal row of `alerts` is."""
    return Alert(id=row["id"], kind=row["kind"], glider=row["glider"], time=parse_utc(row["time"]),
                 state=row["state"], text=row["text"])


def attempt(channel, alert: Alert) -> tuple[bool, str]:
    """One delivery attempt: (delivered, receipt or error), never raising."""
    try:
        return True, channel.send(alert)
    except DeliveryError as exc:
        return False, str(exc)
    except Exception as exc:  # noqa: BLE001 - a channel's bug must not stop the other deliveries
        log.debug("channel %s failed", channel.name, exc_info=True)
        return False, f"internal error: {type(exc).__name__}: {exc}"


class _Worker(threading.Thread):
    def __init__(self, channel, results: queue.SimpleQueue, clock: Callable[[], datetime], retry: Retry):
        super().__init__(name=f"alerts-{channel.name}", daemon=True)
        self.channel, self.results, self.clock, self.retry = channel, results, clock, retry
        self._cv = threading.Condition()
        self._queue: list[tuple[float, int, Alert, int]] = []   # (due, seq, alert, attempts made)
        self._seq = itertools.count()
        self._busy = False
        self._stopping = False
        self.sent = 0

    def put(self, alert: Alert, attempts_made: int = 0, due: float | None = None) -> None:
        with self._cv:
            heapq.heappush(self._queue, (time.monotonic() if due is None else due, next(self._seq), alert,
                                         attempts_made))
            self._cv.notify_all()

    def settled(self) -> bool:
        with self._cv:
            return not self._queue and not self._busy

    def due_now(self) -> bool:
        with self._cv:
            return self._busy or bool(self._queue and self._queue[0][0] <= time.monotonic())

    def stop(self) -> None:
        with self._cv:
            self._stopping = True
            self._cv.notify_all()

    def run(self) -> None:
        while True:
            with self._cv:
                while not self._stopping and (not self._queue or self._queue[0][0] > time.monotonic()):
                    self._cv.wait(None if not self._queue else max(self._queue[0][0] - time.monotonic(), 0.0))
                if self._stopping:
                    return
                _, _, alert, made = heapq.heappop(self._queue)
                self._busy = True
            try:
                self._deliver(alert, made)
            finally:
                with self._cv:
                    self._busy = False
                    self._cv.notify_all()

    def _deliver(self, alert: Alert, made: int) -> None:
        ok, said = attempt(self.channel, alert)
        made += 1
        name = self.channel.name
        if ok:
            state = "delivered"
            self.sent += 1
            log.info("alert %s (%s %s, %s) delivered through %s: %s", alert.id, alert.kind, alert.state, alert.glider,
                     name, said)
        elif made >= self.retry.attempts:
            state = "failed"
            log.error("alert %s (%s %s, %s) NOT delivered through %s after %d attempts: %s", alert.id, alert.kind,
                      alert.state, alert.glider, name, made, said)
        else:
            state = "pending"
            delay = self.retry.delay_s(made)
            (log.warning if made == 1 else log.info)("alert %s through %s failed (attempt %d of %d): %s; retrying in "
                                                     "%g s", alert.id, name, made, self.retry.attempts, said, delay)
            self.put(alert, made, time.monotonic() + delay)
        self._record(alert, state, made, None if ok else said)

    def _record(self, alert: Alert, state: str, made: int, error: str | None) -> None:
        if alert.id is not None:
            self.results.put((alert.id, self.channel.name, state, made, error, self.clock()))


class Dispatcher:
    """The delivery workers of every channel."""

    def __init__(self, channels, *, clock: Callable[[], datetime], retry: Retry):
        self.channels = {c.name: c for c in channels}
        self._results: queue.SimpleQueue = queue.SimpleQueue()
        self._workers = {c.name: _Worker(c, self._results, clock, retry) for c in channels}
        for w in self._workers.values():
            w.start()

    def submit(self, alert: Alert, channel_names, attempts_made: int = 0) -> None:
        for name in channel_names:
            worker = self._workers.get(name)
            if worker is not None:
                worker.put(alert, attempts_made)

    def record_results(self, journal: Journal) -> int:
        """Write the outcomes of the attempts made since the last call into the journal (its caller's thread)."""
        done = []
        while True:
            try:
                done.append(self._results.get_nowait())
            except queue.Empty:
                break
        if done:
            with journal.transaction():
                for alert_id, channel, state, made, error, at in done:
                    journal.record_delivery(alert_id, channel, state, made, error, at)
        return len(done)

    def settled(self) -> bool:
        """Nothing queued nor being sent (retries waiting count as queued)."""
        return all(w.settled() for w in self._workers.values())

    def wait(self, timeout_s: float, *, first_attempts_only: bool = False) -> bool:
        """Wait until settled (or, with `first_attempts_only`, until nothing is due now); True if so in time."""
        end = time.monotonic() + timeout_s
        done = (lambda: not any(w.due_now() for w in self._workers.values())) if first_attempts_only \
            else self.settled
        while not done():
            if time.monotonic() >= end:
                return False
            time.sleep(0.02)
        return True

    def close(self, grace_s: float = 0.0) -> None:
        """Stop the workers; give deliveries due now up to `grace_s` first. Retries left stay pending in the journal."""
        if grace_s > 0:
            self.wait(grace_s, first_attempts_only=True)
        for w in self._workers.values():
            w.stop()
        for w in self._workers.values():
            w.join(timeout=max(grace_s, 0.1))


@dataclass(frozen=True)
class Attempt:
    channel: str
    ok: bool
    said: str               # the receipt, or the one-line error


def deliver_now(alert: Alert, channels, *, journal: Journal | None = None, attempts_made: dict | None = None,
                clock: Callable[[], datetime], retry: Retry | None = None) -> list[Attempt]:
    """One attempt through each channel at once (a thread each, so a dead one delays no other); journaled.

    For the commands that run, report and exit (`genios alerts test`, `genios engine
    watchdog`): no retry here; with `retry`, a failure short of its last attempt stays
    `pending` for the next run (or the next engine) to retry.
    """
    results: dict[str, tuple[bool, str]] = {}
    threads = []
    for c in channels:
        def one(c=c):
            results[c.name] = attempt(c, alert)
        t = threading.Thread(target=one, name=f"alert-{c.name}", daemon=True)
        t.start()
        threads.append((c, t))
    out = []
    for c, t in threads:
        t.join(c.timeout_s + 5.0)
        ok, said = results.get(c.name, (False, f"no answer within {c.timeout_s:g} s"))
        out.append(Attempt(c.name, ok, said))
        made = (attempts_made or {}).get(c.name, 0) + 1
        state = "delivered" if ok else ("pending" if retry is not None and made < retry.attempts else "failed")
        if journal is not None and alert.id is not None:
            journal.record_delivery(alert.id, c.name, state, made, None if ok else said, clock())
    return out
