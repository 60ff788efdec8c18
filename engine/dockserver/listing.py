"""Knowing when a remote folder or file is unchanged without reading it again.

An idle poll must cost the same whatever the number and size of the logs. A folder's
modification time changes when a file appears, vanishes or is renamed in it (not when
one grows), so a backend can stat the folder and reuse its last listing while that
stat is unchanged, and a small file (the engine's lease, the queued goto file) can be
stat'ed instead of read.

The catch is SFTP's clock: version 3 (OpenSSH) carries whole-second mtimes, so a
change made later in the same second as a listing leaves the folder's stamp as it
was. A `Snapshot` therefore vouches for what was read only once a read started at
least `SETTLE_S` after the stamp was first seen: the stamp was set no later than the
stat that showed it, so the server's clock had passed the end of that second by then.
Until then every poll reads again (for a second or two after each change).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from datetime import datetime, timezone
from typing import Any

from engine.slocum.dialog import connection_start_from_name

# A whole second, plus the few milliseconds a kernel's coarse file clock may lag.
SETTLE_S = 1.1


def log_order(name: str) -> tuple:
    """The order of a glider's logs: by the connection start in the name, then the name.

    The last in this order is the newest connection, the only log still growing; the
    others are closed connections (the glider called again).
    """
    stamp = connection_start_from_name(name)
    return (stamp is None, stamp or datetime.min.replace(tzinfo=timezone.utc), name)


@dataclass
class Snapshot:
    """What was last read of one remote folder or file, and the stamp (mtime, size) it was read under."""

    stamp: tuple | None = None
    first_seen: float = 0.0      # monotonic time of the first stat that showed `stamp`
    value: Any = None            # what was read (a listing, the bytes); None: nothing usable
    read_at: float = -math.inf   # monotonic time the read of `value` started

    def vouches(self, stamp: tuple, now: float) -> bool:
        """Record a stat taken just before `now`; True when `value` is known to be what it stands for."""
        if stamp != self.stamp:
            self.stamp, self.first_seen, self.value, self.read_at = stamp, now, None, -math.inf
            return False
        return self.value is not None and self.read_at >= self.first_seen + SETTLE_S

    def store(self, value: Any, read_at: float) -> None:
        self.value, self.read_at = value, read_at

    def forget(self) -> None:
        self.stamp, self.value, self.read_at = None, None, -math.inf
