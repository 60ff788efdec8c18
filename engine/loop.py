"""The headless engine: one loop over every configured glider, until told to stop.

It takes each glider's lock (one engine per glider), opens the journal, builds a
dockserver backend per glider and runs their cycles every `poll_interval_s`.
The next poll is scheduled when the previous one ends, so a slow dockserver
never piles cycles up. Signals only set a flag; the loop finishes the cycle
it is in and stops cleanly.
"""
from __future__ import annotations

import logging
import sqlite3
import threading
from datetime import datetime, timezone
from typing import Callable

from engine.config import GeniosConfig, GliderConfig
from engine.dockserver.base import Dockserver
from engine.errors import StartupError
from engine.lock import GliderLock
from engine.cycle import CycleReport, GliderEngine
from engine.journal import Journal, JournalError

log = logging.getLogger("genios.engine")


def utc_now() -> datetime:
    return datetime.now(timezone.utc)


def dockserver_for(cfg: GliderConfig) -> Dockserver:
    """The backend a glider's configuration names (a local folder tree for now).

    Called inside the glider's cycle (lazily, and again after a failure), never at
    start-up: a dockserver that is missing makes its glider degraded, not the engine dead.
    """
    from engine.dockserver.local import LocalDockserver

    return LocalDockserver(cfg.dockserver.path, cfg.name)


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

    def open(self) -> "Engine":
        """Take the gliders' locks and open the journal; StartupError (one line) when it cannot."""
        chosen = [self.config.glider(n) for n in self._names] if self._names else list(self.config.gliders)
        try:
            for g in chosen:
                lock = GliderLock(self.config.state_dir, g.name)
                lock.acquire()
                self.locks.append(lock)
            self.journal = Journal(self.config.journal_path)
            for g in chosen:
                self.gliders.append(GliderEngine(
                    g, self.journal, lambda g=g: self._dockserver_for(g), clock=self.clock,
                    horizon_h=self.config.horizon_h, state_dir=self.config.state_dir,
                    poll_interval_s=self.config.poll_interval_s,
                ))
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
        return self

    def run_once(self) -> list[CycleReport]:
        return [g.cycle() for g in self.gliders]

    def run(self, stop: threading.Event) -> None:
        names = ", ".join(g.name for g in self.gliders)
        log.info("engine started for %s (journal %s, every %g s)", names, self.config.journal_path,
                 self.config.poll_interval_s)
        while not stop.is_set():
            self.run_once()
            stop.wait(self.config.poll_interval_s)
        log.info("engine stopped cleanly")

    def close(self) -> None:
        for g in self.gliders:
            g.close(release=True)
        self.gliders.clear()
        if self.journal is not None:
            self.journal.close()
            self.journal = None
        for lock in self.locks:
            lock.release()
        self.locks.clear()
