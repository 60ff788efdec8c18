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

from engine.journal.store import Journal
from engine.utc import parse_utc, utc_iso

log = logging.getLogger("genios.engine")

# Kinds of outage: the dockserver (cannot list, read or write), the journal (cannot be
# written: locked, full, read-only, gone), a conflict (another engine holds the glider, or
# to-glider holds a file GENIoS did not write) and the cycle itself (a bug or an input the
# engine could not handle; the next cycle retries).
DOCKSERVER = "dockserver"
JOURNAL = "journal"
CONFLICT = "conflict"
INTERNAL = "internal"
LABELS = {DOCKSERVER: "dockserver", JOURNAL: "journal", CONFLICT: "conflict", INTERNAL: "engine cycle"}


class Outages:
    """One glider's outage bookkeeping (one at a time: the first failing step of a cycle).

    The journal row is best effort: when the journal is what failed, the outage is kept
    in memory (and in the health file) and written to the journal once it can be.
    """

    def __init__(self, journal: Journal, glider: str):
        self.journal = journal
        self.glider = glider
        self._open: dict | None = None
        self._said: set[str] = set()
        try:
            self._open = journal.open_outage(glider)
        except Exception:  # noqa: BLE001 - an unreadable journal is itself the first outage
            self._open = None

    @property
    def current(self) -> dict | None:
        """The open outage (kind, started_at, cycles, first_error, last_error), or None."""
        return None if self._open is None else {k: v for k, v in self._open.items() if k != "id"}

    def failed(self, kind: str, error: str, now: datetime) -> None:
        """This cycle failed with `error`."""
        row = self._open
        if row is not None and row["kind"] != kind:
            self.cleared(now)   # a different trouble now: the old one is over
            row = None
        if row is None:
            self._open = row = {"id": None, "kind": kind, "started_at": utc_iso(now), "cycles": 1,
                                "first_error": error, "last_error": error}
            self._said = {error}
            log.error("%s: %s: %s (degraded; retrying every cycle, the next message is when it clears)",
                      self.glider, LABELS.get(kind, kind), error)
        else:
            row["cycles"] += 1
            row["last_error"] = error
            if error not in self._said and len(self._said) < 5:   # a new symptom, said once (a few at most)
                self._said.add(error)
                log.warning("%s: %s still failing, now: %s", self.glider, LABELS.get(kind, kind), error)
        self._record(row)

    def cleared(self, now: datetime) -> None:
        """This cycle worked: end the open outage, if any, saying how long it lasted."""
        row = self._open
        if row is None:
            return
        minutes = (now - parse_utc(row["started_at"])).total_seconds() / 60.0
        message = (f"{LABELS.get(row['kind'], row['kind'])} recovered after {row['cycles']} failed "
                   f"cycle{'s' if row['cycles'] != 1 else ''} ({minutes:.0f} min)")
        log.info("%s: %s", self.glider, message)
        self._open = None
        self._said = set()
        try:
            if row["id"] is None:
                row["id"] = self.journal.start_outage(self.glider, row["kind"], row["first_error"],
                                                      parse_utc(row["started_at"]))
            self.journal.end_outage(row["id"], now, row["cycles"], message)
        except Exception:  # noqa: BLE001 - history is best effort; the log line above was said
            log.debug("%s: could not journal the end of an outage", self.glider, exc_info=True)

    def _record(self, row: dict) -> None:
        try:
            if row["id"] is None:
                row["id"] = self.journal.start_outage(self.glider, row["kind"], row["first_error"],
                                                      parse_utc(row["started_at"]))
                if row["cycles"] > 1:
                    self.journal.continue_outage(row["id"], row["last_error"], row["cycles"])
            else:
                self.journal.continue_outage(row["id"], row["last_error"], row["cycles"])
        except Exception:  # noqa: BLE001 - the journal may be what is failing: try again next cycle
            pass
