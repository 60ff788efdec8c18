"""The dockserver as GENIoS sees it: one glider's logs, to-glider queue and archive.

A backend (`local.LocalDockserver`, a folder tree; `sftp.SftpDockserver`, the same
tree over SSH) implements `Dockserver`. Every operation maps onto plain file calls
an SFTP client also has: list + stat a folder, read a file from an offset, write a
staging file + posix_rename, read back, remove. Failures are `DockserverError`s
whose text is one line a pilot can act on (it names the path and the problem);
`RemoteFileError` when one file could not be read or written while the dockserver
itself still answers.
"""
from __future__ import annotations

import hashlib

import re
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

# Archive names are an SFMC format the dialog log prints too: defined once, beside it.
from engine.slocum.archive_name import parse_archive_name  # noqa: F401 (re-exported)

# The folders of one glider on an SFMC dockserver (docs/slocum.md section 1).
LOGS = "logs"
TO_GLIDER = "to-glider"
FROM_GLIDER = "from-glider"
ARCHIVE = "archive"
GLIDER_FOLDERS = (LOGS, TO_GLIDER, FROM_GLIDER, ARCHIVE)

# Uploads are staged here, beside to-glider on the same filesystem: the
# dockserver sends whatever sits in to-glider, partial files included.
STAGING = ".genios-staging"

# `probe_to_glider`'s folder inside to-glider (a folder, so nothing there can be sent).
PROBE_FOLDER = ".genios-write-check"

# Reads are bounded whatever a file's size says (a link to /dev/zero says 0 and never ends).
# A goto file is under 1 KB (8 waypoints at most), the engine's lease a few hundred bytes:
# anything bigger in to-glider, staging or the archive is not what GENIoS reads.
MAX_SMALL_FILE_BYTES = 16 * 1024
# A log is read incrementally; one read hands over at most this much (the rest comes next poll).
LOG_READ_LIMIT = 8 << 20

_PLAIN_NAME = re.compile(r"^[^/\\\x00]+$")


@dataclass(frozen=True)
class RemoteFile:
    """A file as listed on the dockserver; `identity` changes when the file is replaced."""

    name: str
    size: int
    mtime: float        # POSIX seconds (whole seconds over SFTP)
    identity: str       # what the backend can see of the file itself ("dev:inode"; over SFTP, which
                        # shows no inode, a constant): compare for equality only


class DockserverError(Exception):
    """A dockserver operation failed; str() is one line naming the path and the problem."""


class RemoteFileError(DockserverError):
    """One file could not be read or written; the dockserver itself still answers."""


class RemoteFileMissing(RemoteFileError):
    """The file is not there (never was, or vanished between listing and reading)."""


class UploadVerifyError(DockserverError):
    """The file read back from to-glider is not the file uploaded."""


def sha256_hex(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def read_back(final, data: bytes, back: bytes | None, *, what: str = "the upload") -> str:
    """An upload's read-back judged, the one way for every backend: the SHA-256 of what `final` now holds,
    or UploadVerifyError when it is gone or is not `data`."""
    if back is None:
        raise UploadVerifyError(f"{final} vanished right after upload (the dockserver may already have sent it; "
                                f"check {ARCHIVE}/)")
    want, got = sha256_hex(data), sha256_hex(back)
    if got != want:
        raise UploadVerifyError(f"{final} read back differs from {what} (SHA-256 {got[:12]}..., "
                                f"expected {want[:12]}...)")
    return got


@runtime_checkable
class Dockserver(Protocol):
    """One glider's folders on a dockserver. One thread owns an instance."""

    glider: str
    location: str       # where, for messages: a folder path or user@host:path

    def list_logs(self) -> list[RemoteFile]:
        """`<glider>/logs/*.log`, sorted by name."""
        ...

    def read_log(self, name: str, offset: int) -> bytes:
        """The bytes of log `name` from `offset` towards its current end (b"" past the end).

        A backend may return fewer than are there (a slow link, a huge catch-up); the
        caller asks again from where it got to.
        """
        ...

    def upload_to_glider(self, name: str, data: bytes) -> str:
        """Stage outside to-glider, rename over to-glider/name, read back.

        Returns the SHA-256 hex digest of what to-glider now holds; raises
        `UploadVerifyError` when it differs from `data`. to-glider holds the old file
        or the whole new one, never a part of it nor a temporary file.
        """
        ...

    def probe_to_glider(self) -> None:
        """Prove a staged file can be renamed into to-glider, leaving nothing there to send.

        For `genios dockserver check`: a file staged beside to-glider is renamed into a
        probe folder inside it (a folder is never sent to a glider), then both are
        removed. Raises `RemoteFileError` naming the step that failed.
        """
        ...

    def read_to_glider(self, name: str) -> bytes | None:
        """The queued file `name`, or None when to-glider does not hold it."""
        ...

    def withdraw_from_to_glider(self, name: str) -> bool:
        """Remove a queued, not yet delivered file; False when it was not there."""
        ...

    def list_archive(self) -> list[RemoteFile]:
        """Files already sent, named `YYYYMMDDTHHMMSS_<name>`, sorted by name."""
        ...

    def read_staging(self, name: str) -> bytes | None:
        """A small file of GENIoS's own in the staging folder (the engine's lease), or None."""
        ...

    def write_staging(self, name: str, data: bytes) -> None:
        """Replace a small file in the staging folder atomically (never seen half written)."""
        ...

    def remove_staging(self, name: str) -> None:
        """Remove a file of the staging folder; nothing if it is not there."""
        ...

    def read_archive(self, name: str) -> bytes:
        ...

    def close(self) -> None:
        ...


def check_file_name(name: str, what: str = "file") -> str:
    """Refuse names that would leave the folder they are meant for."""
    if not isinstance(name, str) or not _PLAIN_NAME.match(name) or name in (".", ".."):
        raise DockserverError(f"refusing {what} name {name!r}: it must be a plain file name")
    return name
