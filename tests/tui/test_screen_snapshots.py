"""The whole screen as text at the sizes a pilot uses, drawn from a recorded engine snapshot.

The expected screens are in tests/tui/snapshots/*.txt (read them: they are what the pilot
sees). After a deliberate change to the screen, rewrite them with
`GENIOS_UPDATE_SNAPSHOTS=1 .venv/bin/python -m pytest tests/tui/test_screen_snapshots.py`
and read the diff before committing it.
"""
from __future__ import annotations

import os

import pytest

from genios_tui import messages as m
from genios_tui.app import PANE_TITLES, GeniosApp
from tests.tui.conftest import SNAPSHOTS, RecordedLink, recorded_snapshot, screen_text


def check_snapshot(name: str, text: str) -> None:
    path = SNAPSHOTS / f"{name}.txt"
    if os.environ.get("GENIOS_UPDATE_SNAPSHOTS") == "1":
        path.parent.mkdir(exist_ok=True)
        path.write_text(text + "\n", encoding="utf-8")
    expected = path.read_text(encoding="utf-8").rstrip("\n")
    assert text == expected, f"the screen differs from {path}:\n{text}"


def keys_drawn(app) -> bool:
    """The footer's keys are drawn a refresh after the panes (on a loaded machine, once not yet at the snapshot)."""
    return "^p palette" in screen_text(app)


async def shown(size, messages, *, snapshot=None, connected=True):
    link = RecordedLink([snapshot or recorded_snapshot()], connected=connected)
    app = GeniosApp("/nonexistent", link_factory=link, monotonic=lambda: 0.0)   # the clock stands still
    return app, link


@pytest.mark.parametrize("size", [(120, 40), (80, 24)])
async def test_the_four_panes_at_the_sizes_a_pilot_uses(size, messages):
    app, _ = await shown(size, messages)
    async with app.run_test(size=size, message_hook=messages) as pilot:
        await messages.until(pilot, lambda: app.snapshots_shown >= 1 and keys_drawn(app), "the snapshot on screen")
        text = screen_text(app)
    for title in PANE_TITLES:
        assert f" {title} " in text
    assert "AUTONOMOUS" in text and "31.37080N 80.57217W" in text and "@" in text
    check_snapshot(f"grays_reef_{size[0]}x{size[1]}", text)


async def test_below_80x24_the_screen_says_what_it_needs(messages):
    app, _ = await shown((70, 20), messages)
    async with app.run_test(size=(70, 20), message_hook=messages) as pilot:
        await messages.until(pilot, lambda: app.snapshots_shown >= 1, "the snapshot")
        text = screen_text(app)
        assert "GENIoS needs a terminal of at least 80x24; this one is 70x20." in " ".join(text.split())
        await pilot.resize_terminal(80, 24)
        await messages.until(pilot, lambda: "Glider status" in screen_text(app), "the panes back")


async def test_disconnected_the_last_state_stays_dimmed_and_says_so(messages):
    app, link = await shown((120, 40), messages)
    async with app.run_test(size=(120, 40), message_hook=messages) as pilot:
        await messages.until(pilot, lambda: app.snapshots_shown >= 1, "the snapshot")
        app.post_message(m.EngineDisconnected("the engine closed the connection"))
        await messages.until(pilot, lambda: not app.connected and keys_drawn(app), "the disconnection")
        text = screen_text(app)
        assert app.query_one("#panes").has_class("-disconnected")
        assert "31.37080N 80.57217W" in text and "AUTONOMOUS" in text     # the last state, kept
        check_snapshot("grays_reef_disconnected_120x40", text)
        # Nothing can be asked of an engine that is not there: the keys are greyed out and do nothing.
        await pilot.press("m", "r")
        await pilot.pause()
        assert len(app.screen_stack) == 1 and link.sent == []


async def test_f1_help_lists_every_key(messages):
    app, _ = await shown((80, 24), messages)
    async with app.run_test(size=(80, 24), message_hook=messages) as pilot:
        await messages.until(pilot, lambda: app.snapshots_shown >= 1, "the snapshot")
        await pilot.press("f1")
        await messages.until(pilot, lambda: "Keys" in screen_text(app) and keys_drawn(app), "the help screen")
        text = screen_text(app)
        for key in ("m ", "a ", "r ", "g ", "Ctrl+P", "F1", "q "):
            assert key in text
        check_snapshot("help_80x24", text)
        await pilot.press("escape")
        await messages.until(pilot, lambda: "Keys" not in screen_text(app), "the help closed")
