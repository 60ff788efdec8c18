"""Virtual and wall clocks for the simulator (the wall clock with a fake monotonic time)."""
from __future__ import annotations

import pytest

from engine.gsim.clock import VirtualClock, WallClock


class FakeTime:
    def __init__(self):
        self.now = 100.0
        self.slept = []

    def monotonic(self):
        return self.now

    def sleep(self, s):
        self.slept.append(s)
        self.now += s


def test_virtual_clock_jumps_and_never_goes_back():
    c = VirtualClock(1000.0)
    c.wait_until(5000.0)
    c.wait_until(4000.0)
    assert c.now_s() == 5000.0


def test_wall_clock_runs_speedup_times_faster_than_real_time():
    fake = FakeTime()
    c = WallClock(1000.0, 60.0, monotonic=fake.monotonic, sleep=fake.sleep)
    fake.now += 2.0
    assert c.now_s() == pytest.approx(1120.0)
    c.wait_until(1000.0 + 3600.0)             # one simulated hour = one wall minute
    assert fake.now - 100.0 == pytest.approx(60.0)
    assert c.now_s() == pytest.approx(4600.0)
    assert max(fake.slept) <= 1.0             # wakes at least once a second (Ctrl-C stays prompt)
    with pytest.raises(ValueError):
        WallClock(0.0, 0.0)
