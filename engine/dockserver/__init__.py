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
from engine.dockserver.watch import LogWatcher, WatchUpdate

__all__ = [
    "Dockserver",
    "DockserverError",
    "LocalDockserver",
    "LogWatcher",
    "RemoteFile",
    "RemoteFileError",
    "RemoteFileMissing",
    "UploadVerifyError",
    "WatchUpdate",
    "parse_archive_name",
]
