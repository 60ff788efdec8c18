"""The dockserver: one interface (`Dockserver`), a local-folder backend, and the log watcher."""
from engine.dockserver.base import (
    Dockserver,
    DockserverError,
    RemoteFile,
    RemoteFileError,
    RemoteFileMissing,
    UploadVerifyError,
    parse_archive_name,
)
from engine.dockserver.local import LocalDockserver

__all__ = [
    "Dockserver",
    "DockserverError",
    "LocalDockserver",
    "RemoteFile",
    "RemoteFileError",
    "RemoteFileMissing",
    "UploadVerifyError",
    "parse_archive_name",
]
