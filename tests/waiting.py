"""Waiting on another process or thread without timing it: look again until a condition holds or an upper bound passes."""
from __future__ import annotations

import time

WAIT_S = 60.0   # an upper bound for what happens within a few polls on a loaded machine; never a speed assertion


def wait_for(condition, timeout_s: float = WAIT_S) -> bool:
    """True as soon as `condition()` holds; False if it still does not after `timeout_s`."""
    deadline = time.monotonic() + timeout_s
    while not condition():
        if time.monotonic() > deadline:
            return False
        time.sleep(0.05)
    return True
