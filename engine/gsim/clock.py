"""Simulation clocks: simulated POSIX seconds, either as fast as possible or tied to the wall.

Both answer `now_s()` and `wait_until(t_s)`. The virtual clock jumps (a run is
then deterministic and takes only the CPU time of the physics); the wall clock
sleeps so that simulated time runs `speedup` times faster than real time, which
is what a live demo with a human (or a polling engine) watching needs.
"""
from __future__ import annotations

import time


class VirtualClock:
    """Simulated time that moves only when told to."""

    def __init__(self, start_s: float):
        self._now = float(start_s)

    def now_s(self) -> float:
        return self._now

    def wait_until(self, t_s: float) -> None:
        self._now = max(self._now, float(t_s))


class WallClock:
    """Simulated time = start + speedup x (wall seconds since construction)."""

    def __init__(self, start_s: float, speedup: float = 1.0, *, monotonic=time.monotonic, sleep=time.sleep):
        if not speedup > 0:
            raise ValueError(f"speedup must be > 0, got {speedup!r}")
        self.start_s = float(start_s)
        self.speedup = float(speedup)
        self._monotonic, self._sleep = monotonic, sleep
        self._wall0 = monotonic()

    def now_s(self) -> float:
        return self.start_s + (self._monotonic() - self._wall0) * self.speedup

    def wait_until(self, t_s: float) -> None:
        while True:
            ahead = (float(t_s) - self.now_s()) / self.speedup
            if ahead <= 0:
                return
            self._sleep(min(ahead, 1.0))
