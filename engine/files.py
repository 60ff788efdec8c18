"""Reading a file without being fooled by it, and replacing one in a single step.

`open()` on a named pipe blocks until someone writes to it (for ever, at 3 a.m.), a
device may never end (a link to /dev/zero is read until the OOM killer comes), and a
folder or a 10 GB file is not what anyone meant. The file is opened without blocking,
checked to be a regular file of a sensible size, then read, never past a limit
whatever its size said. Problems are OSErrors whose `strerror` is the pilot's
sentence, so callers that already report `OSError.strerror` say the right thing.

`inside` (a folder) also refuses a symbolic link that leads out of that folder: the
dockserver's tree is GENIoS's to read, the rest of the machine is not.

`write_atomically` is the one way GENIoS replaces a file (the heartbeat, the journal's
marker, a goto file, a dry run's record, a report's figures, the local dockserver): a
reader sees the old file or the new one, never half of either.
"""
from __future__ import annotations

import errno
import os
import secrets
import stat
from contextlib import contextmanager
from pathlib import Path

MAX_INPUT_BYTES = 256 * 1024 * 1024   # far beyond any dialog log, goto file or config
_FLAGS = os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0)


def kind_of(mode: int) -> str:
    """'a named pipe', 'a device', ... for a file mode that is not a regular file's."""
    if stat.S_ISDIR(mode):
        return "a folder"
    if stat.S_ISFIFO(mode):
        return "a named pipe"
    if stat.S_ISSOCK(mode):
        return "a socket"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISLNK(mode):
        return "a symbolic link"
    return "not a regular file"


def not_regular(mode: int) -> str:
    """The sentence for a file that is not a regular file: 'is a named pipe, not a regular file'."""
    kind = kind_of(mode)
    return kind if kind == "not a regular file" else f"is {kind}, not a regular file"


def size_text(n: int) -> str:
    if n >= 1_000_000:
        return f"{n / 1e6:.0f} MB"
    if n >= 10_000:
        return f"{n / 1e3:.0f} KB"
    return f"{n} bytes"


def is_inside(path: str, folder: str) -> bool:
    """Is `path` (resolved) `folder` (resolved) or somewhere below it?"""
    return os.path.commonpath([path, folder]) == folder


def open_regular(path: Path | str, *, inside: Path | str | None = None) -> int:
    """A descriptor open for reading on a regular file (the caller closes it); OSError for anything else."""
    path = str(path)
    try:
        fd = _open(path, inside)
    except IsADirectoryError:
        raise OSError(errno.EISDIR, "is a folder, not a file", path) from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise OSError(errno.EINVAL, not_regular(st.st_mode), path)
    except BaseException:
        os.close(fd)
        raise
    return fd


def _open(path: str, inside: Path | str | None) -> int:
    if inside is None:
        return os.open(path, _FLAGS)
    try:
        return os.open(path, _FLAGS | os.O_NOFOLLOW)
    except OSError as exc:
        if exc.errno != errno.ELOOP:
            raise
    # A symbolic link: followed only while it stays in the folder.
    target, root = os.path.realpath(path), os.path.realpath(inside)
    if not is_inside(target, root):
        raise OSError(errno.EXDEV, f"is a link to {target}, outside {root}: not read", path)
    return os.open(target, _FLAGS)


def _read_at_most(fd: int, limit: int) -> bytes:
    chunks, got = [], 0
    while got < limit:
        chunk = os.read(fd, min(1 << 20, limit - got))
        if not chunk:
            break
        chunks.append(chunk)
        got += len(chunk)
    return b"".join(chunks)


def read_regular_file(path: Path | str, limit_bytes: int = MAX_INPUT_BYTES, *,
                      inside: Path | str | None = None) -> bytes:
    """The bytes of a regular file of at most `limit_bytes`; OSError (with a readable strerror) for anything else."""
    fd = open_regular(path, inside=inside)
    try:
        size = os.fstat(fd).st_size
        if size <= limit_bytes:
            data = _read_at_most(fd, limit_bytes + 1)   # a file that grows while it is read is refused too
            if len(data) <= limit_bytes:
                return data
            size = max(size, len(data))
        raise OSError(errno.EFBIG, f"is {size_text(size)}, larger than such a file can be "
                                   f"(at most {size_text(limit_bytes)}): not read", str(path))
    finally:
        os.close(fd)


def read_regular_part(path: Path | str, offset: int, max_bytes: int, *, inside: Path | str | None = None) -> bytes:
    """Up to `max_bytes` of a regular file from `offset` (b"" past its end): a log read a piece at a time."""
    fd = open_regular(path, inside=inside)
    try:
        if offset:
            os.lseek(fd, offset, os.SEEK_SET)
        return _read_at_most(fd, max_bytes)
    finally:
        os.close(fd)


# ---------------------------------------------------------------------------- replacing a file


def temp_name(path: Path | str, folder: Path | str | None = None, *, prefix: str = ".") -> Path:
    """A fresh temporary name for `path`'s next version, in `folder` (same filesystem) or beside it."""
    path = Path(path)
    where = Path(folder) if folder is not None else path.parent
    return where / f"{prefix}{path.name}.{os.getpid()}.{secrets.token_hex(4)}.tmp"


def write_fresh(path: Path | str, data: bytes | str, *, fsync: bool = True, mode: int = 0o644) -> None:
    """Write a file that must not exist yet, all of it, fsynced unless told not to; OSError as raised."""
    blob = data.encode("utf-8") if isinstance(data, str) else bytes(data)
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0), mode)
    try:
        view = memoryview(blob)
        while view:
            view = view[os.write(fd, view):]
        if fsync:
            os.fsync(fd)
    finally:
        os.close(fd)


def sync_folder(path: Path | str) -> None:
    """A rename is durable only once its folder is synced."""
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def remove_quietly(path: Path | str) -> None:
    try:
        os.unlink(path)
    except OSError:
        pass


def write_atomically(path: Path | str, data: bytes | str, *, staging_dir: Path | str | None = None,
                     fsync: bool = True, durable_rename: bool = False, mode: int | None = None) -> Path:
    """Replace `path` with `data` in one rename: a temporary file (in `staging_dir`, on the same filesystem,
    or beside `path`) written in full and fsynced, then renamed over it; removed again on any failure.

    `durable_rename` also syncs the folder, so the rename survives a power cut; `fsync=False` for a file
    rewritten so often that the last version lost to a crash does not matter (the heartbeat). `mode` sets
    the permissions whatever the umask (a goto file the dockserver's account must read).
    """
    path = Path(path)
    tmp = temp_name(path, staging_dir)
    try:
        write_fresh(tmp, data, fsync=fsync)
        if mode is not None:
            os.chmod(tmp, mode)
        os.replace(tmp, path)
    except BaseException:
        remove_quietly(tmp)
        raise
    if durable_rename:
        try:
            sync_folder(path.parent)
        except OSError:
            pass   # the file is in place either way; the rename's durability is best effort
    return path


@contextmanager
def replaced_atomically(path: Path | str, *, prefix: str = "."):
    """For a writer that wants a path (a figure's savefig): yields a temporary one beside `path`, renamed over
    it when the block succeeds, removed when it fails."""
    path = Path(path)
    tmp = path.with_name(f"{prefix}{os.getpid()}-{secrets.token_hex(4)}-{path.name}")   # keeps the extension
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            remove_quietly(tmp)
