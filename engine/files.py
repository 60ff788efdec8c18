"""Reading a file a pilot named on the command line, or in a config, without being fooled by it.

`open()` on a named pipe blocks until someone writes to it (for ever, at 3 a.m.), a
device may never end, and a folder or a 10 GB file is not what anyone meant. The file
is opened without blocking, checked to be a regular file of a sensible size, then read.
Problems are OSErrors whose `strerror` is the pilot's sentence, so callers that already
report `OSError.strerror` say the right thing.
"""
from __future__ import annotations

import os
import stat
from pathlib import Path

MAX_INPUT_BYTES = 256 * 1024 * 1024   # far beyond any dialog log, goto file or config


def _kind(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "a folder"
    if stat.S_ISFIFO(mode):
        return "a named pipe"
    if stat.S_ISSOCK(mode):
        return "a socket"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    return "not a regular file"


def read_regular_file(path: Path | str, limit_bytes: int = MAX_INPUT_BYTES) -> bytes:
    """The bytes of a regular file; OSError (with a readable strerror) for anything else."""
    path = str(path)
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_CLOEXEC", 0))
    except IsADirectoryError:
        raise OSError(21, "is a folder, not a file", path) from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            kind = _kind(st.st_mode)
            raise OSError(22, f"is {kind}, not a regular file" if kind != "not a regular file" else kind, path)
        if st.st_size > limit_bytes:
            raise OSError(27, f"is {st.st_size / 1e6:.0f} MB, larger than any file GENIoS reads", path)
        chunks = []
        while True:
            chunk = os.read(fd, 1 << 20)
            if not chunk:
                break
            chunks.append(chunk)
        return b"".join(chunks)
    finally:
        os.close(fd)
