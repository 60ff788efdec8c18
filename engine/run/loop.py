"""The headless engine: every configured glider's cycle, until told to stop.

It takes each glider's lock (one engine per glider) and opens the journal. Then:

- `run(stop)`: each glider gets a worker thread of its own, with its own journal
  connection and dockserver backend, cycling every `poll_interval_s` (the next poll
  is scheduled when the previous one ends, so a slow dockserver never piles cycles
  up, and a hung one holds up only its own glider). The main thread waits on the
  command queue (`submit`: mode, approve, poll, stop), answers each at once and wakes
  the glider concerned, and tails the journal's decisions as events to the sinks
  (`add_sink`: the control socket, the TUI). Signals only set the stop flag; each
  worker finishes the cycle it is in.
- `run_once()`: one cycle of every glider in the caller's thread, in order (the
  simulator's virtual clock, `engine run --once`, tests).
"""
from __future__ import annotations

import logging
import queue
import sqlite3
import threading
from concurrent.futures import Future
from dataclasses import dataclass, field
from datetime import datetime, timezone
from typing import Callable

from engine.journal import events as ev
from engine.run import pilot
from engine.alerts.watch import AlertWatch
from engine.config import GeniosConfig, GliderConfig
from engine.dockserver.base import Dockserver
from engine.control.protocol import Answer
from engine.errors import StartupError
from engine.run.lock import GliderLock
from engine.run.cycle import CycleReport, GliderEngine
from engine.journal.store import Journal, JournalError

log = logging.getLogger("genios.engine")


def utc_now() -> datetime:
    return datetime.now(timezone.utc)


def dockserver_for(cfg: GliderConfig) -> Dockserver:
    """The backend a glider's configuration names: SFTP when `dockserver.ssh` is set, else a local folder tree.

    Called inside the glider's cycle, in that glider's own thread (lazily, and again
    after a failure), never at start-up: a dockserver that is missing makes its glider
    degraded, not the engine dead.
    """
    if cfg.dockserver.ssh is not None:
        from engine.dockserver.sftp import SftpDockserver

        return SftpDockserver(cfg.dockserver.ssh, cfg.dockserver.path, cfg.name)
    from engine.dockserver.local import LocalDockserver

    return LocalDockserver(cfg.dockserver.path, cfg.name)


@dataclass
class Command:
    name: str                    # mode | approve | poll | stop
    glider: str | None = None
    args: dict = field(default_factory=dict)
    future: Future = field(default_factory=Future)


COMMANDS = ("mode", "approve", "poll", "stop")
EVENT_TAIL_S = 0.25     # how often the main thread looks for new journal decisions to send as events


class Engine:
    def __init__(
        self, config: GeniosConfig, *, clock: Callable[[], datetime] = utc_now,
        dockserver_for: Callable[[GliderConfig], Dockserver] = dockserver_for,
        gliders: list[str] | None = None,
    ):
        self.config = config
        self.clock = clock
        self._dockserver_for = dockserver_for
        self._names = gliders
        self.journal: Journal | None = None
        self.locks: list[GliderLock] = []
        self.gliders: list[GliderEngine] = []
        self.chosen: list[GliderConfig] = []
        self._commands: queue.Queue[Command] = queue.Queue()
        self._sinks: list[Callable[[ev.Event], None]] = []
        self._workers: dict[str, _Worker] = {}
        self._stop: threading.Event | None = None
        self.last_event_id = 0
        self.report_refresher = None   # engine.report.live.ReportRefresher, with report.every_surfacing
        self.alerts: AlertWatch | None = None     # what calls a pilot (engine.alerts), checked once per loop

    def open(self) -> "Engine":
        """Take the gliders' locks and open the journal; StartupError (one line) when it cannot."""
        self.chosen = [self.config.glider(n) for n in self._names] if self._names else list(self.config.gliders)
        try:
            for g in self.chosen:
                lock = GliderLock(self.config.state_dir, g.name)
                lock.acquire()
                self.locks.append(lock)
            self.journal = Journal(self.config.journal_path)
            self.gliders = [self._glider_engine(g, self.journal) for g in self.chosen]
            self.last_event_id = self.journal.last_decision_id()
            self.alerts = AlertWatch(self.config, self.journal, clock=self.clock, gliders=self.chosen,
                                     started_at=self.clock())
            self.add_sink(self.alerts.on_event)
        except OSError as exc:
            self.close()
            where = getattr(exc, "filename", None) or self.config.state_dir
            raise StartupError(f"cannot start: {where}: {exc.strerror or exc}") from None
        except sqlite3.Error as exc:
            self.close()
            raise StartupError(f"cannot start: journal {self.config.journal_path}: {exc}") from None
        except JournalError as exc:
            self.close()
            raise StartupError(f"cannot start: {exc}") from None
        except BaseException:
            self.close()
            raise
        if self.config.report is not None and self.config.report.every_surfacing:
            from engine.report.live import ReportRefresher   # its renders run in a process of their own

            self.report_refresher = ReportRefresher(self.config)
            self.add_sink(self.report_refresher)
        return self

    def _glider_engine(self, g: GliderConfig, journal: Journal) -> GliderEngine:
        return GliderEngine(g, journal, lambda: self._dockserver_for(g), clock=self.clock,
                            horizon_h=self.config.horizon_h, state_dir=self.config.state_dir,
                            poll_interval_s=self.config.poll_interval_s)

    def run_once(self) -> list[CycleReport]:
        reports = [g.cycle() for g in self.gliders]
        self._send_events()
        if self.alerts is not None:
            self.alerts.check()
        return reports

    # --- the running engine ----------------------------------------------------------------

    def add_sink(self, sink: Callable[[ev.Event], None]) -> None:
        """`sink(event)` is called (from the main thread) for every journal decision from now on."""
        self._sinks.append(sink)

    def submit(self, name: str, glider: str | None = None, **args) -> Future:
        """Queue a command for the running engine; the Future's result is its Answer."""
        command = Command(name, glider, args)
        self._commands.put(command)
        return command.future

    def run(self, stop: threading.Event) -> None:
        self._stop = stop
        names = ", ".join(g.name for g in self.chosen)
        log.info("engine started for %s (journal %s, every %g s)", names, self.config.journal_path,
                 self.config.poll_interval_s)
        # The workers have their own journal connections (an SQLite connection belongs to one thread).
        for g in self.gliders:
            g.close()
        self.gliders = []
        self._workers = {g.name: _Worker(self, g) for g in self.chosen}
        for w in self._workers.values():
            w.start()
        try:
            while not stop.is_set():
                try:
                    command = self._commands.get(timeout=EVENT_TAIL_S)
                except queue.Empty:
                    command = None
                if command is not None:
                    self._handle(command)
                self._send_events()
                if self.alerts is not None:
                    self.alerts.check_if_due()
                for name, w in list(self._workers.items()):
                    if not w.is_alive() and not stop.is_set():
                        log.error("%s: the glider's worker stopped unexpectedly; restarting it", name)
                        self._workers[name] = _Worker(self, w.cfg)
                        self._workers[name].start()
        finally:
            stop.set()
            for w in self._workers.values():
                w.wake.set()
            for w in self._workers.values():
                w.join()
            self._send_events()
            while not self._commands.empty():
                self._commands.get_nowait().future.set_result(Answer(False, "the engine is stopping"))
        log.info("engine stopped cleanly")

    def _handle(self, command: Command) -> None:
        try:
            answer = self._answer(command)
        except pilot.Refused as exc:
            answer = Answer(False, str(exc))
        except Exception as exc:  # noqa: BLE001 - a bad command must not stop the engine
            log.debug("command %s failed", command.name, exc_info=True)
            answer = Answer(False, f"{command.name} failed: {type(exc).__name__}: {exc}")
        if not command.future.done():
            command.future.set_result(answer)

    def _answer(self, c: Command) -> Answer:
        if c.name not in COMMANDS:
            return Answer(False, f"unknown command {c.name!r} (one of {', '.join(COMMANDS)})")
        if c.name == "stop":
            self._stop.set()
            return Answer(True, "stopping after the cycles in progress")
        targets = [c.glider] if c.glider else [g.name for g in self.chosen]
        unknown = [t for t in targets if t not in self._workers]
        if unknown:
            return Answer(False, f"this engine does not fly {unknown[0]} (it flies {', '.join(self._workers)})")
        if c.name == "poll":
            for t in targets:
                self._workers[t].wake.set()
            return Answer(True, f"polling {', '.join(targets)} now")
        if len(targets) != 1:
            return Answer(False, f"{c.name}: say which glider ({', '.join(targets)})")
        name, now = targets[0], self.clock()
        by = str(c.args.get("by") or "a client")
        details: dict = {}
        if c.name == "mode":
            text = pilot.set_mode(self.journal, name, str(c.args.get("mode")), default=self.config.glider(name).mode,
                                  by=by, reason=str(c.args.get("reason") or ""), now=now)
        else:
            plan = pilot.approve(self.journal, name, c.args.get("plan_id"), by=by, now=now)
            text = f"plan #{plan.id} approved; uploading it now"
            details = {"plan_id": plan.id}
        self._workers[name].wake.set()
        return Answer(True, text, details)

    def _send_events(self) -> None:
        if self.journal is None:
            return
        try:
            rows = self.journal.decisions_since(self.last_event_id)
        except (sqlite3.Error, JournalError):
            return      # the workers report journal trouble; events resume when it clears
        for row in rows:
            self.last_event_id = row["id"]
            event = ev.from_decision(row)
            for sink in list(self._sinks):
                try:
                    sink(event)
                except Exception:  # noqa: BLE001 - one bad client must not stop the others
                    log.debug("an event sink failed", exc_info=True)

    def close(self) -> None:
        if self.report_refresher is not None:   # the report the last events asked for is still written
            self.report_refresher.close()
            self.report_refresher = None
        if self.alerts is not None:
            self.alerts.close()
            self.alerts = None
        for g in self.gliders:
            g.close(release=True)
        self.gliders.clear()
        if self.journal is not None:
            self.journal.close()
            self.journal = None
        for lock in self.locks:
            lock.release()
        self.locks.clear()


class _Worker(threading.Thread):
    """One glider's cycles, in a thread of its own: its journal connection, its dockserver backend."""

    def __init__(self, engine: Engine, cfg: GliderConfig):
        super().__init__(name=f"glider-{cfg.name}", daemon=True)
        self.engine, self.cfg = engine, cfg
        self.wake = threading.Event()
        self.cycles = 0

    def run(self) -> None:
        stop = self.engine._stop
        journal = glider = None
        try:
            while not stop.is_set():
                if glider is None:
                    try:
                        journal = Journal(self.engine.config.journal_path, create=False)
                        glider = self.engine._glider_engine(self.cfg, journal)
                    except (JournalError, sqlite3.Error, OSError) as exc:
                        log.error("%s: cannot open the journal: %s (retrying)", self.cfg.name, exc)
                        if journal is not None:
                            journal.close()
                        journal = None
                        stop.wait(self.engine.config.poll_interval_s)
                        continue
                glider.cycle()
                self.cycles += 1
                self.wake.wait(self.engine.config.poll_interval_s)
                self.wake.clear()
        finally:
            if glider is not None:
                glider.close(release=True)
            if journal is not None:
                journal.close()
