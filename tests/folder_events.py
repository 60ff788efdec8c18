"""What happens in one folder, seen by the kernel (Linux inotify): proof that nothing is written in place."""
from __future__ import annotations

import ctypes
import ctypes.util
import os
import struct
import sys
from pathlib import Path

import pytest


class FolderEvents:
    """Linux inotify on one folder: every name created in or moved into it."""

    IN_CREATE, IN_MOVED_TO = 0x100, 0x80

    def __init__(self, path: Path) -> None:
        libc_name = ctypes.util.find_library("c")
        if not sys.platform.startswith("linux") or libc_name is None:
            pytest.skip("inotify needs Linux")
        self.libc = ctypes.CDLL(libc_name, use_errno=True)
        self.fd = self.libc.inotify_init1(os.O_NONBLOCK)
        if self.fd < 0:
            pytest.skip("inotify unavailable")
        if self.libc.inotify_add_watch(self.fd, os.fsencode(path), self.IN_CREATE | self.IN_MOVED_TO) < 0:
            pytest.skip("inotify watch refused")

    def names(self) -> list[tuple[str, str]]:
        out = []
        try:
            buf = os.read(self.fd, 65536)
        except BlockingIOError:
            buf = b""
        finally:
            os.close(self.fd)
        i = 0
        while i < len(buf):
            _wd, mask, _cookie, length = struct.unpack_from("iIII", buf, i)
            name = buf[i + 16 : i + 16 + length].rstrip(b"\0").decode()
            out.append(("created" if mask & self.IN_CREATE else "moved in", name))
            i += 16 + length
        return out
