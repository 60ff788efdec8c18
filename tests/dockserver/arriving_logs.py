"""Dialog logs written into a dockserver tree piece by piece, as SFMC writes them, and the oracle: the same bytes parsed as whole files."""
from __future__ import annotations

from engine.dockserver.local import LocalDockserver
from engine.dockserver.watch import QUIET_BEFORE_FINISH, LogWatcher, WatchUpdate
from engine.slocum.dialog import merge_log_parses, parse_log_bytes


def append(ds: LocalDockserver, name: str, data: bytes) -> None:
    with open(ds.glider_dir / "logs" / name, "ab") as f:
        f.write(data)


def expected(files: dict[str, bytes]):
    """The whole-file parse of `files` (name -> bytes), merged across files."""
    return merge_log_parses(parse_log_bytes(data, name) for name, data in files.items())


def drain(watcher: LogWatcher, clock) -> WatchUpdate:
    """Let the newest log go quiet so its parser is finished (`clock.t` is the watcher's now)."""
    clock.t += QUIET_BEFORE_FINISH
    return watcher.poll()


def polls_as_they_arrive(ds: LocalDockserver, watcher: LogWatcher, files: dict[str, bytes], cuts):
    """Each log of `files` in turn appended in pieces cut at `cuts`, the watcher polled after each: its updates."""
    for name, whole in files.items():
        start = 0
        for cut in sorted({c for c in cuts if c < len(whole)} | {len(whole)}):
            append(ds, name, whole[start:cut])
            start = cut
            yield watcher.poll()
