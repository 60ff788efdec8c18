"""Outages: a failure that lasts many cycles is one event, told once when it starts and once when it ends.

A dockserver that is down answers every poll (360 an hour) with the same error; the
pilot needs one line saying it started, the glider marked degraded meanwhile, and
one line saying it is over ("recovered after 42 cycles, 7 min"). The journal keeps
one row per outage (`outages`), updated as it goes, so a restart mid-outage carries
on counting the same one.
"""
from __future__ import annotations

import logging
from datetime import datetime

from engine.store import Journal
from engine.utc import parse_utc, utc_iso

log = logging.getLogger("genios.engine")

# Kinds of outage: the dockserver (cannot list, read or write) and the cycle itself (a bug or
# an input the engine could not handle; the next cycle retries).
DOCKSERVER = "dockserver"
INTERNAL = "internal"
LABELS = {DOCKSERVER: "dockserver", INTERNAL: "engine cycle"}


class Outages:
    """One glider's outage bookkeeping (one at a time: the first failing step of a cycle)."""

    def __init__(self, journal: Journal, glider: str):
        self.journal = journal
        self.glider = glider
        row = journal.open_outage(glider)
        self._open: dict | None = row
        self._said: set[str] = set()

    @property
    def current(self) -> dict | None:
        """The open outage row (kind, started_at, cycles, first_error, last_error), or None."""
        return self._open

    def failed(self, kind: str, error: str, now: datetime) -> None:
        """This cycle failed with `error`."""
        row = self._open
        if row is not None and row["kind"] != kind:
            self.cleared(now)   # a different trouble now: the old one is over
            row = None
        if row is None:
            outage_id = self.journal.start_outage(self.glider, kind, error, now)
            self._open = {"id": outage_id, "kind": kind, "started_at": utc_iso(now), "cycles": 1,
                          "first_error": error, "last_error": error}
            self._said = {error}
            log.error("%s: %s: %s (degraded; retrying every cycle, the next message is when it clears)",
                      self.glider, LABELS.get(kind, kind), error)
            return
        row["cycles"] += 1
        row["last_error"] = error
        self.journal.continue_outage(row["id"], error, row["cycles"])
        if error not in self._said and len(self._said) < 5:   # a new symptom, said once (a few at most)
            self._said.add(error)
            log.warning("%s: %s still failing, now: %s", self.glider, LABELS.get(kind, kind), error)

    def cleared(self, now: datetime) -> None:
        """This cycle worked: end the open outage, if any, saying how long it lasted."""
        row = self._open
        if row is None:
            return
        minutes = (now - parse_utc(row["started_at"])).total_seconds() / 60.0
        message = (f"{LABELS.get(row['kind'], row['kind'])} recovered after {row['cycles']} failed "
                   f"cycle{'s' if row['cycles'] != 1 else ''} ({minutes:.0f} min)")
        self.journal.end_outage(row["id"], now, row["cycles"], message)
        log.info("%s: %s", self.glider, message)
        self._open = None
        self._said = set()
