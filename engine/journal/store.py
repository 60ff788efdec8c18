"""The journal: GENIoS's memory, in one SQLite file per state folder.

It holds every surfacing, flow estimate, plan and decision, and the mode of each
glider. It is what makes restarts safe: a surfacing already recorded is never
processed twice, and a plan already uploaded is never uploaded again.

SQLite in WAL mode with synchronous=FULL: a row that `commit()` returned for is
on disk, whatever kills the process next. The engine is the one writer of
surfacings and plans (it holds the glider lock); pilot commands (`genios mode
set`, `genios plan approve`) add their own small rows, which SQLite serialises;
readers (`engine status`, `plan list`) open it read-only.

A journal that is not ours is never replaced or silently started afresh: the file
carries GENIoS's SQLite application id and its schema version, and the state folder
keeps the journal's id in `.genios-journal-id`, so a journal that went missing,
was truncated, damaged, swapped for another deployment's or for some other SQLite
file is refused in one line (`JournalError`) saying what was found and what to do.
"""
from __future__ import annotations

import json
import math
import os
import sqlite3
import stat
import urllib.parse
import uuid
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import Any

from engine.files import write_atomically
from engine.slocum.surfacing import FIX_TIME_TOLERANCE_S, SensorReadings, same_fix_at
from engine.settings.modes import MODES
from engine.settings.planner import plan_word
from engine.utc import parse_utc, utc_iso

SCHEMA_VERSION = 3          # 2: outages, surfacings.rejected, application id; 3: alerts, alert_deliveries
APPLICATION_ID = 0x47454E49  # "GENI": PRAGMA application_id of every GENIoS journal
ID_MARKER = ".genios-journal-id"   # beside the journal: the id of the journal this state folder holds
LOST_NOTE = "JOURNAL-LOST.txt"     # beside the journal: it went missing under a running engine
ROW_CACHE = 5000             # decoded surfacing rows kept per connection (a year of 2 h dives)
BUSY_TIMEOUT_S = 5.0         # a locked journal fails the cycle (retried) instead of stalling every glider


class JournalError(Exception):
    """The journal cannot be used as it is: one line naming the file, what was found and what to do."""

# A plan's life. `uploading` is written BEFORE the upload starts (the intent), so a
# crash mid-upload is reconciled on restart by reading the remote file back.
PLAN_STATES = (
    "proposed",    # made and checked; the gate uploads it (autonomous) or holds it for the pilot (manual)
    "approved",    # the pilot approved it; the gate uploads it while it is still current
    "refused",     # failed a safety check: never uploaded
    "uploading",   # upload started (intent)
    "verified",    # in to-glider, read back with the same SHA-256
    "delivered",   # the glider took it (archived by the dockserver / logged as sent)
    "superseded",  # outdated (a newer surfacing, a newer plan) before the glider took it
    "withdrawn",   # removed from to-glider before the glider took it (outdated there)
    "withheld",    # never uploaded: dry run (recorded only), or made from a fix too old
)
# Where a plan may go from each state; anything else is a bug and raises. A plan never
# goes back (verified never becomes proposed again): a new surfacing gets a new plan.
PLAN_TRANSITIONS = {
    "proposed": ("approved", "uploading", "verified", "refused", "superseded", "withheld"),
    "approved": ("uploading", "verified", "refused", "superseded", "withheld"),
    "uploading": ("verified", "refused", "superseded", "withheld", "delivered"),
    "verified": ("delivered", "superseded", "withdrawn"),
    "refused": (), "delivered": (), "superseded": (), "withdrawn": (), "withheld": (),
}

# plans.controller holds the plan's planner (PlanRow.planner): the column keeps the name older engines
# read and write, so a journal opens in the engine on either side of the rename.
_SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS surfacings (
    id INTEGER PRIMARY KEY,
    glider TEXT NOT NULL,
    fix_time TEXT NOT NULL,
    fix_epoch REAL NOT NULL,
    lat REAL NOT NULL,
    lon REAL NOT NULL,
    log_file TEXT NOT NULL,
    recorded_at TEXT NOT NULL,
    predicted_lat REAL,
    predicted_lon REAL,
    predicted_from_plan INTEGER,
    data TEXT NOT NULL,
    rejected TEXT
);
CREATE INDEX IF NOT EXISTS surfacings_by_glider ON surfacings (glider, fix_epoch);
CREATE TABLE IF NOT EXISTS flow_estimates (
    id INTEGER PRIMARY KEY,
    glider TEXT NOT NULL,
    surfacing_id INTEGER NOT NULL REFERENCES surfacings (id),
    source TEXT NOT NULL,
    time TEXT NOT NULL,
    lat REAL NOT NULL,
    lon REAL NOT NULL,
    u_mps REAL NOT NULL,
    v_mps REAL NOT NULL,
    UNIQUE (surfacing_id, source)
);
CREATE TABLE IF NOT EXISTS plans (
    id INTEGER PRIMARY KEY,
    glider TEXT NOT NULL,
    surfacing_id INTEGER NOT NULL REFERENCES surfacings (id),
    created_at TEXT NOT NULL,
    controller TEXT NOT NULL,
    sha256 TEXT NOT NULL,
    goto_text TEXT NOT NULL,
    state TEXT NOT NULL,
    reason TEXT NOT NULL,
    target_index INTEGER NOT NULL,
    predicted_lat REAL,
    predicted_lon REAL,
    predicted_time TEXT,
    details TEXT NOT NULL,
    updated_at TEXT NOT NULL,
    UNIQUE (surfacing_id)
);
CREATE TABLE IF NOT EXISTS decisions (
    id INTEGER PRIMARY KEY,
    time TEXT NOT NULL,
    glider TEXT NOT NULL,
    kind TEXT NOT NULL,
    reason TEXT NOT NULL,
    plan_id INTEGER,
    details TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS modes (
    glider TEXT PRIMARY KEY,
    mode TEXT NOT NULL,
    changed_at TEXT NOT NULL,
    changed_by TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS glider_state (
    glider TEXT NOT NULL,
    key TEXT NOT NULL,
    value TEXT NOT NULL,
    PRIMARY KEY (glider, key)
);
CREATE TABLE IF NOT EXISTS outages (
    id INTEGER PRIMARY KEY,
    glider TEXT NOT NULL,
    kind TEXT NOT NULL,
    started_at TEXT NOT NULL,
    ended_at TEXT,
    cycles INTEGER NOT NULL,
    first_error TEXT NOT NULL,
    last_error TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS log_files (
    glider TEXT NOT NULL,
    name TEXT NOT NULL,
    identity TEXT NOT NULL,
    size INTEGER NOT NULL,
    complete INTEGER NOT NULL,
    mtime REAL,
    PRIMARY KEY (glider, name)
);
"""

# Schema 3 (engine.alerts): every alert message sent (append-only, like decisions), and its
# delivery through each channel (one row per alert and channel, updated at each attempt).
_ALERTS_SCHEMA = """
CREATE TABLE IF NOT EXISTS alerts (
    id INTEGER PRIMARY KEY,
    glider TEXT NOT NULL,
    kind TEXT NOT NULL,
    key TEXT NOT NULL,
    event TEXT NOT NULL,
    state TEXT NOT NULL,
    time TEXT NOT NULL,
    text TEXT NOT NULL,
    details TEXT NOT NULL
);
CREATE INDEX IF NOT EXISTS alerts_by_key ON alerts (glider, key, id);
CREATE TABLE IF NOT EXISTS alert_deliveries (
    id INTEGER PRIMARY KEY,
    alert_id INTEGER NOT NULL REFERENCES alerts (id),
    channel TEXT NOT NULL,
    state TEXT NOT NULL,
    attempts INTEGER NOT NULL,
    last_error TEXT,
    updated_at TEXT NOT NULL,
    UNIQUE (alert_id, channel)
);
"""
ALERT_DELIVERY_STATES = ("pending", "delivered", "failed")



@dataclass(frozen=True)
class SurfacingRow(SensorReadings):
    id: int
    glider: str
    fix_time: datetime
    lat: float
    lon: float
    log_file: str
    recorded_at: datetime
    predicted_lat: float | None
    predicted_lon: float | None
    data: dict
    rejected: str | None = None     # why this fix is never planned from (None: it may be)
    predicted_from_plan: int | None = None  # the plan (flown before this fix) whose prediction is predicted_lat/lon

    def sensor(self, name: str) -> dict:
        """A journaled sensor line, {"value", "unit", "age_s"} ({} when the glider did not report it)."""
        found = ((self.data or {}).get("sensors") or {}).get(name)
        return found if isinstance(found, dict) else {}

    def sensor_value(self, name: str) -> float | None:
        value = self.sensor(name).get("value")
        return value if isinstance(value, (int, float)) and not isinstance(value, bool) else None

    def numeric_sensors(self) -> dict[str, tuple[float, str]]:
        """Every sensor reported with a number: name -> (value, unit)."""
        names = ((self.data or {}).get("sensors") or {})
        return {name: (value, str(self.sensor(name).get("unit") or "")) for name in names
                if (value := self.sensor_value(name)) is not None}


@dataclass(frozen=True)
class PlanRow:
    id: int
    glider: str
    surfacing_id: int
    created_at: datetime
    planner: str             # naive | track | astar: what made it (rows written as "genios" read as track)
    sha256: str
    goto_text: str
    state: str
    reason: str
    target_index: int
    predicted_lat: float | None
    predicted_lon: float | None
    predicted_time: datetime | None
    details: dict
    updated_at: datetime


class Journal:
    """One SQLite journal. Every method commits before it returns.

    `Journal(path)` opens (or creates) the engine's journal; `create=False` opens an
    existing one for a pilot command's small writes; `readonly=True` opens it for
    reading only (a pilot account that cannot write still reads status).
    """

    def __init__(self, path: Path | str, *, create: bool = True, readonly: bool = False):
        self.path = Path(path)
        self.readonly = readonly
        existed = _check_file(self.path, create=create and not readonly)
        if not existed and not readonly:
            try:
                self.path.parent.mkdir(parents=True, exist_ok=True)
            except OSError as exc:
                raise JournalError(f"cannot create the state folder {self.path.parent}: {exc.strerror or exc}") from None
        try:
            self._db = _connect(self.path, readonly)
        except sqlite3.OperationalError as exc:
            raise JournalError(f"cannot open the journal {self.path}: {exc}") from None
        except sqlite3.DatabaseError as exc:
            raise _unreadable(self.path, exc) from None
        try:
            self._db.row_factory = sqlite3.Row
            if existed:
                self._check_ours()
            if not readonly:
                self._db.execute("PRAGMA journal_mode=WAL")
                self._db.execute("PRAGMA synchronous=FULL")
                self._db.execute("PRAGMA foreign_keys=ON")
                self._migrate()
                self._claim_folder(existed)
        except sqlite3.DatabaseError as exc:
            self._db.close()
            raise _unreadable(self.path, exc) from None
        except BaseException:
            self._db.close()
            raise
        st = self.path.stat()
        self._identity = (st.st_dev, st.st_ino)
        self._rows: dict[tuple, SurfacingRow] = {}
        self._real_path = os.path.realpath(self.path)

    # --- is it ours, and is it still there ---------------------------------------------

    def _check_ours(self) -> None:
        app_id = self._db.execute("PRAGMA application_id").fetchone()[0]
        tables = {r[0] for r in self._db.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
        if app_id != APPLICATION_ID:
            legacy = app_id == 0 and {"meta", "surfacings", "plans"} <= tables  # made before the id existed
            # A journal whose creation was cut short (killed between SQLite writing the file's
            # header and the schema) holds nothing: it may be made now, unless the folder says
            # it once held a journal.
            unfinished = app_id == 0 and not tables and not _read_marker(self.path.parent / ID_MARKER)
            if unfinished and self.readonly:
                raise JournalError(f"no journal at {self.path} yet: the engine is creating it")
            if not (legacy or unfinished):
                raise JournalError(f"{self.path} is an SQLite database but not a GENIoS journal (application id "
                                   f"{app_id:#x}, tables: {', '.join(sorted(tables)) or 'none'}): point state_dir "
                                   "elsewhere, or move the file aside")
        version = self._db.execute("SELECT value FROM meta WHERE key = 'schema_version'").fetchone() \
            if "meta" in tables else None
        version = int(version[0]) if version is not None else 0
        if version > SCHEMA_VERSION:
            raise JournalError(f"the journal {self.path} was written by a newer GENIoS (schema {version}, this one "
                               f"reads up to {SCHEMA_VERSION}): upgrade GENIoS")
        marker = self.path.parent / ID_MARKER
        ours = _read_marker(marker)
        theirs = self._db.execute("SELECT value FROM meta WHERE key = 'journal_id'").fetchone() \
            if "meta" in tables else None
        if ours and theirs and ours != theirs[0]:
            raise JournalError(f"the journal {self.path} (id {theirs[0]}) is not the one this state folder held "
                               f"(id {ours}, {marker}): restore the right journal, or move the folder aside")

    def _migrate(self) -> None:
        """Bring an older journal forward (and give a new one its schema), in one transaction."""
        with self._tx():
            for statement in _SCHEMA.split(";"):
                if statement.strip():
                    self._db.execute(statement)
            columns = {r[1] for r in self._db.execute("PRAGMA table_info(surfacings)")}
            if "rejected" not in columns:   # schema 1
                self._db.execute("ALTER TABLE surfacings ADD COLUMN rejected TEXT")
            columns = {r[1] for r in self._db.execute("PRAGMA table_info(log_files)")}
            if "mtime" not in columns:      # schema 1
                self._db.execute("ALTER TABLE log_files ADD COLUMN mtime REAL")
            for statement in _ALERTS_SCHEMA.split(";"):   # schema 2 and older
                if statement.strip():
                    self._db.execute(statement)
            self._db.execute("INSERT OR REPLACE INTO meta (key, value) VALUES ('schema_version', ?)",
                             (str(SCHEMA_VERSION),))
            self._db.execute(f"PRAGMA application_id = {APPLICATION_ID}")

    def _claim_folder(self, existed: bool) -> None:
        """Give the journal an id and note it beside the journal, so a missing journal is noticed."""
        row = self._db.execute("SELECT value FROM meta WHERE key = 'journal_id'").fetchone()
        if row is None:
            journal_id = uuid.uuid4().hex
            self._db.execute("INSERT INTO meta (key, value) VALUES ('journal_id', ?)", (journal_id,))
        else:
            journal_id = row[0]
        marker = self.path.parent / ID_MARKER
        if _read_marker(marker) != journal_id:
            _write_marker(marker, journal_id)
        self.journal_id = journal_id

    @property
    def id(self) -> str:
        row = self._db.execute("SELECT value FROM meta WHERE key = 'journal_id'").fetchone()
        return row[0] if row else ""

    def check_still_there(self) -> None:
        """JournalError if the file was removed, replaced or truncated under us (writes would go nowhere).

        It also leaves a note beside the journal (LOST_NOTE): whatever SQLite writes back
        into the file when this connection closes may be incomplete, so the next start
        refuses until a pilot has restored the journal and removed the note.
        """
        try:
            st = self.path.stat()
            what = ("replaced" if (st.st_dev, st.st_ino) != self._identity else
                    "truncated" if st.st_size == 0 else None)
        except FileNotFoundError:
            what = "removed"
        if what is None:
            open_files = _open_files()      # listed once for both checks
            lost = _writes_lost(self._real_path, open_files)
            if lost is None:
                lock = _lock_lost(self._real_path, self._identity, open_files)
                if lock is not None:    # nothing lost yet: a restart takes the locks again
                    raise JournalError(f"{lock}: restart the engine (nothing is uploaded until then)")
                return
            what = lost
        message = f"the journal {self.path} was {what} while the engine ran"
        note = self.path.parent / LOST_NOTE
        if not note.exists():
            try:
                note.write_text(f"{message} (noticed {utc_iso(datetime.now(timezone.utc))})\n", encoding="utf-8")
            except OSError:
                pass
        raise JournalError(f"{message}: stop the engine and restore it (nothing is uploaded until then)")

    def transaction(self):
        """Several writes that stand or fall together (nestable)."""
        return self._tx()

    def close(self) -> None:
        self._db.close()

    def _tx(self):
        return _Transaction(self._db)

    # --- surfacings -------------------------------------------------------------

    def find_surfacing(self, glider: str, fix_time: datetime, lat: float, lon: float) -> SurfacingRow | None:
        """The recorded surfacing that is this fix (`engine.slocum.surfacing.same_fix_at`), if any."""
        epoch = fix_time.timestamp()
        for row in self._db.execute(
            "SELECT * FROM surfacings WHERE glider = ? AND fix_epoch BETWEEN ? AND ? ORDER BY id",
            (glider, epoch - FIX_TIME_TOLERANCE_S, epoch + FIX_TIME_TOLERANCE_S),
        ):
            if same_fix_at(row["fix_epoch"], row["lat"], row["lon"], epoch, lat, lon):
                return _surfacing_row(row, self.path)
        return None

    def record_surfacing(
        self, glider: str, fix_time: datetime, lat: float, lon: float, log_file: str,
        data: dict, recorded_at: datetime, *, rejected: str | None = None,
    ) -> tuple[SurfacingRow, bool]:
        """Insert a surfacing unless the same fix is known; returns (row, is_new).

        A known surfacing gets its data refreshed (later dialogs add the waypoint
        line, the mission name, newer sensor values) but keeps its identity.
        `rejected` says why a fix is kept but never planned from (a clock in the future).
        """
        with self._tx():
            known = self.find_surfacing(glider, fix_time, lat, lon)
            if known is not None:
                self._db.execute("UPDATE surfacings SET data = ? WHERE id = ?", (_dumps(data), known.id))
                return self.surfacing(known.id), False
            cur = self._db.execute(
                "INSERT INTO surfacings (glider, fix_time, fix_epoch, lat, lon, log_file, recorded_at, data, rejected)"
                " VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)",
                (glider, utc_iso(fix_time), fix_time.timestamp(), lat, lon, log_file,
                 utc_iso(recorded_at), _dumps(data), rejected),
            )
            return self.surfacing(cur.lastrowid), True

    def set_surfacing_prediction(self, surfacing_id: int, lat: float, lon: float, plan_id: int) -> None:
        self._db.execute(
            "UPDATE surfacings SET predicted_lat = ?, predicted_lon = ?, predicted_from_plan = ? WHERE id = ?",
            (lat, lon, plan_id, surfacing_id),
        )

    def surfacing(self, surfacing_id: int) -> SurfacingRow:
        row = self._db.execute("SELECT * FROM surfacings WHERE id = ?", (surfacing_id,)).fetchone()
        return _surfacing_row(row, self.path)

    def surfacings(self, glider: str, limit: int | None = None, *, rejected: bool | None = None) -> list[SurfacingRow]:
        """Oldest first; with `limit`, the most recent `limit` of them.

        `rejected` None: all; False: only the fixes planning may use; True: only the rejected.
        """
        sql = "SELECT * FROM surfacings WHERE glider = ?"
        if rejected is not None:
            sql += " AND rejected IS NOT NULL" if rejected else " AND rejected IS NULL"
        sql += " ORDER BY fix_epoch DESC, id DESC"
        args: tuple = (glider,)
        if limit is not None:
            sql += " LIMIT ?"
            args = (glider, limit)
        return [self._decoded(r) for r in reversed(self._db.execute(sql, args).fetchall())]

    def _decoded(self, row: sqlite3.Row) -> SurfacingRow:
        """A surfacing row, decoded once: the cycle, the planner and the learners read the same rows
        many times over, and decoding their JSON was most of a replay's time. Keyed by every column,
        so a row refreshed since is decoded again. Read-only for callers (rows are shared)."""
        key = tuple(row)
        found = self._rows.get(key)
        if found is None:
            if len(self._rows) >= ROW_CACHE:
                self._rows.clear()
            found = self._rows[key] = _surfacing_row(row, self.path)
        return found

    def last_surfacing(self, glider: str) -> SurfacingRow | None:
        """The newest fix planning may use (rejected ones are history, never "the latest")."""
        rows = self.surfacings(glider, limit=1, rejected=False)
        return rows[0] if rows else None

    # --- flow estimates -----------------------------------------------------------

    def record_flow_estimate(
        self, glider: str, surfacing_id: int, source: str, time: datetime,
        lat: float, lon: float, u_mps: float, v_mps: float,
    ) -> None:
        self._db.execute(
            "INSERT OR REPLACE INTO flow_estimates (glider, surfacing_id, source, time, lat, lon, u_mps, v_mps)"
            " VALUES (?, ?, ?, ?, ?, ?, ?, ?)",
            (glider, surfacing_id, source, utc_iso(time), lat, lon, u_mps, v_mps),
        )

    def flow_estimates(self, glider: str, source: str | None = None) -> list[dict]:
        sql = "SELECT * FROM flow_estimates WHERE glider = ?"
        args: list[Any] = [glider]
        if source is not None:
            sql += " AND source = ?"
            args.append(source)
        return [_flow_estimate_row(r, self.path) for r in self._db.execute(sql + " ORDER BY time, id", args)]

    # --- plans --------------------------------------------------------------------

    def plan_for_surfacing(self, surfacing_id: int) -> PlanRow | None:
        row = self._db.execute("SELECT * FROM plans WHERE surfacing_id = ?", (surfacing_id,)).fetchone()
        return None if row is None else _plan_row(row, self.path)

    def record_plan(
        self, glider: str, surfacing_id: int, *, created_at: datetime, planner: str, sha256: str,
        goto_text: str, state: str, reason: str, target_index: int,
        predicted: tuple[float, float, datetime] | None, details: dict,
    ) -> PlanRow:
        if state not in ("proposed", "refused"):
            raise ValueError(f"a new plan is proposed or refused, not {state}")
        plat, plon, ptime = predicted if predicted else (None, None, None)
        with self._tx():
            cur = self._db.execute(
                "INSERT INTO plans (glider, surfacing_id, created_at, controller, sha256, goto_text, state,"
                " reason, target_index, predicted_lat, predicted_lon, predicted_time, details, updated_at)"
                " VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                (glider, surfacing_id, utc_iso(created_at), planner, sha256, goto_text, state, reason,
                 target_index, plat, plon, None if ptime is None else utc_iso(ptime), _dumps(details),
                 utc_iso(created_at)),
            )
            plan_id = cur.lastrowid
            self._add_decision(created_at, glider, f"plan {state}", reason, plan_id, {"sha256": sha256})
        return self.plan(plan_id)

    def set_plan_state(self, plan_id: int, state: str, reason: str, at: datetime, **details: Any) -> PlanRow:
        """Move a plan to `state`, writing the decision in the same transaction.

        Only the moves in PLAN_TRANSITIONS are allowed (ValueError otherwise).
        """
        _check_state(state)
        with self._tx():
            plan = self.plan(plan_id)
            if state not in PLAN_TRANSITIONS[plan.state]:
                raise ValueError(f"plan {plan_id} cannot go from {plan.state} to {state}")
            self._db.execute(
                "UPDATE plans SET state = ?, reason = ?, updated_at = ? WHERE id = ?",
                (state, reason, utc_iso(at), plan_id),
            )
            self._add_decision(at, plan.glider, f"plan {state}", reason, plan_id, details)
        return self.plan(plan_id)

    def plan(self, plan_id: int) -> PlanRow:
        row = self._db.execute("SELECT * FROM plans WHERE id = ?", (plan_id,)).fetchone()
        if row is None:
            raise KeyError(f"no plan {plan_id} in the journal {self.path}")
        return _plan_row(row, self.path)

    def plans(self, glider: str, states: tuple[str, ...] | None = None, *,
              damaged: list[DamagedRow] | None = None) -> list[PlanRow]:
        """Oldest first. A damaged row is DamagedRow, or with `damaged` (a listing) left out and added to it."""
        sql = "SELECT * FROM plans WHERE glider = ?"
        args: list[Any] = [glider]
        if states:
            sql += f" AND state IN ({','.join('?' * len(states))})"
            args.extend(states)
        out = []
        for r in self._db.execute(sql + " ORDER BY id", args):
            try:
                out.append(_plan_row(r, self.path))
            except DamagedRow as exc:
                if damaged is None:
                    raise
                damaged.append(exc)
        return out

    def knows_plan_sha(self, glider: str, sha256: str) -> bool:
        """Did GENIoS write this goto file for this glider (any plan, any state)?"""
        return self._db.execute("SELECT 1 FROM plans WHERE glider = ? AND sha256 = ? LIMIT 1",
                                (glider, sha256)).fetchone() is not None

    def plan_states(self, glider: str, limit: int) -> list[tuple[int, str, str]]:
        """(id, state, reason) of the newest `limit` plans, newest first (lean: no goto text)."""
        return [tuple(r) for r in self._db.execute(
            "SELECT id, state, reason FROM plans WHERE glider = ? ORDER BY id DESC LIMIT ?", (glider, limit))]

    def last_plan(self, glider: str) -> PlanRow | None:
        row = self._db.execute("SELECT * FROM plans WHERE glider = ? ORDER BY id DESC LIMIT 1", (glider,)).fetchone()
        return None if row is None else _plan_row(row, self.path)

    # --- decisions (append-only audit log) -------------------------------------------

    def record_decision(
        self, at: datetime, glider: str, kind: str, reason: str, plan_id: int | None = None, **details: Any
    ) -> None:
        self._add_decision(at, glider, kind, reason, plan_id, details)

    def _add_decision(self, at, glider, kind, reason, plan_id, details) -> None:
        self._db.execute(
            "INSERT INTO decisions (time, glider, kind, reason, plan_id, details) VALUES (?, ?, ?, ?, ?, ?)",
            (utc_iso(at), glider, kind, reason, plan_id, _dumps(details)),
        )

    def decisions_since(self, after_id: int, limit: int = 1000) -> list[dict]:
        """Decisions newer than `after_id`, oldest first: the engine's event stream (engine.journal.events)."""
        return [dict(r) for r in self._db.execute(
            "SELECT * FROM decisions WHERE id > ? ORDER BY id LIMIT ?", (after_id, limit))]

    def last_decision_id(self) -> int:
        row = self._db.execute("SELECT max(id) FROM decisions").fetchone()
        return int(row[0] or 0)

    def decisions(self, glider: str | None = None, kind: str | None = None) -> list[dict]:
        sql, args = "SELECT * FROM decisions WHERE 1=1", []
        if glider is not None:
            sql += " AND glider = ?"
            args.append(glider)
        if kind is not None:
            sql += " AND kind = ?"
            args.append(kind)
        return [_decision_row(r, self.path) for r in self._db.execute(sql + " ORDER BY id", args)]

    # --- modes and per-glider state ------------------------------------------------------

    def mode(self, glider: str) -> str | None:
        row = self._db.execute("SELECT mode FROM modes WHERE glider = ?", (glider,)).fetchone()
        return None if row is None else row["mode"]

    def set_mode(self, glider: str, mode: str, at: datetime, by: str, reason: str = "") -> bool:
        """Persist the glider's mode; returns False if it already was `mode`."""
        if mode not in MODES:
            raise ValueError(f"unknown mode {mode!r}: expected one of {', '.join(MODES)}")
        with self._tx():
            old = self.mode(glider)
            if old == mode:
                return False
            self._db.execute(
                "INSERT OR REPLACE INTO modes (glider, mode, changed_at, changed_by) VALUES (?, ?, ?, ?)",
                (glider, mode, utc_iso(at), by),
            )
            self._add_decision(at, glider, "mode", reason or f"mode {old or 'unset'} -> {mode} by {by}",
                               None, {"from": old, "to": mode, "by": by})
        return True

    def get_state(self, glider: str, key: str, default: Any = None) -> Any:
        row = self._db.execute(
            "SELECT value FROM glider_state WHERE glider = ? AND key = ?", (glider, key)
        ).fetchone()
        return default if row is None else _state_value(row, self.path, glider, key)

    def set_state(self, glider: str, key: str, value: Any) -> None:
        self._db.execute(
            "INSERT OR REPLACE INTO glider_state (glider, key, value) VALUES (?, ?, ?)",
            (glider, key, _dumps(value)),
        )

    # --- outages: one row per outage, however many cycles it lasts ------------------------

    def open_outage(self, glider: str) -> dict | None:
        row = self._db.execute(
            "SELECT * FROM outages WHERE glider = ? AND ended_at IS NULL ORDER BY id DESC LIMIT 1", (glider,)
        ).fetchone()
        return None if row is None else dict(row)

    def start_outage(self, glider: str, kind: str, error: str, at: datetime) -> int:
        with self._tx():
            cur = self._db.execute(
                "INSERT INTO outages (glider, kind, started_at, ended_at, cycles, first_error, last_error)"
                " VALUES (?, ?, ?, NULL, 1, ?, ?)", (glider, kind, utc_iso(at), error, error))
            self._add_decision(at, glider, f"{kind} outage", error, None, {"outage_id": cur.lastrowid})
            return cur.lastrowid

    def continue_outage(self, outage_id: int, error: str, cycles: int) -> None:
        self._db.execute("UPDATE outages SET last_error = ?, cycles = ? WHERE id = ?", (error, cycles, outage_id))

    def end_outage(self, outage_id: int, at: datetime, cycles: int, message: str) -> None:
        with self._tx():
            row = self._db.execute("SELECT glider, kind FROM outages WHERE id = ?", (outage_id,)).fetchone()
            self._db.execute("UPDATE outages SET ended_at = ?, cycles = ? WHERE id = ?",
                             (utc_iso(at), cycles, outage_id))
            self._add_decision(at, row["glider"], f"{row['kind']} recovered", message, None,
                               {"outage_id": outage_id})

    def outages(self, glider: str) -> list[dict]:
        return [dict(r) for r in self._db.execute("SELECT * FROM outages WHERE glider = ? ORDER BY id", (glider,))]

    # --- alerts (engine.alerts): every message sent, and its delivery through each channel ------

    def fixes(self, glider: str, after_id: int = 0) -> list[tuple[int, float, float, float]]:
        """(surfacing id, fix time POSIX s, lat, lon) of every fix with a larger id, by id: the track, lean."""
        return [tuple(r) for r in self._db.execute(
            "SELECT id, fix_epoch, lat, lon FROM surfacings WHERE glider = ? AND id > ? ORDER BY id",
            (glider, after_id))]

    def record_alert(self, glider: str, kind: str, key: str, event: str, state: str, text: str, at: datetime,
                     details: dict, channels: list[str]) -> int:
        """Append one alert message, with a pending delivery for each channel, in one transaction."""
        with self._tx():
            cur = self._db.execute(
                "INSERT INTO alerts (glider, kind, key, event, state, time, text, details)"
                " VALUES (?, ?, ?, ?, ?, ?, ?, ?)", (glider, kind, key, event, state, utc_iso(at), text, _dumps(details)))
            for channel in channels:
                self._db.execute(
                    "INSERT INTO alert_deliveries (alert_id, channel, state, attempts, last_error, updated_at)"
                    " VALUES (?, ?, 'pending', 0, NULL, ?)", (cur.lastrowid, channel, utc_iso(at)))
            return cur.lastrowid

    def open_alerts(self, glider: str | None = None) -> list[dict]:
        """The newest message of each (glider, key) whose trouble has not been cleared, oldest first."""
        sql = ("SELECT a.* FROM alerts a JOIN (SELECT max(id) AS id FROM alerts WHERE kind != 'test'"
               " GROUP BY glider, key) newest ON a.id = newest.id WHERE a.state != 'cleared'")
        args: tuple = ()
        if glider is not None:
            sql += " AND a.glider = ?"
            args = (glider,)
        return [_alert_row(r, self.path) for r in self._db.execute(sql + " ORDER BY a.id", args)]

    def alerts(self, glider: str | None = None, limit: int | None = None) -> list[dict]:
        """Alert messages oldest first (the newest `limit`), each with its deliveries."""
        sql, args = "SELECT * FROM alerts", []
        if glider is not None:
            sql += " WHERE glider = ?"
            args.append(glider)
        sql += " ORDER BY id DESC"
        if limit is not None:
            sql += " LIMIT ?"
            args.append(limit)
        rows = [_alert_row(r, self.path) for r in reversed(self._db.execute(sql, args).fetchall())]
        if rows:
            by_id = {r["id"]: r for r in rows}
            for r in rows:
                r["deliveries"] = []
            marks = ",".join("?" * len(by_id))
            for d in self._db.execute(f"SELECT * FROM alert_deliveries WHERE alert_id IN ({marks}) ORDER BY id",
                                      list(by_id)):
                by_id[d["alert_id"]]["deliveries"].append(dict(d))
        return rows

    def alert(self, alert_id: int) -> dict:
        row = self._db.execute("SELECT * FROM alerts WHERE id = ?", (alert_id,)).fetchone()
        if row is None:
            raise KeyError(f"no alert {alert_id} in the journal {self.path}")
        return _alert_row(row, self.path)

    def pending_deliveries(self, gliders: list[str] | None = None) -> list[dict]:
        """Deliveries not yet made nor given up (each with its alert's row as `alert`), oldest first."""
        rows = self._db.execute(
            "SELECT d.*, a.glider AS glider FROM alert_deliveries d JOIN alerts a ON a.id = d.alert_id"
            " WHERE d.state = 'pending' ORDER BY d.id").fetchall()
        out = []
        for r in rows:
            if gliders is None or r["glider"] in gliders:
                out.append(dict(r, alert=self.alert(r["alert_id"])))
        return out

    def record_delivery(self, alert_id: int, channel: str, state: str, attempts: int, error: str | None,
                        at: datetime) -> None:
        if state not in ALERT_DELIVERY_STATES:
            raise ValueError(f"unknown delivery state {state!r}")
        self._db.execute(
            "INSERT INTO alert_deliveries (alert_id, channel, state, attempts, last_error, updated_at)"
            " VALUES (?, ?, ?, ?, ?, ?) ON CONFLICT (alert_id, channel) DO UPDATE SET state = excluded.state,"
            " attempts = excluded.attempts, last_error = excluded.last_error, updated_at = excluded.updated_at",
            (alert_id, channel, state, attempts, error, utc_iso(at)))

    # --- log files already read -----------------------------------------------------------

    def log_file_complete(self, glider: str, name: str, identity: str, size: int,
                          mtime: float | None = None) -> bool:
        """Was this log read to its end already, and is it unchanged since (identity, size, time)?"""
        row = self._db.execute(
            "SELECT identity, size, complete, mtime FROM log_files WHERE glider = ? AND name = ?", (glider, name)
        ).fetchone()
        if not row or row["complete"] != 1 or row["identity"] != identity or row["size"] != size:
            return False
        return mtime is None or row["mtime"] is None or row["mtime"] == mtime   # touched since: read it again

    def record_log_file(self, glider: str, name: str, identity: str, size: int, complete: bool,
                        mtime: float | None = None) -> None:
        self._db.execute(
            "INSERT OR REPLACE INTO log_files (glider, name, identity, size, complete, mtime) VALUES (?, ?, ?, ?, ?, ?)",
            (glider, name, identity, size, int(complete), mtime),
        )


def _check_file(path: Path, *, create: bool) -> bool:
    """Does a journal file exist here (and look like SQLite)? JournalError if it must not be used."""
    marker = path.parent / ID_MARKER
    lost = path.parent / LOST_NOTE
    try:
        said = lost.read_text(encoding="utf-8", errors="replace").strip()
    except OSError:
        said = ""
    if said:
        raise JournalError(f"{said}: what is there now may be incomplete; restore the journal from a backup, then "
                           f"remove {lost}")
    try:
        st = path.stat()
    except FileNotFoundError:
        held = _read_marker(marker)
        if held:
            raise JournalError(f"the journal {path} is missing, but this state folder held one (id {held}): "
                               f"restore it from a backup, or move {path.parent} aside to start a new "
                               "deployment") from None
        if not create:
            raise JournalError(f"no journal at {path}: the engine has not run with this state folder") from None
        return False
    except NotADirectoryError:
        raise JournalError(f"the state folder {path.parent} is not a folder") from None
    except OSError as exc:
        raise JournalError(f"cannot reach the journal {path}: {exc.strerror or exc}") from None
    if not stat.S_ISREG(st.st_mode):
        raise JournalError(f"the journal {path} is not a regular file")
    if st.st_size == 0:
        if _read_marker(marker):
            raise JournalError(f"the journal {path} is empty (0 bytes: truncated?): restore it from a backup, or "
                               "move it aside to start a new journal")
        if not create:   # SQLite writes a new file's header a moment after creating it
            raise JournalError(f"no journal at {path} yet: the engine is creating it")
        return False
    # Whether it is an SQLite file at all is SQLite's to say first (SQLITE_NOTADB on the first
    # read): a plain open() and close() of a good journal here would drop every POSIX lock this
    # process's SQLite connections hold on it, and the next reader to close would delete the WAL.
    return True


# What keeps the engine's writes visible to every other process is SQLite's POSIX locks, and
# those belong to the process: closing any descriptor on the journal file that SQLite did not
# open drops them all, and the next process to close its connection then checkpoints and
# deletes the WAL under us. The engine never does that (see _check_file); these two checks,
# on Linux, make sure nothing else in its process did, before the engine acts on what it wrote.

def _open_files() -> dict[str, str]:
    """This process's descriptors and the path each is open on (empty where Linux cannot say)."""
    try:
        fds = os.listdir("/proc/self/fd")
    except OSError:
        return {}
    named = {}
    for fd in fds:
        try:
            named[fd] = os.readlink(f"/proc/self/fd/{fd}")
        except OSError:
            continue
    return named


def _writes_lost(real_path: str, open_files: dict[str, str]) -> str | None:
    """Why this process's journal writes no longer reach the file others read (None: they do)."""
    deleted = {f"{real_path}-wal (deleted)", f"{real_path}-shm (deleted)"}
    if any(path in deleted for path in open_files.values()):
        return ("left writing into its deleted write-ahead log (another program removed it: the engine's "
                "writes since are lost to every other reader)")
    return None


def _lock_lost(real_path: str, identity: tuple[int, int], open_files: dict[str, str]) -> str | None:
    """Why this process no longer holds its lock on the journal (None: it does, or Linux cannot say).

    The journal's own descriptors' fdinfo lists the locks this process holds on it (a few lines); the
    machine's /proc/locks, every lock there is, is read only when they show none."""
    dev, ino = identity
    where = f"{os.major(dev):02x}:{os.minor(dev):02x}:{ino}"
    pid = str(os.getpid())
    for fd in (fd for fd, path in open_files.items() if path == real_path):
        try:
            with open(f"/proc/self/fdinfo/{fd}", encoding="ascii", errors="replace") as f:
                if any(_is_our_lock(line.removeprefix("lock:"), pid, where) for line in f if line.startswith("lock:")):
                    return None
        except OSError:
            continue
    try:
        with open("/proc/locks", encoding="ascii", errors="replace") as f:
            table = f.read()
    except OSError:
        return None
    if any(_is_our_lock(line, pid, where) for line in table.splitlines()):
        return None
    return (f"the engine holds no lock on the journal {real_path} (something in its process opened the file "
            "outside SQLite), so another program could delete its write-ahead log")


def _is_our_lock(line: str, pid: str, where: str) -> bool:
    """A lock table line ("1: POSIX  ADVISORY  READ 4242 fe:00:2154547 1073741826 1073742335") of `pid` on `where`."""
    fields = line.split()
    return len(fields) >= 6 and fields[4] == pid and fields[5] == where


def _unreadable(path: Path, exc: sqlite3.DatabaseError) -> JournalError:
    if getattr(exc, "sqlite_errorname", "") == "SQLITE_NOTADB" and not _has_sqlite_header(path):
        return JournalError(f"{path} is not an SQLite file, so not a GENIoS journal: restore it from a backup, or "
                            "move it aside")
    return JournalError(f"the journal {path} is damaged or not a database ({exc}): restore it from a backup, or "
                        "move it aside to start a new journal")


def _has_sqlite_header(path: Path) -> bool:
    """Only once SQLite has refused the file: then no connection of ours holds locks on it worth keeping."""
    try:
        with open(path, "rb") as f:
            return f.read(16) == b"SQLite format 3\x00"
    except OSError:
        return False


def _connect(path: Path, readonly: bool) -> sqlite3.Connection:
    # One Journal is used by one thread at a time, but not always the thread that opened it (an
    # engine is opened, then run in another thread): hence check_same_thread=False.
    if not readonly:
        return sqlite3.connect(str(path), timeout=BUSY_TIMEOUT_S, isolation_level=None, check_same_thread=False)
    uri = f"file:{urllib.parse.quote(str(path.resolve()))}?mode=ro"
    db = sqlite3.connect(uri, uri=True, timeout=BUSY_TIMEOUT_S, isolation_level=None, check_same_thread=False)
    try:
        db.execute("SELECT count(*) FROM sqlite_master").fetchone()
        return db
    except sqlite3.OperationalError:
        # WAL needs its -shm file; a reader that may not create it (a read-only folder) reads the
        # file as it stands instead.
        db.close()
        return sqlite3.connect(uri + "&immutable=1", uri=True, isolation_level=None, check_same_thread=False)


def _read_marker(marker: Path) -> str:
    try:
        return marker.read_text(encoding="ascii").strip()
    except (OSError, UnicodeDecodeError):
        return ""


def _write_marker(marker: Path, journal_id: str) -> None:
    write_atomically(marker, journal_id + "\n")


class _Transaction:
    """BEGIN IMMEDIATE ... COMMIT, nestable (inner blocks join the outer one)."""

    def __init__(self, db: sqlite3.Connection):
        self._db = db
        self._outer = False

    def __enter__(self):
        if not self._db.in_transaction:
            self._db.execute("BEGIN IMMEDIATE")
            self._outer = True
        return self

    def __exit__(self, exc_type, exc, tb):
        if self._outer:
            self._db.execute("COMMIT" if exc_type is None else "ROLLBACK")
        return False


def _check_state(state: str) -> None:
    if state not in PLAN_STATES:
        raise ValueError(f"unknown plan state {state!r}")


def _dumps(value: Any) -> str:
    # NaN and infinity are not JSON: a row holding them could never be read back (it reads as damaged)
    return json.dumps(value, sort_keys=True, default=str, allow_nan=False)


# ---------------------------------------------------------------------------- reading rows back
#
# A row is what GENIoS wrote, unless a hand (or a disk) changed it since: each is decoded
# here, and anything that cannot be what was written (JSON that does not parse, a time that
# is not one, a position that is not finite) is DamagedRow naming the table and the row,
# never a Python error from somewhere downstream.


class DamagedRow(JournalError):
    """A journal row that cannot be what GENIoS wrote: one line naming the journal, the table, the row, the field."""

    def __init__(self, path: Path | str, table: str, row_id: Any, what: str):
        super().__init__(f"the journal {path}: {table} row {row_id} is damaged ({what}): restore the journal from "
                         "a backup")
        self.table, self.row_id, self.what = table, row_id, what


class _Decoder:
    """Reads the fields of one row, raising DamagedRow for the first that is not what was written."""

    def __init__(self, path: Path | str, table: str, row: sqlite3.Row):
        self.path, self.table, self.row = path, table, row
        self.id = row["id"] if "id" in row.keys() else "?"

    def damaged(self, what: str) -> DamagedRow:
        return DamagedRow(self.path, self.table, self.id, what)

    def text(self, key: str, *, optional: bool = False) -> str | None:
        value = self.row[key]
        if value is None and optional:
            return None
        if not isinstance(value, str):
            raise self.damaged(f"{key} {_show(value)} is not text")
        return value

    def whole(self, key: str, *, optional: bool = False) -> int | None:
        value = self.row[key]
        if value is None and optional:
            return None
        if not isinstance(value, int):
            raise self.damaged(f"{key} {_show(value)} is not a whole number")
        return value

    def time(self, key: str, *, optional: bool = False) -> datetime | None:
        value = self.row[key]
        if value is None and optional:
            return None
        try:
            t = parse_utc(value) if isinstance(value, str) else None
        except ValueError:
            t = None
        if t is None or t.utcoffset() is None:
            raise self.damaged(f"{key} {_show(value)} is not a UTC time")
        return t

    def number(self, key: str, *, limit: float | None = None, optional: bool = False) -> float | None:
        value = self.row[key]
        if value is None and optional:
            return None
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
                or (limit is not None and abs(value) > limit):
            what = "a finite number" if limit is None else f"a finite number within ±{limit:g}"
            raise self.damaged(f"{key} {_show(value)} is not {what}")
        return float(value)

    def position(self, lat: str, lon: str, *, optional: bool = False) -> tuple[float | None, float | None]:
        return (self.number(lat, limit=90.0, optional=optional), self.number(lon, limit=180.0, optional=optional))

    def mapping(self, key: str) -> dict:
        value = self.row[key]
        try:
            data = json.loads(value, parse_constant=_no_constant, parse_float=_finite) if isinstance(value, str) \
                else None
        except (ValueError, RecursionError) as exc:   # json.JSONDecodeError is a ValueError
            raise self.damaged(f"{key} is not the JSON GENIoS writes: {exc}") from None
        if not isinstance(data, dict):
            raise self.damaged(f"{key} {_show(value)} is not a JSON object")
        return data


def _no_constant(name: str):
    raise ValueError(f"{name} is not a number GENIoS writes")


def _finite(text: str) -> float:
    x = float(text)
    if not math.isfinite(x):
        raise ValueError(f"{text} is not a finite number")
    return x


def _show(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 40 else text[:37] + "..."


def _surfacing_row(row: sqlite3.Row, path: Path | str) -> SurfacingRow:
    d = _Decoder(path, "surfacings", row)
    lat, lon = d.position("lat", "lon")
    predicted_lat, predicted_lon = d.position("predicted_lat", "predicted_lon", optional=True)
    return SurfacingRow(
        id=d.whole("id"), glider=d.text("glider"), fix_time=d.time("fix_time"), lat=lat, lon=lon,
        log_file=d.text("log_file"), recorded_at=d.time("recorded_at"), predicted_lat=predicted_lat,
        predicted_lon=predicted_lon, data=d.mapping("data"), rejected=d.text("rejected", optional=True),
        predicted_from_plan=d.whole("predicted_from_plan", optional=True),
    )


def _alert_row(row: sqlite3.Row, path: Path | str) -> dict:
    d = _Decoder(path, "alerts", row)
    out = dict(row)
    d.time("time")
    out["details"] = d.mapping("details")
    return out


def _plan_row(row: sqlite3.Row, path: Path | str) -> PlanRow:
    d = _Decoder(path, "plans", row)
    state = d.text("state")
    if state not in PLAN_STATES:
        raise d.damaged(f"state {_show(state)} is not a plan state")
    predicted_lat, predicted_lon = d.position("predicted_lat", "predicted_lon", optional=True)
    return PlanRow(
        id=d.whole("id"), glider=d.text("glider"), surfacing_id=d.whole("surfacing_id"),
        created_at=d.time("created_at"), planner=plan_word(d.text("controller")), sha256=d.text("sha256"),
        goto_text=d.text("goto_text"), state=state, reason=d.text("reason"),
        target_index=d.whole("target_index"), predicted_lat=predicted_lat, predicted_lon=predicted_lon,
        predicted_time=d.time("predicted_time", optional=True), details=d.mapping("details"),
        updated_at=d.time("updated_at"),
    )


def _flow_estimate_row(row: sqlite3.Row, path: Path | str) -> dict:
    d = _Decoder(path, "flow_estimates", row)
    d.time("time")
    d.position("lat", "lon")
    d.number("u_mps")
    d.number("v_mps")
    return dict(row)


def _state_value(row: sqlite3.Row, path: Path | str, glider: str, key: str) -> Any:
    value = row["value"]
    try:
        return json.loads(value, parse_constant=_no_constant, parse_float=_finite)
    except (TypeError, ValueError, RecursionError) as exc:
        raise DamagedRow(path, "glider_state", f"{glider}/{key}",
                         f"value {_show(value)} is not the JSON GENIoS writes: {exc}") from None


def _decision_row(row: sqlite3.Row, path: Path | str) -> dict:
    _Decoder(path, "decisions", row).time("time")
    return dict(row)
