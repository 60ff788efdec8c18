"""Dry run as a dockserver: everything is read from the real one, nothing is written to it.

In dry-run mode the engine takes exactly the path it takes in autonomous mode; only
the last step differs: `upload_to_glider` writes the goto file into a folder of the
state directory (`<state_dir>/dry-run/<glider>/`) and reads it back from there, so
the pilot can see what would have been sent, byte for byte.

Withdrawing is the one write that still reaches the dockserver: it only ever removes
a file GENIoS itself put in `to-glider` that has become outdated (the gate checks its
SHA-256 first), and leaving such a file for the glider to take is never the safer choice.
"""
from __future__ import annotations

from pathlib import Path

from engine.files import write_atomically
from engine.dockserver.base import Dockserver, RemoteFile, RemoteFileError, check_file_name, read_back


class DryRunDockserver:
    """Wraps a real `Dockserver`; uploads go to `record_dir` instead."""

    dry_run = True

    def __init__(self, inner: Dockserver, record_dir: Path | str):
        self.inner = inner
        self.glider = inner.glider
        self.record_dir = Path(record_dir)
        self.location = f"dry-run recorder {self.record_dir} (never {inner.location})"

    def list_logs(self) -> list[RemoteFile]:
        return self.inner.list_logs()

    def read_log(self, name: str, offset: int) -> bytes:
        return self.inner.read_log(name, offset)

    def read_to_glider(self, name: str) -> bytes | None:
        return self.inner.read_to_glider(name)

    def withdraw_from_to_glider(self, name: str) -> bool:
        return self.inner.withdraw_from_to_glider(name)

    def list_archive(self) -> list[RemoteFile]:
        return self.inner.list_archive()

    def read_archive(self, name: str) -> bytes:
        return self.inner.read_archive(name)

    def read_staging(self, name: str) -> bytes | None:
        return self.inner.read_staging(name)

    def write_staging(self, name: str, data: bytes) -> None:
        raise RemoteFileError(f"dry run: not writing {name} to the dockserver")

    def remove_staging(self, name: str) -> None:
        raise RemoteFileError(f"dry run: not removing {name} from the dockserver")

    def probe_to_glider(self) -> None:
        raise RemoteFileError("dry run: not probing to-glider")

    def recorded(self, name: str) -> Path:
        return self.record_dir / check_file_name(name, "to-glider file")

    def upload_to_glider(self, name: str, data: bytes) -> str:
        """Record `data` as what would have been uploaded; returns its SHA-256."""
        final = self.recorded(name)
        try:
            self.record_dir.mkdir(parents=True, exist_ok=True)
            write_atomically(final, data)
            back = final.read_bytes()
        except OSError as exc:
            raise RemoteFileError(f"dry run: cannot record {name} in {self.record_dir}: "
                                  f"{exc.strerror or exc}") from None
        return read_back(final, data, back, what="what the dry run recorded")

    def close(self) -> None:
        """The real dockserver belongs to the engine, which closes it."""
