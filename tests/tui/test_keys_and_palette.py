"""Every action from the keyboard: the palette offers the keys' actions, and g picks among several gliders."""
from __future__ import annotations

import copy

from textual.command import CommandPalette

from genios_tui.app import GeniosApp
from genios_tui.screens.confirm import ConfirmScreen
from genios_tui.screens.glider_picker import GliderPicker
from tests.tui.conftest import RecordedLink, on_screen, recorded_snapshot, screen_text


def two_gliders() -> dict:
    snapshot = recorded_snapshot()
    other = copy.deepcopy(snapshot["gliders"][0])
    other.update(name="usf-bass", mode="manual")
    snapshot["gliders"].append(other)
    return snapshot


async def test_the_command_palette_offers_the_same_actions(messages):
    async with on_screen(messages, [recorded_snapshot()], (120, 40)) as (app, link, pilot):
        await pilot.press("ctrl+p")
        await messages.until(pilot, lambda: isinstance(app.screen, CommandPalette), "the palette")
        text = screen_text(app)
        for title in ("Switch mode", "Approve the proposed plan", "Poll now", "Help", "Quit"):
            assert title in text
        await pilot.press(*"poll now")
        await messages.until(pilot, lambda: "ask the engine to poll" in screen_text(app), "the match")
        await pilot.press("enter")
        await messages.until(pilot, lambda: link.sent, "the command sent")
        assert link.sent == [("poll", "usf-sam", {})]
        assert app.last_answer == "asked the engine: poll usf-sam now"


async def test_g_picks_another_glider_and_the_panes_follow(messages):
    async with on_screen(messages, [two_gliders()], (120, 40)) as (app, link, pilot):
        assert "usf-sam (1 of 2, g: pick)" in screen_text(app) and app.query_one("#badge").label == "AUTONOMOUS"
        await pilot.press("g")
        await messages.until(pilot, lambda: isinstance(app.screen, GliderPicker), "the picker")
        await pilot.press("down", "enter")
        await messages.until(pilot, lambda: app.glider == "usf-bass", "the other glider")
        text = screen_text(app)
        assert "usf-bass (2 of 2, g: pick)" in text and " MANUAL " in text and "usf-bass  virtual mooring" in text
        # m asks about the glider on screen.
        await pilot.press("m")
        await messages.until(pilot, lambda: isinstance(app.screen, ConfirmScreen), "the confirmation")
        assert "Switch usf-bass from MANUAL to AUTONOMOUS?" in screen_text(app)
        await pilot.press("y")
        await messages.until(pilot, lambda: link.sent, "the command sent")
        assert link.sent[0][:2] == ("mode", "usf-bass") and link.sent[0][2]["mode"] == "autonomous"


async def test_one_glider_no_picker(messages):
    async with on_screen(messages, [recorded_snapshot()], (80, 24)) as (app, link, pilot):
        await pilot.press("g")
        await pilot.pause()
        assert len(app.screen_stack) == 1 and app.check_action("pick_glider", ()) is None


async def test_closing_the_screen_between_two_ticks_is_quiet(monkeypatch):
    # The clock ticks once a second; a tick that fell while the app was closing found its
    # panes gone and ended the pilot's session in a traceback (seen once in CI under load).
    # Ticking every half millisecond, every close falls on a tick.
    import genios_tui.app as app_module

    monkeypatch.setattr(app_module, "TICK_S", 0.0005)
    for _ in range(2):
        app = GeniosApp("/nonexistent", link_factory=RecordedLink([recorded_snapshot()]), monotonic=lambda: 0.0)
        async with app.run_test(size=(120, 40)) as pilot:
            await pilot.pause()
            assert "usf-sam" in screen_text(app)
        assert app.return_code in (None, 0)
