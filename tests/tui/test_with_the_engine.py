"""The real app, driven by its pilot, against a real engine in this process (threads, journal, socket).

Every wait ends on a message the app received (tests.tui.conftest.Messages), bounded by
WAIT_S; nothing here sleeps for a guessed time.
"""
from __future__ import annotations

import socket
import threading

from engine.config import load_config
from engine.control import protocol as p
from engine.journal.store import Journal
from engine.run.status import engine_status
from genios_tui.app import GeniosApp
from genios_tui.screens.approve import ApproveScreen
from genios_tui.screens.confirm import ConfirmScreen
from tests.tui.conftest import recorded_snapshot, screen_text


def badge(app) -> str:
    return app.query_one("#badge").label


def plan_state(app):
    g = app.current_glider()
    return None if g is None or g.get("plan") is None else (g["plan"]["id"], g["plan"]["state"])


def previous_state(app):
    """The state of the goto file uploaded before the current plan (the approval's diff is against it)."""
    g = app.current_glider()
    return None if g is None or g.get("previous_goto") is None else g["previous_goto"]["state"]


async def test_m_then_y_switches_the_mode_and_the_badge_follows_the_engine(site, served, messages):
    site.write_config(mode="autonomous")
    served()
    app = GeniosApp(site.state)
    async with app.run_test(size=(120, 40), message_hook=messages) as pilot:
        await messages.until(pilot, lambda: badge(app) == "AUTONOMOUS", "the engine's mode")
        await pilot.press("m")
        await messages.until(pilot, lambda: isinstance(app.screen, ConfirmScreen), "the confirmation")
        assert "Switch unit_1033 from AUTONOMOUS to MANUAL?" in screen_text(app)
        assert badge(app) == "AUTONOMOUS"       # nothing changes on a key press
        await pilot.press("y")
        await messages.until(pilot, lambda: badge(app) == "MANUAL", "the engine confirming MANUAL")
        assert app.last_answer == "engine: unit_1033: mode autonomous -> manual"
        journal = Journal(site.state / "journal.sqlite", readonly=True)
        assert journal.mode("unit_1033") == "manual"
        journal.close()
        assert engine_status(load_config(site.config))["gliders"][0]["mode"] == "manual"
        # n says no: nothing is sent.
        await pilot.press("m")
        await messages.until(pilot, lambda: isinstance(app.screen, ConfirmScreen), "the confirmation")
        await pilot.press("n")
        await messages.until(pilot, lambda: not isinstance(app.screen, ConfirmScreen), "the dialog closed")
        assert badge(app) == "MANUAL" and app.pending == {}
        # And back, round trip.
        await pilot.press("m", "y")
        await messages.until(pilot, lambda: badge(app) == "AUTONOMOUS", "the engine confirming AUTONOMOUS")


async def test_manual_mode_a_shows_the_goto_file_and_its_diff_and_y_uploads_it(site, served, real_logs, messages):
    site.write_config(mode="manual")
    served()
    app = GeniosApp(site.state)
    async with app.run_test(size=(120, 40), message_hook=messages) as pilot:
        await messages.until(pilot, lambda: badge(app) == "MANUAL", "the engine's mode")
        assert app.check_action("approve", ()) is None            # nothing to approve yet: greyed out
        site.drop_log(real_logs[0])
        await pilot.press("r")                                     # poll now
        await messages.until(pilot, lambda: plan_state(app) == (1, "proposed"), "a proposed plan")
        assert "#1 proposed" in screen_text(app) and not site.goto.exists()
        await pilot.press("a")
        await messages.until(pilot, lambda: isinstance(app.screen, ApproveScreen), "the goto file")
        text = screen_text(app)
        assert "Upload plan #1 to unit_1033?" in text and "goto_l10.ma, proposed (plan #1):" in text
        assert "behavior_name=goto_list" in text
        assert "(nothing uploaded before: the whole file is new)" in text
        await pilot.press("y")
        await messages.until(pilot, lambda: plan_state(app) == (1, "verified"), "the upload verified")
        assert app.last_answer == "engine: plan #1 approved; uploading it now"
        goto_text = app.current_glider()["plan"]["goto_text"]
        assert site.goto.read_text() == goto_text

        # The next surfacing: plan #1 is outdated (the engine withdraws it from to-glider); plan #2 is
        # shown against it, the last file uploaded, and n leaves it be.
        site.drop_log(real_logs[1])
        await pilot.press("r")
        # one surfacing's cycle journals plan #2 before its gate withdraws plan #1 (the withdrawal reads
        # to-glider first), and a snapshot may fall between the two: the withdrawal shows a moment later
        await messages.until(pilot, lambda: plan_state(app) == (2, "proposed") and previous_state(app) == "withdrawn",
                             "the second plan, the first withdrawn")
        await pilot.press("a")
        await messages.until(pilot, lambda: isinstance(app.screen, ApproveScreen), "the second goto file")
        text = screen_text(app)
        assert "changes from the last uploaded file, plan #1 (withdrawn):" in text
        assert "--- plan #1 (withdrawn)" in text and "+++ plan #2" in text
        await pilot.press("n")
        await messages.until(pilot, lambda: not isinstance(app.screen, ApproveScreen), "the screen closed")
        assert plan_state(app) == (2, "proposed") and not site.goto.exists()


async def test_the_engine_goes_away_and_comes_back(site, served, messages):
    site.write_config(mode="autonomous")
    first = served()
    app = GeniosApp(site.state)
    async with app.run_test(size=(120, 40), message_hook=messages) as pilot:
        await messages.until(pilot, lambda: app.connected and badge(app) == "AUTONOMOUS", "connected")
        first.shut()
        await messages.until(pilot, lambda: "engine disconnected" in screen_text(app), "the disconnection")
        assert app.query_one("#panes").has_class("-disconnected") and badge(app) == "AUTONOMOUS"
        # While it was away the pilot set the mode from the command line (straight into the journal).
        journal = Journal(site.state / "journal.sqlite", create=False)
        from datetime import datetime, timezone
        journal.set_mode("unit_1033", "manual", datetime.now(timezone.utc), by="pilot at the shell")
        journal.close()
        served()
        await messages.until(pilot, lambda: app.connected and badge(app) == "MANUAL", "reconnected, up to date")
        assert not app.query_one("#panes").has_class("-disconnected")
        assert "engine connected" in screen_text(app)
        assert any(getattr(msg, "event", {}).get("what") == "mode" for msg in messages.seen)


class RefusingEngine:
    """A fake engine on a real socket that refuses every command: the fault a real one rarely stages."""

    def __init__(self, state_dir, reason: str):
        self.path = p.socket_path(state_dir)
        self.reason = reason
        self.listener = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        self.listener.bind(str(self.path))
        self.listener.listen(1)
        self.commands: list[dict] = []
        self.thread = threading.Thread(target=self.serve, daemon=True)
        self.thread.start()

    def serve(self):
        import json
        conn, _ = self.listener.accept()
        f = conn.makefile("rwb")
        f.write(p.encode("hello", protocol=1, engine_pid=1, gliders=["usf-sam"]))
        f.flush()
        f.readline()
        f.write(p.encode("snapshot", snapshot=recorded_snapshot()))
        f.flush()
        for line in f:
            message = json.loads(line)
            self.commands.append(message)
            f.write(p.encode("reject", id=message["id"], reason=self.reason))
            f.flush()

    def close(self):
        self.listener.close()


async def test_a_refused_switch_leaves_the_badge_and_says_why(tmp_path, messages):
    fake = RefusingEngine(tmp_path, "cannot write the journal: database is locked")
    app = GeniosApp(tmp_path)
    try:
        async with app.run_test(size=(120, 40), message_hook=messages) as pilot:
            await messages.until(pilot, lambda: badge(app) == "AUTONOMOUS", "the fake engine's snapshot")
            await pilot.press("m", "y")
            await messages.until(pilot, lambda: "refused" in app.last_answer, "the refusal")
            assert app.last_answer == ("engine refused mode manual for usf-sam: cannot write the journal: "
                                       "database is locked")
            assert badge(app) == "AUTONOMOUS"
            assert fake.commands[0]["name"] == "mode" and fake.commands[0]["args"]["mode"] == "manual"
    finally:
        fake.close()
