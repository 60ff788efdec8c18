"""The dockserver over SSH/SFTP (paramiko): the same folder tree, on another machine.

`dockserver: {ssh: {host, port, user, key_file, known_hosts}, path: /var/opt/sfmc-dockserver/...}`
reaches `<path>/<glider>/{logs,to-glider,archive,.genios-staging}` through one SFTP
session per glider. The `Dockserver` promises, as SFTP keeps them:

- Nothing hangs: every call runs in the connection's owner thread under a hard
  deadline (`ssh.timeout_s`, `engine.dockserver.deadline`); a call that misses it, or a
  connection that fails, is dropped for good and the next cycle connects afresh,
  with backoff (`engine.dockserver.ssh`). One file's trouble (missing, permission
  denied, a full disk) is a `RemoteFileError` and the session carries on.
- Uploads: written under a fresh name in `.genios-staging` (the sibling of to-glider,
  on the same filesystem; never inside to-glider, whose every file the dockserver
  sends), its size checked by stat, moved over the final name with `posix_rename`
  (atomic, replaces an existing file), then read back. SFTP has no fsync (OpenSSH's
  fsync@openssh.com is optional and proves nothing about the file GENIoS reads back):
  the read-back SHA-256 is the proof of what to-glider holds. A write cut short by a
  full disk, a reset link or a killed server leaves a temp file in staging (removed
  by the next upload) and to-glider as it was.
- A file's identity is what SFTP shows: name, size and a whole-second mtime (no
  inode). A log replaced by another is noticed when it shrinks or its mtime goes back.
- Cheap polling: a folder is listed again only when its stat changed (see
  `engine.dockserver.listing`), and then only the newest log is stat'ed each poll;
  the engine's lease and the queued goto file are stat'ed and read only when their
  stamp changed. An idle poll costs a few hundred bytes however many logs there are.
- A log is read from the offset asked, in chunks, for at most half the deadline per
  call and at most `LOG_READ_LIMIT` bytes (a slow link hands over what it managed; the
  watcher asks for the rest).
- Only regular files are read or replaced, checked with lstat before any open: the
  server's sftp-server would block for ever opening a named pipe (and the session with
  it), a link to /dev/zero never ends, a link out of the glider's folder is not the
  dockserver's. A goto file, the engine's lease and an archived goto are small files:
  more than `MAX_SMALL_FILE_BYTES` is refused, whatever the size the server showed.
"""
from __future__ import annotations

import errno
import secrets
import stat as stat_mode
import time
from pathlib import PurePosixPath
from typing import Callable, TypeVar

from engine.dockserver.base import (
    ARCHIVE, GLIDER_FOLDERS, LOGS, LOG_READ_LIMIT, MAX_SMALL_FILE_BYTES, PROBE_FOLDER, STAGING, TO_GLIDER,
    DockserverError, RemoteFile, RemoteFileError, UploadVerifyError, check_file_name, read_back,
)
from engine.dockserver.deadline import ConnectionOwner
from engine.dockserver.listing import Snapshot, log_order
from engine.dockserver.ssh import (
    Connection, SshConfig, backoff_for, connect, file_error, is_link_failure, link_error,
)
from engine.files import not_regular, size_text

T = TypeVar("T")

IDENTITY = "sftp"          # SFTP shows no inode (see the module's docstring)
# One SFTP read request asks for 2 KB to 32 KB: it doubles while requests come back
# quickly and halves when one takes a quarter of the deadline, so a 2 KB/s link
# still gets whole requests through within it.
READ_CHUNK_MIN, READ_CHUNK_MAX = 2048, 32768
CLOSE_DEADLINE_S = 2.0     # closing is a courtesy to the server; never wait long for it


class SftpDockserver:
    """`Dockserver` over SFTP for one glider. One thread (the glider's) calls it; its owner thread talks."""

    def __init__(self, ssh: SshConfig, path: PurePosixPath | str, glider: str) -> None:
        self.glider = check_file_name(glider, "glider")
        self.ssh = ssh
        self.root = PurePosixPath(path)
        self.glider_dir = self.root / glider
        self.location = f"{ssh.where}:{self.glider_dir}"
        self.host_key: str | None = None
        self._conn: Connection | None = None
        self._folders = {LOGS: Snapshot(), ARCHIVE: Snapshot()}
        self._files: dict[str, Snapshot] = {}
        self._chunk = READ_CHUNK_MIN
        self._backoff = backoff_for(ssh)
        refusal = self._backoff.refusal(ssh.where)
        if refusal is not None:
            raise DockserverError(refusal)
        self._owner = ConnectionOwner(f"sftp-{glider}", on_break=self._drop)
        try:
            self._owner.run(self._open, what=f"connecting to {ssh.where}", deadline_s=ssh.timeout_s)
        except DockserverError as exc:
            if self._conn is None:
                self._backoff.failed(str(exc), ssh.reconnect_max_s)
            self._owner.break_off(str(exc))
            raise

    def __repr__(self) -> str:
        return f"SftpDockserver({self.location!r})"

    # -- the owner thread's side ---------------------------------------------------------

    def _open(self) -> None:
        self._conn = connect(self.ssh)
        self._backoff.succeeded()     # the server answered; a missing folder is no reason to back off
        self.host_key = self._conn.host_key
        sftp = self._conn.sftp
        try:
            entries = {a.filename: a for a in sftp.listdir_attr(str(self.glider_dir))}
        except Exception as exc:  # noqa: BLE001 - every paramiko failure becomes one line
            if is_link_failure(exc) or not self._alive():
                raise DockserverError(link_error(exc, self.ssh.where, "checking the glider's folders",
                                                 self.ssh.timeout_s)) from None
            if isinstance(exc, OSError) and exc.errno == errno.ENOENT:
                if not self._is_dir(str(self.root)):
                    raise DockserverError(f"{self.location}: dockserver folder {self.root} does not exist") from None
                raise DockserverError(f"{self.location}: dockserver has no folder for glider {self.glider}: "
                                      f"{self.glider_dir} is missing") from None
            raise DockserverError(str(file_error(exc, f"{self.location}: cannot list {self.glider_dir}"))) from None
        for folder in GLIDER_FOLDERS:
            a = entries.get(folder)
            if a is None or not stat_mode.S_ISDIR(a.st_mode or 0):
                raise DockserverError(f"{self.location}: dockserver folder {self.glider_dir / folder} is missing")

    def _is_dir(self, path: str) -> bool:
        try:
            return stat_mode.S_ISDIR(self._conn.sftp.stat(path).st_mode or 0)
        except Exception:  # noqa: BLE001 - only asked to word an error better
            return False

    def _alive(self) -> bool:
        """Is the session still up? paramiko reports a closed socket as a plain OSError, like a file's trouble."""
        conn = self._conn
        if conn is None:
            return False
        transport = conn.client.get_transport()
        return transport is not None and transport.is_active() and not conn.sftp.get_channel().closed

    def _drop(self) -> None:
        conn, self._conn = self._conn, None
        if conn is not None:
            conn.client.close()

    def _call(self, job: Callable[[object], T], what: str) -> T:
        """Run `job(sftp)` in the owner thread under the deadline; translate what goes wrong."""
        def run() -> T:
            if self._conn is None:
                raise DockserverError(f"{self.location}: not connected")
            where = self.ssh.where
            try:
                return job(self._conn.sftp)
            except (ValueError, UploadVerifyError):
                raise
            except RemoteFileError as exc:
                # Already a sentence (a staging step), but paramiko reports a closed socket as
                # a plain OSError, like a file's trouble: ask the session whether it is still up.
                if not self._alive():
                    raise _LinkLost(f"{where}: {exc} (connection dropped)") from None
                raise type(exc)(f"{where}: {exc}") from None
            except DockserverError:
                raise
            except Exception as exc:  # noqa: BLE001 - every paramiko failure becomes one line
                if is_link_failure(exc) or not self._alive():
                    raise _LinkLost(link_error(exc, where, what, self.ssh.timeout_s)) from None
                raise file_error(exc, f"{where}: {what}") from None

        if self._owner.broken is not None:
            raise DockserverError(self._owner.broken)
        try:
            return self._owner.run(run, what=f"{self.ssh.where}: {what}", deadline_s=self.ssh.timeout_s)
        except _LinkLost as exc:
            self._owner.break_off(str(exc))
            self._backoff.failed(str(exc), self.ssh.reconnect_max_s)
            raise DockserverError(str(exc)) from None
        except DockserverError as exc:
            if self._owner.broken is not None:      # this call missed its deadline
                self._backoff.failed(str(exc), self.ssh.reconnect_max_s)
            raise

    # -- listing and reading ------------------------------------------------

    def _list(self, sftp, folder: str, *, newest_grows: bool) -> list[RemoteFile]:
        path = self.glider_dir / folder
        snap = self._folders[folder]
        try:
            a = sftp.stat(str(path))
        except FileNotFoundError:
            raise DockserverError(f"{self.location}: dockserver folder {path} is missing") from None
        if snap.vouches((a.st_mtime, a.st_size), time.monotonic()):
            files = list(snap.value)
            if newest_grows and files:
                newest = max(files, key=lambda f: log_order(f.name))
                try:
                    b = sftp.stat(str(path / newest.name))
                except FileNotFoundError:
                    snap.forget()       # gone since: list again
                    return self._list(sftp, folder, newest_grows=newest_grows)
                files[files.index(newest)] = _remote_file(newest.name, b)
            return sorted(files, key=lambda f: f.name)
        started = time.monotonic()
        files = [_remote_file(e.filename, e) for e in sftp.listdir_attr(str(path))
                 if stat_mode.S_ISREG(e.st_mode or 0) and (folder != LOGS or e.filename.lower().endswith(".log"))]
        snap.store(files, started)
        return sorted(files, key=lambda f: f.name)

    def list_logs(self) -> list[RemoteFile]:
        return self._call(lambda sftp: self._list(sftp, LOGS, newest_grows=True), f"listing {self.glider}/{LOGS}")

    def list_archive(self) -> list[RemoteFile]:
        return self._call(lambda sftp: self._list(sftp, ARCHIVE, newest_grows=False),
                          f"listing {self.glider}/{ARCHIVE}")

    def _regular(self, sftp, path: PurePosixPath, what: str):
        """The attributes of the regular file at `path` (lstat first: nothing is opened before it is known).

        A link is followed only when it leads to a regular file inside the glider's folder.
        """
        a = sftp.lstat(str(path))
        if stat_mode.S_ISLNK(a.st_mode or 0):
            target, root = sftp.normalize(str(path)), sftp.normalize(str(self.glider_dir))
            if target != root and not target.startswith(root.rstrip("/") + "/"):
                raise RemoteFileError(f"cannot read {what} {path}: is a link to {target}, outside {root}: not read")
            a = sftp.stat(str(path))
        if not stat_mode.S_ISREG(a.st_mode or 0):
            raise RemoteFileError(f"cannot read {what} {path}: {not_regular(a.st_mode or 0)}")
        return a

    def _read(self, sftp, path: PurePosixPath, what: str, offset: int = 0, *, budget_s: float | None = None,
              limit: int = MAX_SMALL_FILE_BYTES, whole: bool = True, checked=None) -> bytes:
        """A small file `whole` (more than `limit` bytes is refused), or up to `limit` bytes of a log from `offset`.

        `checked`: the file's attributes from `_regular`, when the caller already has them.
        """
        a = checked if checked is not None else self._regular(sftp, path, what)
        too_big = RemoteFileError(f"cannot read {what} {path}: is {size_text(int(a.st_size or 0))}, larger than such "
                                  f"a file can be (at most {size_text(limit)}): not read")
        if whole and (a.st_size or 0) > limit:
            raise too_big
        data = bytearray()
        until = None if budget_s is None else time.monotonic() + budget_s
        with sftp.open(str(path), "rb") as f:
            if offset:
                f.seek(offset)
            enough = limit + 1 if whole else limit     # one byte more than a small file may hold tells it is too big
            while len(data) < enough:
                size, asked = self._chunk, time.monotonic()
                chunk = f.read(size)     # unbuffered: paramiko asks for `size`, then once more at the end
                took = time.monotonic() - asked
                if took < self.ssh.timeout_s / 16:
                    self._chunk = min(READ_CHUNK_MAX, size * 2)
                elif took > self.ssh.timeout_s / 4:
                    self._chunk = max(READ_CHUNK_MIN, size // 2)
                data += chunk
                if len(chunk) < size or (until is not None and time.monotonic() >= until):
                    break               # the end (paramiko saw it), or out of time: the rest next poll
        if whole and len(data) > limit:
            raise too_big               # it grew while it was read
        return bytes(data)

    def read_log(self, name: str, offset: int) -> bytes:
        check_file_name(name, "log")
        if offset < 0:
            raise ValueError(f"negative offset {offset} for log {name}")
        path = self.glider_dir / LOGS / name
        return self._call(lambda sftp: self._read(sftp, path, "log", offset, budget_s=self.ssh.timeout_s / 2,
                                                  limit=LOG_READ_LIMIT, whole=False),
                          f"cannot read log {path}")

    def read_archive(self, name: str) -> bytes:
        check_file_name(name, "archive file")
        path = self.glider_dir / ARCHIVE / name
        return self._call(lambda sftp: self._read(sftp, path, "archived file"), f"cannot read archived file {path}")

    def _read_small(self, sftp, path: PurePosixPath, what: str) -> bytes | None:
        """A small file's bytes, or None when it is not there; read again only when its stamp changed."""
        snap = self._files.setdefault(str(path), Snapshot())
        try:
            a = self._regular(sftp, path, what)
        except FileNotFoundError:
            snap.forget()
            return None
        if snap.vouches((a.st_mtime, a.st_size), time.monotonic()):
            return snap.value
        started = time.monotonic()
        try:
            data = self._read(sftp, path, what, checked=a)
        except FileNotFoundError:
            snap.forget()
            return None
        snap.store(data, started)
        return data

    def read_to_glider(self, name: str) -> bytes | None:
        check_file_name(name, "to-glider file")
        path = self.glider_dir / TO_GLIDER / name
        return self._call(lambda sftp: self._read_small(sftp, path, "queued file"), f"cannot read queued file {path}")

    # -- the to-glider queue ------------------------------------------------

    def _staging(self, sftp, after: str = "") -> PurePosixPath:
        """The staging folder, created when missing."""
        staging = self.glider_dir / STAGING
        try:
            try:
                sftp.stat(str(staging))
            except FileNotFoundError:
                sftp.mkdir(str(staging))
        except OSError as exc:
            if is_link_failure(exc):
                raise
            raise file_error(exc, f"cannot create the staging folder {staging}", after) from None
        return staging

    def _upload(self, sftp, name: str, data: bytes) -> str:
        to_glider = self.glider_dir / TO_GLIDER
        final = to_glider / name
        unchanged = "; to-glider left unchanged"
        staging = self._staging(sftp, unchanged)
        tmp = staging / f"{name}.{secrets.token_hex(4)}.tmp"
        step = f"cannot stage {name} in {staging}"
        try:
            # Leftovers of an upload cut short; only one engine per glider uploads (engine.run.lease).
            for e in sftp.listdir_attr(str(staging)):
                if e.filename.startswith(f"{name}.") and e.filename.endswith(".tmp"):
                    _remove_quietly(sftp, staging / e.filename)
            with sftp.open(str(tmp), "wbx") as f:
                f.write(data)
            size = sftp.stat(str(tmp)).st_size
            if size != len(data):
                _remove_quietly(sftp, tmp)
                raise RemoteFileError(f"{step}: it holds {size} of {len(data)} bytes{unchanged}")
            step = f"cannot move {name} into {to_glider}"
            _rename_over(sftp, tmp, final,
                         lambda why: f"{step}: the {name} there {why}: refusing to replace it{unchanged}")
        except OSError as exc:
            if is_link_failure(exc):
                raise
            _remove_quietly(sftp, tmp)
            raise file_error(exc, step, unchanged) from None
        self._files.pop(str(final), None)
        try:
            a = sftp.stat(str(final))
            seen = time.monotonic()
            back = self._read(sftp, final, "queued file")
        except FileNotFoundError:
            back = None
        got = read_back(final, data, back)
        snap = self._files[str(final)] = Snapshot()
        snap.vouches((a.st_mtime, a.st_size), seen)
        snap.store(back, seen)
        return got

    def upload_to_glider(self, name: str, data: bytes) -> str:
        check_file_name(name, "to-glider file")
        data = bytes(data)
        return self._call(lambda sftp: self._upload(sftp, name, data), f"uploading {name} to {self.glider}/{TO_GLIDER}")

    def withdraw_from_to_glider(self, name: str) -> bool:
        check_file_name(name, "to-glider file")
        path = self.glider_dir / TO_GLIDER / name

        def withdraw(sftp) -> bool:
            self._files.pop(str(path), None)
            try:
                sftp.remove(str(path))
            except FileNotFoundError:
                return False
            return True

        return self._call(withdraw, f"cannot withdraw {path}")

    def probe_to_glider(self) -> None:
        def probe(sftp) -> None:
            to_glider = self.glider_dir / TO_GLIDER
            staging = self._staging(sftp)
            tag = secrets.token_hex(4)
            tmp, folder = staging / f"probe.{tag}.tmp", to_glider / f"{PROBE_FOLDER}.{tag}"
            step = f"cannot write a file in {staging}"
            try:
                with sftp.open(str(tmp), "wbx") as f:
                    f.write(b"GENIoS write check\n")
                step = f"cannot create a folder in {to_glider}"
                sftp.mkdir(str(folder))
                step = f"cannot rename a file from {staging} into {to_glider}"
                sftp.posix_rename(str(tmp), str(folder / "probe"))
                step = f"cannot remove a file from {to_glider}"
                sftp.remove(str(folder / "probe"))
                sftp.rmdir(str(folder))
            except OSError as exc:
                if is_link_failure(exc):
                    raise
                for leftover in (tmp, folder / "probe"):
                    _remove_quietly(sftp, leftover)
                try:
                    sftp.rmdir(str(folder))
                except Exception:  # noqa: BLE001 - best effort, as above
                    pass
                raise file_error(exc, step) from None

        self._call(probe, f"probing {self.glider}/{TO_GLIDER}")

    # -- GENIoS's own small files beside to-glider ---------------------------------------

    def read_staging(self, name: str) -> bytes | None:
        check_file_name(name, "staging file")
        path = self.glider_dir / STAGING / name
        return self._call(lambda sftp: self._read_small(sftp, path, "staging file"),
                          f"cannot read staging file {path}")

    def write_staging(self, name: str, data: bytes) -> None:
        check_file_name(name, "staging file")
        data = bytes(data)

        def write(sftp) -> None:
            staging = self._staging(sftp)
            final, tmp = staging / name, staging / f".{name}.{secrets.token_hex(4)}.part"
            self._files.pop(str(final), None)
            try:
                with sftp.open(str(tmp), "wbx") as f:
                    f.write(data)
                _rename_over(sftp, tmp, final, lambda why: f"cannot write {final}: it {why}: refusing to replace it")
            except OSError as exc:
                if is_link_failure(exc):
                    raise
                _remove_quietly(sftp, tmp)
                raise file_error(exc, f"cannot write {final}") from None

        self._call(write, f"cannot write {self.glider}/{STAGING}/{name}")

    def remove_staging(self, name: str) -> None:
        check_file_name(name, "staging file")
        path = self.glider_dir / STAGING / name

        def remove(sftp) -> None:
            self._files.pop(str(path), None)
            try:
                sftp.remove(str(path))
            except FileNotFoundError:
                pass

        self._call(remove, f"cannot remove {path}")

    def close(self) -> None:
        """Close the session, waiting a moment at most; a connection that does not answer is just dropped."""
        owner = self._owner
        if owner.broken is not None:
            return
        try:
            owner.run(self._drop, what=f"closing {self.ssh.where}", deadline_s=min(CLOSE_DEADLINE_S,
                                                                                    self.ssh.timeout_s))
        except Exception:  # noqa: BLE001 - nothing a caller could do about a failed close
            pass
        owner.stop()


class _LinkLost(DockserverError):
    """Raised in the owner thread when the connection itself failed."""


def _remote_file(name: str, a) -> RemoteFile:
    return RemoteFile(name, int(a.st_size or 0), float(a.st_mtime or 0), IDENTITY)


def _not_replaceable(sftp, path: PurePosixPath) -> str | None:
    """Why the file at `path` must not be renamed over (a pipe, a device, a link: someone's setup), or None."""
    try:
        mode = sftp.lstat(str(path)).st_mode or 0
    except FileNotFoundError:
        return None
    return None if stat_mode.S_ISREG(mode) else not_regular(mode)


def _rename_over(sftp, tmp, final, refusal) -> None:
    """posix_rename `tmp` over `final`, unless what `final` is may not be replaced: then `tmp` is removed and
    RemoteFileError(refusal(why)) raised."""
    in_the_way = _not_replaceable(sftp, final)
    if in_the_way:
        _remove_quietly(sftp, tmp)
        raise RemoteFileError(refusal(in_the_way))
    sftp.posix_rename(str(tmp), str(final))


def _remove_quietly(sftp, path: PurePosixPath) -> None:
    try:
        sftp.remove(str(path))
    except Exception:  # noqa: BLE001 - best effort, the link may be gone: the next upload removes leftovers
        pass
