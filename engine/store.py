"""The journal: GENIoS's memory, in one SQLite file per state folder.

It holds every surfacing, flow estimate, plan and decision, and the mode of each
glider. It is what makes restarts safe: a surfacing already recorded is never
processed twice, and a plan already uploaded is never uploaded again.

SQLite in WAL mode with synchronous=FULL: a row that `commit()` returned for is
on disk, whatever kills the process next. The engine is the one writer of
surfacings and plans (it holds the glider lock); pilot commands (`genios mode
set`, `genios plan approve`) add their own small rows, which SQLite serialises.
"""
from __future__ import annotations

import json
import sqlite3
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path
from typing import Any

from engine.slocum.surfacing import FIX_TIME_TOLERANCE_S, same_fix_at
from engine.utc import parse_utc, utc_iso

SCHEMA_VERSION = 1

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
MODES = ("manual", "autonomous", "dry_run")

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
    data TEXT NOT NULL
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
    PRIMARY KEY (glider, name)
);
"""



@dataclass(frozen=True)
class SurfacingRow:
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


@dataclass(frozen=True)
class PlanRow:
    id: int
    glider: str
    surfacing_id: int
    created_at: datetime
    controller: str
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
    """One SQLite journal. Every method commits before it returns."""

    def __init__(self, path: Path | str):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._db = sqlite3.connect(str(self.path), timeout=30.0, isolation_level=None)
        self._db.row_factory = sqlite3.Row
        self._db.execute("PRAGMA journal_mode=WAL")
        self._db.execute("PRAGMA synchronous=FULL")
        self._db.execute("PRAGMA foreign_keys=ON")
        self._db.executescript(_SCHEMA)
        self._db.execute(
            "INSERT OR IGNORE INTO meta (key, value) VALUES ('schema_version', ?)", (str(SCHEMA_VERSION),)
        )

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
                return _surfacing_row(row)
        return None

    def record_surfacing(
        self, glider: str, fix_time: datetime, lat: float, lon: float, log_file: str,
        data: dict, recorded_at: datetime,
    ) -> tuple[SurfacingRow, bool]:
        """Insert a surfacing unless the same fix is known; returns (row, is_new).

        A known surfacing gets its data refreshed (later dialogs add the waypoint
        line, the mission name, newer sensor values) but keeps its identity.
        """
        with self._tx():
            known = self.find_surfacing(glider, fix_time, lat, lon)
            if known is not None:
                self._db.execute("UPDATE surfacings SET data = ? WHERE id = ?", (_dumps(data), known.id))
                return self.surfacing(known.id), False
            cur = self._db.execute(
                "INSERT INTO surfacings (glider, fix_time, fix_epoch, lat, lon, log_file, recorded_at, data)"
                " VALUES (?, ?, ?, ?, ?, ?, ?, ?)",
                (glider, utc_iso(fix_time), fix_time.timestamp(), lat, lon, log_file,
                 utc_iso(recorded_at), _dumps(data)),
            )
            return self.surfacing(cur.lastrowid), True

    def set_surfacing_prediction(self, surfacing_id: int, lat: float, lon: float, plan_id: int) -> None:
        self._db.execute(
            "UPDATE surfacings SET predicted_lat = ?, predicted_lon = ?, predicted_from_plan = ? WHERE id = ?",
            (lat, lon, plan_id, surfacing_id),
        )

    def surfacing(self, surfacing_id: int) -> SurfacingRow:
        row = self._db.execute("SELECT * FROM surfacings WHERE id = ?", (surfacing_id,)).fetchone()
        return _surfacing_row(row)

    def surfacings(self, glider: str, limit: int | None = None) -> list[SurfacingRow]:
        """Oldest first; with `limit`, the most recent `limit` of them."""
        sql = "SELECT * FROM surfacings WHERE glider = ? ORDER BY fix_epoch DESC, id DESC"
        args: tuple = (glider,)
        if limit is not None:
            sql += " LIMIT ?"
            args = (glider, limit)
        return [_surfacing_row(r) for r in reversed(self._db.execute(sql, args).fetchall())]

    def last_surfacing(self, glider: str) -> SurfacingRow | None:
        rows = self.surfacings(glider, limit=1)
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
        return [dict(r) for r in self._db.execute(sql + " ORDER BY time, id", args)]

    # --- plans --------------------------------------------------------------------

    def plan_for_surfacing(self, surfacing_id: int) -> PlanRow | None:
        row = self._db.execute("SELECT * FROM plans WHERE surfacing_id = ?", (surfacing_id,)).fetchone()
        return None if row is None else _plan_row(row)

    def record_plan(
        self, glider: str, surfacing_id: int, *, created_at: datetime, controller: str, sha256: str,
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
                (glider, surfacing_id, utc_iso(created_at), controller, sha256, goto_text, state, reason,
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
        return _plan_row(row)

    def plans(self, glider: str, states: tuple[str, ...] | None = None) -> list[PlanRow]:
        sql = "SELECT * FROM plans WHERE glider = ?"
        args: list[Any] = [glider]
        if states:
            sql += f" AND state IN ({','.join('?' * len(states))})"
            args.extend(states)
        return [_plan_row(r) for r in self._db.execute(sql + " ORDER BY id", args)]

    def last_plan(self, glider: str) -> PlanRow | None:
        row = self._db.execute("SELECT * FROM plans WHERE glider = ? ORDER BY id DESC LIMIT 1", (glider,)).fetchone()
        return None if row is None else _plan_row(row)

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

    def decisions(self, glider: str | None = None, kind: str | None = None) -> list[dict]:
        sql, args = "SELECT * FROM decisions WHERE 1=1", []
        if glider is not None:
            sql += " AND glider = ?"
            args.append(glider)
        if kind is not None:
            sql += " AND kind = ?"
            args.append(kind)
        return [dict(r) for r in self._db.execute(sql + " ORDER BY id", args)]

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
        return default if row is None else json.loads(row["value"])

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

    # --- log files already read -----------------------------------------------------------

    def log_file_complete(self, glider: str, name: str, identity: str, size: int) -> bool:
        row = self._db.execute(
            "SELECT identity, size, complete FROM log_files WHERE glider = ? AND name = ?", (glider, name)
        ).fetchone()
        return bool(row) and row["complete"] == 1 and row["identity"] == identity and row["size"] == size

    def record_log_file(self, glider: str, name: str, identity: str, size: int, complete: bool) -> None:
        self._db.execute(
            "INSERT OR REPLACE INTO log_files (glider, name, identity, size, complete) VALUES (?, ?, ?, ?, ?)",
            (glider, name, identity, size, int(complete)),
        )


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
    return json.dumps(value, sort_keys=True, default=str)


def _surfacing_row(row: sqlite3.Row) -> SurfacingRow:
    return SurfacingRow(
        id=row["id"], glider=row["glider"], fix_time=parse_utc(row["fix_time"]), lat=row["lat"],
        lon=row["lon"], log_file=row["log_file"], recorded_at=parse_utc(row["recorded_at"]),
        predicted_lat=row["predicted_lat"], predicted_lon=row["predicted_lon"], data=json.loads(row["data"]),
    )


def _plan_row(row: sqlite3.Row) -> PlanRow:
    return PlanRow(
        id=row["id"], glider=row["glider"], surfacing_id=row["surfacing_id"],
        created_at=parse_utc(row["created_at"]), controller=row["controller"], sha256=row["sha256"],
        goto_text=row["goto_text"], state=row["state"], reason=row["reason"],
        target_index=row["target_index"], predicted_lat=row["predicted_lat"],
        predicted_lon=row["predicted_lon"],
        predicted_time=None if row["predicted_time"] is None else parse_utc(row["predicted_time"]),
        details=json.loads(row["details"]), updated_at=parse_utc(row["updated_at"]),
    )
