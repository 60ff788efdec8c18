"""Driving the real GeniosApp: its screen as text, waits that end on a message, a recorded snapshot."""
from __future__ import annotations

import asyncio
import io
import json
from contextlib import asynccontextmanager
from pathlib import Path

import pytest
from rich.console import Console

from genios_tui import messages as m

DATA = Path(__file__).parent / "data"
SNAPSHOTS = Path(__file__).parent / "snapshots"
WAIT_S = 30.0   # an upper bound for what happens within a poll or two; never a speed assertion


def screen_text(app) -> str:
    """What the terminal shows, as text: every cell of the screen, trailing spaces stripped."""
    width, height = app.size
    console = Console(width=width, height=height, file=io.StringIO(), force_terminal=True, color_system=None,
                      record=True, legacy_windows=False)
    console.print(app.screen._compositor.render_update(full=True, screen_stack=app._background_screens))
    return "\n".join(line.rstrip() for line in console.export_text(styles=False).splitlines())


class Messages:
    """A `message_hook` for `run_test`: wake a waiting test whenever the app gets a message."""

    def __init__(self):
        self.seen: list = []
        self._arrived = asyncio.Event()

    def __call__(self, message) -> None:
        self.seen.append(message)
        self._arrived.set()

    async def until(self, pilot, condition, what: str, timeout_s: float = WAIT_S):
        """Wait until `condition()` holds, looking again after each message the app receives."""
        loop = asyncio.get_running_loop()
        deadline = loop.time() + timeout_s
        while True:
            await pilot.pause()
            if condition():
                return
            self._arrived.clear()
            left = deadline - loop.time()
            if left <= 0:
                raise AssertionError(f"timed out waiting for {what}; the screen:\n{screen_text(pilot.app)}")
            try:
                await asyncio.wait_for(self._arrived.wait(), left)
            except asyncio.TimeoutError:
                pass


def recorded_snapshot() -> dict:
    return json.loads((DATA / "grays_reef_snapshot.json").read_text())


class RecordedLink:
    """A link that plays a recorded snapshot (or several), then stays quiet: no engine needed."""

    def __init__(self, snapshots, connected=True):
        self.snapshots = snapshots
        self.connected = connected
        self.sent: list = []

    def __call__(self, state_dir, post):
        self.post = post
        return self

    def run(self):
        if self.connected:
            self.post(m.EngineConnected({"gliders": [g["name"] for g in self.snapshots[0]["gliders"]],
                                         "protocol": 1}))
        for s in self.snapshots:
            self.post(m.SnapshotArrived(s))

    def send(self, name, glider=None, **args):
        self.sent.append((name, glider, args))
        return f"c{len(self.sent)}"

    def close(self):
        pass


@pytest.fixture
def messages():
    return Messages()


@asynccontextmanager
async def on_screen(messages: Messages, snapshots, size=(120, 40)):
    """The real app over a RecordedLink playing `snapshots` (its clock standing still), run until the
    first is on screen: yields (app, link, pilot)."""
    from genios_tui.app import GeniosApp

    link = RecordedLink(snapshots)
    app = GeniosApp("/nonexistent", link_factory=link, monotonic=lambda: 0.0)
    async with app.run_test(size=size, message_hook=messages) as pilot:
        await messages.until(pilot, lambda: app.snapshots_shown >= 1, "the snapshot")
        yield app, link, pilot


# --- a real engine, in-process, serving its real control socket (the control tests' fixtures) -----

from tests.control.conftest import real_logs, served, site  # noqa: E402,F401
