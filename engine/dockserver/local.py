"""A dockserver that is a folder tree on this machine: `<root>/<glider>/{logs,to-glider,...}`.

Used when GENIoS runs on the dockserver itself, by the simulator, and by tests.

Only regular files are read or replaced: a named pipe in to-glider would block the
glider's worker for ever, a link to /dev/zero would be read until memory runs out, a
link out of the glider's folder is not the dockserver's. Every read is bounded
(`engine.files`): a small file whole, a log a piece at a time.
"""
from __future__ import annotations

import os
import secrets
import stat
from pathlib import Path

from engine.dockserver.base import (
    ARCHIVE, GLIDER_FOLDERS, LOGS, LOG_READ_LIMIT, MAX_SMALL_FILE_BYTES, PROBE_FOLDER, STAGING, TO_GLIDER,
    DockserverError, RemoteFile, RemoteFileError, RemoteFileMissing, check_file_name, read_back,
)
from engine.files import (
    not_regular, read_regular_file, read_regular_part, remove_quietly, sync_folder, temp_name, write_atomically,
    write_fresh,
)


def _why(exc: OSError) -> str:
    return exc.strerror or type(exc).__name__


class LocalDockserver:
    """`Dockserver` on a local folder tree (SFMC layout under `root`)."""

    def __init__(self, root: Path | str, glider: str, *, create: bool = False) -> None:
        self.glider = check_file_name(glider, "glider")
        self.root = Path(root)
        self.glider_dir = self.root / glider
        self.location = str(self.glider_dir)
        self.staging_dir = self.glider_dir / STAGING
        if create:
            for folder in GLIDER_FOLDERS:
                try:
                    (self.glider_dir / folder).mkdir(parents=True, exist_ok=True)
                except OSError as exc:
                    raise DockserverError(
                        f"cannot create dockserver folder {self.glider_dir / folder}: {_why(exc)}"
                    ) from None
            return
        if not self.root.is_dir():
            raise DockserverError(f"dockserver root {self.root} does not exist or is not a folder")
        if not self.glider_dir.is_dir():
            raise DockserverError(f"dockserver has no folder for glider {glider}: {self.glider_dir} is missing")
        for folder in GLIDER_FOLDERS:
            if not (self.glider_dir / folder).is_dir():
                raise DockserverError(f"dockserver folder {self.glider_dir / folder} is missing")

    def __repr__(self) -> str:
        return f"LocalDockserver({str(self.root)!r}, {self.glider!r})"

    def __enter__(self) -> "LocalDockserver":
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    # -- listing and reading ------------------------------------------------

    def _list(self, folder: str, suffix: str | None = None) -> list[RemoteFile]:
        path = self.glider_dir / folder
        files = []
        try:
            entries = list(os.scandir(path))
        except FileNotFoundError:
            raise DockserverError(f"dockserver folder {path} is missing") from None
        except OSError as exc:
            raise DockserverError(f"cannot list {path}: {_why(exc)}") from None
        for entry in entries:
            if suffix is not None and not entry.name.lower().endswith(suffix):
                continue
            try:
                if not entry.is_file():
                    continue
                st = entry.stat()
            except OSError:
                continue        # vanished (or a dangling link) between listing and stat
            files.append(RemoteFile(entry.name, st.st_size, st.st_mtime, f"{st.st_dev}:{st.st_ino}"))
        files.sort(key=lambda f: f.name)
        return files

    def _read(self, path: Path, what: str, offset: int | None = None) -> bytes:
        """A small file whole (None offset), or a piece of a log from `offset`."""
        try:
            if offset is None:
                return read_regular_file(path, MAX_SMALL_FILE_BYTES, inside=self.glider_dir)
            return read_regular_part(path, offset, LOG_READ_LIMIT, inside=self.glider_dir)
        except FileNotFoundError:
            raise RemoteFileMissing(f"{what} {path} is not there (it may have vanished)") from None
        except OSError as exc:
            raise RemoteFileError(f"cannot read {what} {path}: {_why(exc)}") from None

    @staticmethod
    def _not_replaceable(path: Path) -> str | None:
        """Why the file at `path` must not be renamed over (a pipe, a device, a link: someone's setup), or None."""
        try:
            mode = os.lstat(path).st_mode
        except FileNotFoundError:
            return None
        return None if stat.S_ISREG(mode) else not_regular(mode)

    def list_logs(self) -> list[RemoteFile]:
        return self._list(LOGS, ".log")

    def read_log(self, name: str, offset: int) -> bytes:
        check_file_name(name, "log")
        if offset < 0:
            raise ValueError(f"negative offset {offset} for log {name}")
        return self._read(self.glider_dir / LOGS / name, "log", offset)

    def list_archive(self) -> list[RemoteFile]:
        return self._list(ARCHIVE)

    def read_archive(self, name: str) -> bytes:
        check_file_name(name, "archive file")
        return self._read(self.glider_dir / ARCHIVE / name, "archived file")

    def read_to_glider(self, name: str) -> bytes | None:
        check_file_name(name, "to-glider file")
        try:
            return self._read(self.glider_dir / TO_GLIDER / name, "queued file")
        except RemoteFileMissing:
            return None

    # -- the to-glider queue ------------------------------------------------

    def _stage(self, name: str, data: bytes) -> Path:
        """Write `data` to a fresh file in the staging folder, fsynced; return its path."""
        try:
            self.staging_dir.mkdir(exist_ok=True)
        except OSError as exc:
            raise RemoteFileError(
                f"cannot stage {name}: staging folder {self.staging_dir}: {_why(exc)}; to-glider left unchanged"
            ) from None
        # Leftovers of an upload killed mid-write; only one engine per glider uploads.
        for old in self.staging_dir.glob(f"{name}.*.tmp"):
            try:
                old.unlink()
            except OSError:
                pass
        tmp = temp_name(name, self.staging_dir, prefix="")
        try:
            write_fresh(tmp, data)
        except OSError as exc:
            remove_quietly(tmp)
            raise RemoteFileError(
                f"cannot stage {name} in {self.staging_dir}: {_why(exc)}; to-glider left unchanged"
            ) from None
        return tmp

    def upload_to_glider(self, name: str, data: bytes) -> str:
        check_file_name(name, "to-glider file")
        data = bytes(data)
        to_glider = self.glider_dir / TO_GLIDER
        final = to_glider / name
        tmp = self._stage(name, data)
        try:
            in_the_way = self._not_replaceable(final)
            if in_the_way:
                raise OSError(0, f"the {name} there {in_the_way}: refusing to replace it")
            os.replace(tmp, final)   # rename(2): atomic, replaces an existing file
        except OSError as exc:
            try:
                tmp.unlink()
            except OSError:
                pass
            raise RemoteFileError(f"cannot move {name} into {to_glider}: {_why(exc)}; to-glider left unchanged") from None
        try:
            sync_folder(to_glider)
        except OSError as exc:
            raise RemoteFileError(f"cannot sync {to_glider} after writing {name}: {_why(exc)}") from None
        return read_back(final, data, self.read_to_glider(name))

    # -- GENIoS's own small files beside to-glider (the engine's lease on the glider) --

    def read_staging(self, name: str) -> bytes | None:
        check_file_name(name, "staging file")
        try:
            return self._read(self.staging_dir / name, "staging file")
        except RemoteFileMissing:
            return None

    def write_staging(self, name: str, data: bytes) -> None:
        check_file_name(name, "staging file")
        final = self.staging_dir / name
        try:
            in_the_way = self._not_replaceable(final)
            if in_the_way:
                raise OSError(0, f"it {in_the_way}: refusing to replace it")
            self.staging_dir.mkdir(exist_ok=True)
            write_atomically(final, data)
        except OSError as exc:
            raise RemoteFileError(f"cannot write {final}: {_why(exc)}") from None

    def remove_staging(self, name: str) -> None:
        check_file_name(name, "staging file")
        try:
            os.unlink(self.staging_dir / name)
        except FileNotFoundError:
            pass
        except OSError as exc:
            raise RemoteFileError(f"cannot remove {self.staging_dir / name}: {_why(exc)}") from None

    def withdraw_from_to_glider(self, name: str) -> bool:
        check_file_name(name, "to-glider file")
        to_glider = self.glider_dir / TO_GLIDER
        try:
            os.unlink(to_glider / name)
        except FileNotFoundError:
            return False
        except OSError as exc:
            raise RemoteFileError(f"cannot withdraw {to_glider / name}: {_why(exc)}") from None
        try:
            sync_folder(to_glider)
        except OSError:
            pass    # the file is gone either way; durability of the removal is best effort
        return True

    def probe_to_glider(self) -> None:
        to_glider = self.glider_dir / TO_GLIDER
        probe_dir = to_glider / f"{PROBE_FOLDER}.{secrets.token_hex(4)}"
        tmp = self._stage("probe", b"GENIoS write check\n")
        step = f"create a folder in {to_glider}"
        try:
            os.mkdir(probe_dir)
            step = f"rename a file from {self.staging_dir} into {to_glider}"
            os.replace(tmp, probe_dir / "probe")
            step = f"remove a file from {to_glider}"
            os.unlink(probe_dir / "probe")
            os.rmdir(probe_dir)
        except OSError as exc:
            for leftover in (tmp, probe_dir / "probe"):
                try:
                    leftover.unlink()
                except OSError:
                    pass
            try:
                probe_dir.rmdir()
            except OSError:
                pass
            raise RemoteFileError(f"cannot {step}: {_why(exc)}") from None

    def close(self) -> None:
        """Nothing to release for a local folder."""
