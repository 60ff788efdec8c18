"""The dockserver behind SFMC's web API: for operators with no SSH into it (Teledyne-hosted SFMC).

`dockserver: {sfmc: {url, client_id_env | client_id_file, secret_env | secret_file, ca_file}}`
reaches one glider's folders through `engine.dockserver.sfmc_api`. The `Dockserver`
promises, as the API lets them be kept:

- Nothing hangs: every call runs in the backend's owner thread under a hard deadline
  (`sfmc.timeout_s`, `engine.dockserver.deadline`); one that misses it, or a server that
  fails (no connection, a 5xx, an empty or unreadable answer, a listing that changes
  between pages), is a `DockserverError`: the cycle marks the glider degraded and builds
  the backend anew, with backoff. A 429 waits, or holds this glider's requests back,
  never another glider's (`sfmc_api.RateLimits`).
- Cheap polling: a folder is listed whole once every `full_listing_every` polls; between
  them only what changed since the newest time the last listing showed
  (`lastModifiedAfter`, `sfmc_listing.next_cutoff`: the listing's own times, never this
  machine's clock). The whole listing catches what a cutoff cannot: a file renamed
  with its old time (an 8.3 name the dockserver renames later), one stamped by a
  glider's clock behind. An idle poll is listing requests only: the queued goto file and
  the engine's lease are listed by name and downloaded only when their time or size
  changed.
- A log has no ranges in the API: one that grew is downloaded again whole (once per
  change: the download is kept for the watcher's reads of it), and the watcher is handed
  only the bytes from where it got to.
- Uploads: PUT into to-glider, then downloaded back and checked by SHA-256 before they
  count. The API has no staging and no rename: SFMC itself writes the file (an upload
  is as atomic as SFMC makes it). A PUT or DELETE whose answer never came is never sent
  again blindly: the next attempt reads to-glider first and decides from what is there
  (`_Unknown`).
- GENIoS's own small files (the engine's lease) live in from-glider as `genios-<name>`:
  to-glider's files are sent to the glider, to-science's to its science computer, and
  the API writes nowhere else. The API documents no DELETE in from-glider: removing such
  a file tries DELETE and, refused, leaves it empty (an empty lease is no lease).
- Delivery: the archive listing (SFMC archives what it sent as `YYYYMMDDTHHMMSS_<name>`).
"""
from __future__ import annotations

import hashlib
import logging
import threading
import time
from dataclasses import dataclass, field
from datetime import datetime, timedelta
from typing import Callable, TypeVar

from engine.dockserver.base import (
    ARCHIVE, FROM_GLIDER, LOG_READ_LIMIT, LOGS, MAX_SMALL_FILE_BYTES, TO_GLIDER, DockserverError, RemoteFile,
    RemoteFileError, RemoteFileMissing, UploadVerifyError, check_file_name,
)
from engine.dockserver.deadline import ConnectionOwner
from engine.dockserver.sfmc_api import LinkFailure, OutcomeUnknown, SfmcApi
from engine.dockserver.sfmc_listing import Entry, ListingError, cutoff_text, next_cutoff, parse_page, server_time
from engine.dockserver.sfmc_settings import SfmcConfig
from engine.dockserver.ssh import Backoff

log = logging.getLogger("genios.engine")
T = TypeVar("T")

STAGING_PREFIX = "genios-"        # GENIoS's own files in from-glider (see the module's docstring)
PROBE_NAME = ".genios-write-check"  # to-glider's write check: a dot file, which `dockzr -archive *` does not match
MAX_PAGES = 1000                  # 20 000 files in one folder: more is not a glider's folder
MAX_LOG_BYTES = 64 << 20          # a log downloaded whole; a connection's log is tens of kB
SETTLE = timedelta(seconds=2)     # a small file's download vouches for its listed time once this much later
ARCHIVE_LISTING_FACTOR = 10
CLOSE_DEADLINE_S = 2.0
RECONNECT_MAX_S = 10.0

_BACKOFFS: dict[tuple, Backoff] = {}
_WARNED_HTTP: set[str] = set()
_LOCK = threading.Lock()


@dataclass
class _Unknown:
    """A PUT whose answer never came: what it carried, and when (monotonic)."""

    sha256: str
    at: float


_UNKNOWN: dict[tuple, _Unknown] = {}
_FOLDERS: dict[tuple, dict] = {}


@dataclass
class _Folder:
    """What is known of one listed folder."""

    entries: dict[str, Entry] = field(default_factory=dict)
    cutoff: datetime | None = None
    polls_since_full: int = 0


@dataclass
class _Small:
    entry: Entry
    data: bytes
    vouched: bool


class SfmcDockserver:
    """`Dockserver` over SFMC's web API for one glider. One thread (the glider's) calls it; its owner thread talks."""

    def __init__(self, cfg: SfmcConfig, glider: str) -> None:
        self.glider = check_file_name(glider, "glider")
        self.cfg = cfg
        self.location = f"{cfg.where} glider {glider}"
        self.staging_location = f"{self.location} {FROM_GLIDER}/{STAGING_PREFIX}"
        self.glider_id: int | None = None
        self.glider_state: str | None = None
        with _LOCK:     # what was listed outlives a backend rebuilt after a failure (no whole listing each time)
            self._folders = _FOLDERS.setdefault((cfg.url, glider), {LOGS: _Folder(), ARCHIVE: _Folder()})
        self._small: dict[tuple[str, str], _Small] = {}
        self._log: tuple[str, int, datetime, bytes] | None = None     # the last log downloaded, by its listing
        with _LOCK:
            self._backoff = _BACKOFFS.setdefault((cfg.url, glider), Backoff())
            if cfg.plain_http and cfg.url not in _WARNED_HTTP:
                _WARNED_HTTP.add(cfg.url)
                log.warning("%s: plain http (%s): nothing is encrypted; only for a server on this machine",
                            cfg.where, cfg.url)
        refusal = self._backoff.refusal(cfg.where)
        if refusal is not None:
            raise DockserverError(refusal)
        self.api = SfmcApi(cfg, glider)
        self._owner = ConnectionOwner(f"sfmc-{glider}", on_break=self.api.close)
        try:
            self._call(self._open, "finding the glider")
        except DockserverError:
            self._owner.break_off("not opened")
            raise

    def __repr__(self) -> str:
        return f"SfmcDockserver({self.location!r})"

    @property
    def requests(self) -> dict[str, int]:
        return dict(self.api.requests)

    # -- the owner thread's side ---------------------------------------------------------

    def _call(self, job: Callable[[], T], what: str) -> T:
        def run() -> T:
            self.api.deadline = time.monotonic() + self.cfg.timeout_s
            try:
                return job()
            except ListingError as exc:
                raise LinkFailure(f"{self.cfg.where}: {what}: {exc}") from None
            finally:
                self.api.deadline = None

        if self._owner.broken is not None:
            raise DockserverError(self._owner.broken)
        try:
            result = self._owner.run(run, what=f"{self.cfg.where}: {what}", deadline_s=self.cfg.timeout_s)
        except (LinkFailure, OutcomeUnknown) as exc:
            self._backoff.failed(str(exc), RECONNECT_MAX_S)
            self._owner.break_off(str(exc))
            raise DockserverError(str(exc)) from None
        except DockserverError as exc:
            if self._owner.broken is not None:      # this call missed its deadline
                self._backoff.failed(str(exc), RECONNECT_MAX_S)
            raise
        self._backoff.succeeded()
        return result

    def _open(self) -> None:
        what = f"finding glider {self.glider}"
        answer = self.api.call("GET", self.api.path("v1", "gliders", self.glider), what)
        if answer.status == 404:
            raise DockserverError(f"{self.cfg.where}: SFMC has no glider named {self.glider} (is gliders[].name "
                                  "the name SFMC shows?)")
        body = self.api.json(answer, what)
        data = body.get("data") if isinstance(body, dict) else None
        if not isinstance(data, dict) or data.get("name", self.glider) != self.glider:
            raise LinkFailure(f"{self.cfg.where}: {what}: the answer is not glider {self.glider}'s record")
        self.glider_id = data.get("id") if isinstance(data.get("id"), int) else None
        self.glider_state = str(data.get("state")) if data.get("state") is not None else None

    # -- listing ---------------------------------------------------------------------------

    def _pages(self, folder: str, *, after: datetime | None = None, name: str | None = None):
        """Every entry of a listing, page by page; (entries, the server's clock at the first page)."""
        what = f"listing {self.glider}/{folder}"
        params = {}
        if after is not None:
            params["lastModifiedAfter"] = cutoff_text(after)
        if name is not None:
            params["filter"] = name
        path = self.api.path("v1", "glider-folder-file-listing", self.glider, folder)
        for attempt in (1, 2):
            entries: list[Entry] = []
            first: list[Entry] | None = None
            clock = None
            changed = False
            for page in range(MAX_PAGES):
                answer = self.api.call("GET", path, what, params={**params, "page": str(page)})
                if answer.status == 404:
                    raise DockserverError(f"{self.cfg.where}: {what}: no such folder (404)")
                limit, got = parse_page(self.api.json(answer, what))
                if page == 0:
                    first, clock = got, server_time(answer.date)
                seen = {e.name for e in entries}
                if any(e.name in seen for e in got):
                    changed = True          # a file came in before this page and pushed one onto it
                    break
                entries.extend(got)
                if len(got) < limit:
                    break
            else:
                raise LinkFailure(f"{self.cfg.where}: {what}: more than {MAX_PAGES} pages")
            if not changed and page > 0:
                # Pages are read one after another: the first page again tells whether anything moved.
                answer = self.api.call("GET", path, what, params={**params, "page": "0"})
                changed = parse_page(self.api.json(answer, what))[1] != first
            if not changed:
                return entries, clock
        raise LinkFailure(f"{self.cfg.where}: {what}: the listing changed while it was read page by page (twice): "
                          "listed again next poll")

    def _list(self, folder: str) -> list[Entry]:
        state = self._folders[folder]
        # archive/ keeps every file ever sent (thousands of names, hundreds of pages by the end of a
        # deployment) and SFMC names its files itself: listed whole ten times less often
        every = self.cfg.full_listing_every * (ARCHIVE_LISTING_FACTOR if folder == ARCHIVE else 1)
        full = state.cutoff is None or state.polls_since_full + 1 >= every
        entries, clock = self._pages(folder, after=None if full else state.cutoff)
        if full:
            state.entries = {e.name: e for e in entries}
            state.polls_since_full = 0
        else:
            state.entries.update((e.name, e) for e in entries)
            state.polls_since_full += 1
        state.cutoff = next_cutoff(state.cutoff, entries, clock)
        return sorted(state.entries.values(), key=lambda e: e.name)

    def _forget(self, folder: str, name: str) -> None:
        state = self._folders.get(folder)
        if state is not None:
            state.entries.pop(name, None)

    def list_logs(self) -> list[RemoteFile]:
        return self._call(lambda: [e.remote_file() for e in self._list(LOGS) if e.name.lower().endswith(".log")],
                          f"listing {self.glider}/{LOGS}")

    def list_archive(self) -> list[RemoteFile]:
        return self._call(lambda: [e.remote_file() for e in self._list(ARCHIVE)], f"listing {self.glider}/{ARCHIVE}")

    def count_files(self, folder: str) -> int:
        """How many files a folder holds (for `genios dockserver check`)."""
        return self._call(lambda: len(self._pages(folder)[0]), f"listing {self.glider}/{folder}")

    # -- downloading -----------------------------------------------------------------------

    def _download(self, folder: str, name: str, what: str, limit: int) -> tuple[bytes, datetime | None]:
        answer = self.api.call("GET", self.api.path("v1", "download-glider-file", self.glider, folder, name),
                               f"downloading {folder}/{name}", limit=limit)
        try:
            self.api._check(answer, f"cannot read {what} {folder}/{name}")
        except RemoteFileMissing:
            self._forget(folder, name)
            raise
        return answer.body, server_time(answer.date)

    def read_log(self, name: str, offset: int) -> bytes:
        check_file_name(name, "log")
        if offset < 0:
            raise ValueError(f"negative offset {offset} for log {name}")

        def read() -> bytes:
            listed = self._folders[LOGS].entries.get(name)
            cached = self._log
            if cached is not None and listed is not None and cached[:3] == (name, listed.size, listed.modified):
                data = cached[3]
            else:
                data, _ = self._download(LOGS, name, "log", MAX_LOG_BYTES)
                if not data and listed is not None and listed.size > 0:
                    raise LinkFailure(f"{self.cfg.where}: downloading {LOGS}/{name}: the server answered 200 with "
                                      f"nothing in it (listed as {listed.size} bytes)")
                self._log = (name, listed.size, listed.modified, data) if listed is not None else None
            return data[offset:offset + LOG_READ_LIMIT]

        return self._call(read, f"cannot read log {name}")

    def read_archive(self, name: str) -> bytes:
        check_file_name(name, "archive file")
        return self._call(lambda: self._download(ARCHIVE, name, "archived file", MAX_SMALL_FILE_BYTES + 1)[0],
                          f"cannot read archived file {name}")

    def _read_small(self, folder: str, name: str, what: str, *, fresh: bool = False) -> bytes | None:
        """A small file listed by name, downloaded only when its listed time or size changed."""
        found = [e for e in self._pages(folder, name=name)[0] if e.name == name]
        key = (folder, name)
        if not found:
            self._small.pop(key, None)
            return None
        entry = found[0]
        if entry.size > MAX_SMALL_FILE_BYTES:
            raise RemoteFileError(f"{self.cfg.where}: cannot read {what} {folder}/{name}: is {entry.size} bytes, "
                                  f"larger than such a file can be: not read")
        known = self._small.get(key)
        if not fresh and known is not None and known.vouched and known.entry == entry:
            return known.data
        try:
            data, clock = self._download(folder, name, what, MAX_SMALL_FILE_BYTES)
        except RemoteFileMissing:
            self._small.pop(key, None)
            return None
        if len(data) != entry.size:
            # an empty 200, a cut answer, or a file rewritten between the listing and the download: never
            # taken for the file (an empty goto file would read as one GENIoS did not write)
            raise LinkFailure(f"{self.cfg.where}: downloading {folder}/{name}: {len(data)} bytes came, the listing "
                              f"says {entry.size}: read again next poll")
        # Times are whole seconds: a download vouches for its listing's time only once that second is over.
        vouched = clock is not None and clock >= entry.modified + SETTLE
        self._small[key] = _Small(entry, data, vouched)
        return data

    def read_to_glider(self, name: str) -> bytes | None:
        check_file_name(name, "to-glider file")
        return self._call(lambda: self._read_small(TO_GLIDER, name, "queued file"), f"reading {TO_GLIDER}/{name}")

    # -- the to-glider queue ---------------------------------------------------------------

    def _put(self, folder: str, name: str, data: bytes, what: str) -> None:
        answer = self.api.call("PUT", self.api.path("v1", "upload-glider-files", self.glider, folder), what,
                               files=[("files", (name, data, "application/octet-stream"))], changes=True)
        self.api._check(answer, what)      # 200, often with nothing in it
        self._small.pop((folder, name), None)

    def upload_to_glider(self, name: str, data: bytes) -> str:
        check_file_name(name, "to-glider file")
        data = bytes(data)
        want = hashlib.sha256(data).hexdigest()
        key = (self.cfg.url, self.glider, name)
        what = f"uploading {name} to {self.glider}/{TO_GLIDER}"

        def upload() -> str:
            unknown = _UNKNOWN.get(key)
            if unknown is not None:
                # The last PUT's answer never came: what to-glider holds decides, not a second PUT.
                there = self._read_small(TO_GLIDER, name, "queued file", fresh=True)
                if there is not None and hashlib.sha256(there).hexdigest() == want:
                    _UNKNOWN.pop(key, None)
                    return want
                if unknown.sha256 == want and time.monotonic() - unknown.at < 2 * self.cfg.timeout_s:
                    raise DockserverError(f"{self.cfg.where}: {what}: the last upload's outcome is not known yet "
                                          "and to-glider does not hold it: reading it again next poll, not "
                                          "uploading twice")
                _UNKNOWN.pop(key, None)
            try:
                self._put(TO_GLIDER, name, data, what)
            except OutcomeUnknown:
                _UNKNOWN[key] = _Unknown(want, time.monotonic())
                raise
            back = self._read_small(TO_GLIDER, name, "queued file", fresh=True)
            if back is None:
                raise UploadVerifyError(f"{self.cfg.where}: {TO_GLIDER}/{name} is not there right after its upload "
                                        f"(the dockserver may already have sent it; check {ARCHIVE}/)")
            got = hashlib.sha256(back).hexdigest()
            if got != want:
                raise UploadVerifyError(f"{self.cfg.where}: {TO_GLIDER}/{name} read back differs from the upload "
                                        f"(SHA-256 {got[:12]}..., expected {want[:12]}...)")
            return got

        return self._call(upload, what)

    def _delete(self, folder: str, name: str, what: str) -> bool:
        """DELETE; False when it was not there. An unanswered DELETE is decided by listing the folder."""
        self._small.pop((folder, name), None)
        try:
            answer = self.api.call("DELETE", self.api.path("v1", "delete-glider-file", self.glider, folder, name),
                                   what, changes=True)
        except OutcomeUnknown as exc:
            try:
                there = [e for e in self._pages(folder, name=name)[0] if e.name == name]
            except DockserverError:
                raise exc from None
            if there:
                raise OutcomeUnknown(f"{exc}; {folder}/{name} is still there: decided again next poll") from None
            return True
        if answer.status == 404:
            return False
        self.api._check(answer, what)
        return True

    def withdraw_from_to_glider(self, name: str) -> bool:
        check_file_name(name, "to-glider file")
        what = f"cannot withdraw {TO_GLIDER}/{name}"
        return self._call(lambda: self._delete(TO_GLIDER, name, what), what)

    def probe_to_glider(self) -> None:
        """A dot file into to-glider (never sent: `*` does not match it), read back, deleted; not while connected."""
        def probe() -> None:
            state = (self.glider_state or "").lower()
            if "connect" in state and "disconnect" not in state:
                raise RemoteFileError(f"not probing {TO_GLIDER} while glider {self.glider} is connected "
                                      f"(state {self.glider_state}): try again once it has dived")
            payload = b"GENIoS write check\n"
            self._put(TO_GLIDER, PROBE_NAME, payload, f"cannot upload {PROBE_NAME} into {TO_GLIDER}")
            back = self._read_small(TO_GLIDER, PROBE_NAME, "probe", fresh=True)
            self._delete(TO_GLIDER, PROBE_NAME, f"cannot delete {TO_GLIDER}/{PROBE_NAME}")
            if back != payload:
                raise RemoteFileError(f"{TO_GLIDER}/{PROBE_NAME} read back differs from what was uploaded")

        self._call(probe, f"probing {self.glider}/{TO_GLIDER}")

    # -- GENIoS's own small files, in from-glider ---------------------------------------------

    def read_staging(self, name: str) -> bytes | None:
        check_file_name(name, "staging file")
        data = self._call(lambda: self._read_small(FROM_GLIDER, STAGING_PREFIX + name, "GENIoS file"),
                          f"reading {FROM_GLIDER}/{STAGING_PREFIX}{name}")
        return data or None      # emptied is removed (the API may not delete in from-glider)

    def write_staging(self, name: str, data: bytes) -> None:
        check_file_name(name, "staging file")
        data = bytes(data)
        remote = STAGING_PREFIX + name
        self._call(lambda: self._put(FROM_GLIDER, remote, data, f"cannot write {FROM_GLIDER}/{remote}"),
                   f"writing {FROM_GLIDER}/{remote}")

    def remove_staging(self, name: str) -> None:
        check_file_name(name, "staging file")
        remote = STAGING_PREFIX + name

        def remove() -> None:
            try:
                self._delete(FROM_GLIDER, remote, f"cannot remove {FROM_GLIDER}/{remote}")
            except RemoteFileMissing:
                return
            except RemoteFileError:
                self._put(FROM_GLIDER, remote, b"", f"cannot empty {FROM_GLIDER}/{remote}")

        self._call(remove, f"removing {FROM_GLIDER}/{remote}")

    def close(self) -> None:
        owner = self._owner
        if owner.broken is not None:
            return
        try:
            owner.run(self.api.close, what=f"closing {self.cfg.where}", deadline_s=CLOSE_DEADLINE_S)
        except Exception:  # noqa: BLE001 - nothing a caller could do about a failed close
            pass
        owner.stop()
