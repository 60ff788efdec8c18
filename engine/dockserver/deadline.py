"""Remote calls under a hard deadline, run by the one thread that owns the connection.

A network library's own timeouts are not enough: paramiko has open "hangs for ever"
bugs, a slow link answers just often enough to never time out, and an `SFTPClient`
shared between threads deadlocks. So a remote backend hands every call to its
`ConnectionOwner`, a thread of its own that alone touches the connection, and waits
for the answer at most `deadline_s`. A call that misses its deadline breaks the
owner: the caller gets a one-line `DockserverError` at once, the connection is
closed from another thread (which also wakes the stuck call) and never reused, and
every later call fails at once with the same line until the backend is rebuilt.
The caller's thread (a glider's worker, `Engine.close()`) is never held longer
than the deadline, whatever the network does.
"""
from __future__ import annotations

import logging
import queue
import threading
from concurrent.futures import Future
from concurrent.futures import TimeoutError as FutureTimeout
from typing import Callable, TypeVar

from engine.dockserver.base import DockserverError

log = logging.getLogger("genios.engine")

T = TypeVar("T")


class ConnectionOwner:
    """One thread that runs a connection's calls in turn; each caller waits at most its deadline."""

    def __init__(self, name: str, on_break: Callable[[], None] | None = None) -> None:
        self.broken: str | None = None     # why the connection is unusable (one line), once it is
        self._on_break = on_break
        self._jobs: queue.SimpleQueue = queue.SimpleQueue()
        self._thread = threading.Thread(target=self._serve, name=name, daemon=True)
        self._thread.start()

    def run(self, job: Callable[[], T], *, what: str, deadline_s: float) -> T:
        """`job()` in the owner thread; its result or exception, or DockserverError after `deadline_s`."""
        if self.broken is not None:
            raise DockserverError(self.broken)
        future: Future = Future()
        self._jobs.put((job, future))
        try:
            return future.result(timeout=deadline_s)
        except FutureTimeout:
            self.break_off(f"{what}: no answer within {deadline_s:g} s (connection dropped)")
            raise DockserverError(self.broken) from None

    def break_off(self, why: str) -> None:
        """Never use the connection again: stop the thread, close the connection without waiting for it."""
        if self.broken is None:
            self.broken = why
        self._jobs.put(None)
        hook, self._on_break = self._on_break, None
        if hook is not None:
            # A call stuck in the network may hold locks the close needs: close from
            # a thread of its own, never from the caller's.
            threading.Thread(target=_quietly, args=(hook,), name=f"{self._thread.name}-close", daemon=True).start()

    def stop(self) -> None:
        """Let the thread end after the calls already queued (a clean close)."""
        self._jobs.put(None)

    def _serve(self) -> None:
        while True:
            item = self._jobs.get()
            if item is None:
                return
            job, future = item
            if not future.set_running_or_notify_cancel():
                continue
            try:
                future.set_result(job())
            except BaseException as exc:  # noqa: BLE001 - handed to the caller, who translates it
                future.set_exception(exc)


def _quietly(fn: Callable[[], None]) -> None:
    try:
        fn()
    except Exception:  # noqa: BLE001 - closing a broken connection may fail in any way
        log.debug("closing a broken dockserver connection failed", exc_info=True)
