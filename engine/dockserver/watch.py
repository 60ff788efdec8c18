"""Surfacing detection: poll a dockserver's dialog logs and parse only what is new.

For each log the watcher remembers (identity, mtime, bytes read) and keeps one
`DialogParser`; a poll lists the logs (as cheaply as the backend can: over SFTP a
stat of the folder and of the newest log) and reads only the bytes appended since
the last one; a backend may hand over less than all of them (a slow link), and the
rest comes with the next poll. A log that shrinks, is replaced or is rewritten in
place is read again from the start with a fresh parser (and a warning). A surfacing reported by several dialogs or several
log files (a reconnect) comes out as one, merged the way `parse_log_files` merges
whole files, so the same logs always give the same surfacings however they were
polled. The first poll reads every log there is (unless `skip` says the caller
already has it): surfacings that happened while no one watched are caught up.

Events pass through as the parser hands them out, each once: zModem `files_sent`,
`mafiles_reread`, what the glider loaded (`goto_loaded`: goto_list echoes) and what
SFMC sent it (`transfers`). A log read again from the start reports its events
again; one that grew after it was finished is re-read for context and reports only
what its new bytes completed (an echo cut short by `finish()` may so come twice, the
second time whole: same log file and line).
"""
from __future__ import annotations

import hashlib
from dataclasses import dataclass
from datetime import datetime, timedelta, timezone
from functools import reduce
from typing import Callable

from engine.dockserver.base import Dockserver, RemoteFile, RemoteFileError, RemoteFileMissing
from engine.dockserver.listing import log_order
from engine.slocum.dialog import DialogParser, ParseUpdate, merge_same_fix, report_order, same_fix
from engine.slocum.surfacing import LogWarning, Surfacing

# The newest log may be a connection still going; once it has not grown for this
# long (watcher clock) its parser is finished, so a dialog cut at the very end of
# the file still counts. Older logs are finished as soon as they are read.
QUIET_BEFORE_FINISH = timedelta(minutes=10)

# Fixes remembered for merging reports across files; a reconnect follows within
# minutes, so this only bounds memory over a long deployment.
MAX_REMEMBERED_FIXES = 500

# A log rewritten in place (copytruncate, a re-sent file) can keep its inode and reach
# the same size or more; only its bytes tell. A log that grew is read from this many
# bytes early, and those must be the bytes read last time; a log whose time changed but
# not its size is read again whole and compared by SHA-256 (rare: a log only grows).
TAIL_CHECK_BYTES = 64


@dataclass
class WatchUpdate(ParseUpdate):
    """What one poll found: surfacings new or changed (merged state), events, warnings, bytes read."""

    bytes_read: int = 0          # new bytes of the logs, each read once
    bytes_rechecked: int = 0     # bytes read again to check a log was not rewritten in place

    def __bool__(self) -> bool:
        return bool(self.surfacings or self.files_sent or self.mafiles_reread or self.warnings
                    or self.goto_loaded or self.transfers)


@dataclass
class _Log:
    """What the watcher knows of one log file."""

    identity: str
    mtime: float
    offset: int                          # bytes read (and handed to the parser)
    parser: DialogParser | None          # None once finished, or when skipped
    grew_at: datetime | None = None      # watcher clock at the last read that found new bytes
    tail: bytes = b""                    # the last bytes read: to notice a file rewritten in place
    digest: "hashlib._Hash | None" = None  # SHA-256 of every byte read, for a same-size rewrite
    replay_until: int = 0                # bytes before this were reported once: re-read only for context


@dataclass
class _Fix:
    """One GPS fix: the latest report of it from each (log file, first line)."""

    parts: dict[tuple[str, int], Surfacing]
    merged: Surfacing
    emitted: Surfacing | None = None


class LogWatcher:
    """Incremental surfacing detection on one glider's `logs/` folder. One thread owns it."""

    def __init__(
        self,
        dockserver: Dockserver,
        *,
        skip: Callable[[RemoteFile], bool] | None = None,
        now: Callable[[], datetime] | None = None,
    ) -> None:
        self.dockserver = dockserver
        self._skip = skip
        self._now = now or (lambda: datetime.now(timezone.utc))
        self._logs: dict[str, _Log] = {}
        self._order: dict[str, tuple] = {}
        self._fixes: list[_Fix] = []
        self._dirty: dict[int, _Fix] = {}        # id(fix) -> fix, to report at the end of a poll
        self._pending = WatchUpdate()            # kept when a poll fails half way
        self._said: set[tuple[str, str]] = set() # per-file problems already warned about

    # -- public ---------------------------------------------------------------

    def poll(self) -> WatchUpdate:
        """Stat the logs, read what was appended, return what it says.

        Raises `DockserverError` when the logs folder cannot be listed or the
        dockserver stops answering; what was read before that is kept and comes
        out with the next poll's update.
        """
        files = self.dockserver.list_logs()
        now = self._now()
        files.sort(key=lambda f: self._order_of(f.name))
        listed = {f.name for f in files}
        for name in [n for n in self._logs if n not in listed]:
            del self._logs[name]     # archived or removed by the dockserver: nothing more to read
        for i, f in enumerate(files):
            self._poll_log(f, newest=i == len(files) - 1, now=now)
        update, self._pending = self._pending, WatchUpdate()
        update.surfacings = self._take_dirty()
        return update

    def file_states(self) -> dict[str, tuple[str, int, float]]:
        """name -> (identity, bytes consumed, mtime) of every log read or skipped, to persist."""
        return {name: (log.identity, log.offset, log.mtime) for name, log in self._logs.items()}

    # -- one log file -----------------------------------------------------------

    def _order_of(self, name: str) -> tuple:
        key = self._order.get(name)
        if key is None:
            key = self._order[name] = log_order(name)
        return key

    def _warn(self, name: str, message: str) -> None:
        self._pending.warnings.append(LogWarning(name, 0, message))

    def _fresh(self, f: RemoteFile, now: datetime) -> _Log:
        return _Log(f.identity, f.mtime, 0, DialogParser(f.name, now=now))

    def _poll_log(self, f: RemoteFile, *, newest: bool, now: datetime) -> None:
        log = self._logs.get(f.name)
        if log is None:
            if self._skip is not None and self._skip(f):
                self._logs[f.name] = _Log(f.identity, f.mtime, f.size, None)
                return
            log = self._fresh(f, now)
        elif f.identity != log.identity or f.size < log.offset or f.mtime < log.mtime:
            what = "shrank" if f.size < log.offset else "was replaced"
            self._warn(f.name, f"log {f.name} {what}; reading it again from the start")
            self._forget_file(f.name)
            log = self._logs[f.name] = self._fresh(f, now)
        elif log.parser is None and f.size > log.offset:
            # Skipped (the caller had it) or finished, and yet it grew: the parser
            # needs the whole file for context, but only the new part is news.
            replay = log.offset
            log = self._fresh(f, now)
            log.replay_until = replay

        touched = f.mtime != log.mtime and log.offset > 0 and log.digest is not None
        if f.size <= log.offset and not touched:
            self._logs[f.name] = log
            self._maybe_finish(log, newest=newest, now=now)
            return
        # Where to read from, and how many bytes of what was read before come back first.
        check = log.offset if f.size <= log.offset else len(log.tail)
        try:
            data = self.dockserver.read_log(f.name, log.offset - check)
            if len(data) < check:
                return    # a slow link handed over too little to check: the next poll tries again
            known = log.tail[len(log.tail) - check:] if check <= len(log.tail) else None
            same = data[:check] == known if known is not None else (
                hashlib.sha256(data[:check]).digest() == log.digest.copy().digest())
            if check and not same:
                self._warn(f.name, f"log {f.name} was rewritten in place; reading it again from the start")
                self._forget_file(f.name)
                fresh = self._fresh(f, now)
                data = data if log.offset - check == 0 else self.dockserver.read_log(f.name, 0)
                log, check = fresh, 0
        except RemoteFileMissing:
            self._warn(f.name, f"log {f.name} vanished before it could be read; skipped")
            self._logs.pop(f.name, None)
            return
        except RemoteFileError as exc:
            # State unchanged: a new file stays unseen, a replay is tried again.
            if (f.name, str(exc)) not in self._said:
                self._said.add((f.name, str(exc)))
                self._warn(f.name, f"{exc}; will try again")
            return
        data = data[check:]
        if not data:
            log.mtime = f.mtime       # touched, not changed
            self._logs[f.name] = log
            self._maybe_finish(log, newest=newest, now=now)
            return
        if self._said:
            self._said = {k for k in self._said if k[0] != f.name}
        self._logs[f.name] = log
        self._pending.bytes_read += len(data)
        self._pending.bytes_rechecked += check
        start, log.offset = log.offset, log.offset + len(data)
        log.tail = (log.tail + data)[-TAIL_CHECK_BYTES:]
        if log.digest is None:
            log.digest = hashlib.sha256()
        log.digest.update(data)
        log.identity, log.mtime, log.grew_at = f.identity, f.mtime, now
        assert log.parser is not None
        replayed = max(0, min(len(data), log.replay_until - start))
        if replayed:
            # Events and warnings of the replayed part were reported before; its
            # surfacings go through so the merged state is rebuilt (callers dedupe them).
            self._take(log.parser.feed(data[:replayed]), events=False)
            data = data[replayed:]
        self._take(log.parser.feed(data))
        # A backend may hand over less than the whole file (a slow link): a closed
        # connection's log is finished only once all of it has been read.
        if not newest and log.offset >= f.size:
            self._maybe_finish(log, newest=False, now=now)

    def _maybe_finish(self, log: _Log, *, newest: bool, now: datetime) -> None:
        """End a closed connection's parser so a dialog cut at the end of its file still counts.

        A log older than the newest is closed (the glider called again); the newest
        is taken as closed once it has been quiet for `QUIET_BEFORE_FINISH`.
        """
        if log.parser is None:
            return
        if log.grew_at is None:
            log.grew_at = now
        if not newest or now - log.grew_at >= QUIET_BEFORE_FINISH:
            self._take(log.parser.finish())
            log.parser = None

    # -- merging reports into fixes ------------------------------------------------

    def _take(self, got: ParseUpdate, *, events: bool = True) -> None:
        for s in got.surfacings:
            self._add_report(s)
        if events:
            self._pending.files_sent.extend(got.files_sent)
            self._pending.mafiles_reread.extend(got.mafiles_reread)
            self._pending.goto_loaded.extend(got.goto_loaded)
            self._pending.transfers.extend(got.transfers)
            self._pending.warnings.extend(got.warnings)

    def _add_report(self, s: Surfacing) -> None:
        key = (s.log_file, s.line)
        fix = next((x for x in reversed(self._fixes) if key in x.parts), None)
        if fix is None:
            fix = next((x for x in reversed(self._fixes)
                        if same_fix(x.merged, s) or any(same_fix(p, s) for p in x.parts.values())), None)
        if fix is None:
            fix = _Fix({}, s)
            self._fixes.append(fix)
            if len(self._fixes) > MAX_REMEMBERED_FIXES:
                old = self._fixes.pop(0)
                self._dirty.pop(id(old), None)
        fix.parts[key] = s
        fix.merged = self._merge(fix.parts)
        self._dirty[id(fix)] = fix

    def _merge(self, parts: dict[tuple[str, int], Surfacing]) -> Surfacing:
        return reduce(merge_same_fix, sorted(parts.values(), key=report_order))

    def _forget_file(self, name: str) -> None:
        """Drop a restarted file's reports; re-reading it brings them back."""
        for fix in self._fixes:
            if any(k[0] == name for k in fix.parts):
                fix.parts = {k: s for k, s in fix.parts.items() if k[0] != name}
                if fix.parts:
                    fix.merged = self._merge(fix.parts)

    def _take_dirty(self) -> list[Surfacing]:
        out = []
        for fix in self._dirty.values():
            if fix.merged != fix.emitted:
                fix.emitted = fix.merged
                out.append(fix.merged)
        self._dirty = {}
        out.sort(key=lambda s: s.fix_time)
        return out

