"""`genios tui` in a real terminal (tmux), read back with capture-pane: the issue's acceptance run.

The simulated Gray's Reef mooring flies live (at a higher speed-up than `make run`'s so
surfacings come every few seconds); the engine is started by the first `genios tui`,
outlives its tmux session, and a second `genios tui` picks up where the first left off.
"""
from __future__ import annotations

import json
import shlex
import shutil
import subprocess
import sys
import time

import pytest
import yaml

from engine.control.client import ControlClient
from tests.tui.conftest import WAIT_S

ROOT = __import__("pathlib").Path(__file__).resolve().parents[2]
MOORING = ROOT / "config" / "sim-grays-reef-mooring.yaml"
pytestmark = pytest.mark.skipif(shutil.which("tmux") is None, reason="tmux is not installed (.ci/run installs it)")


def genios(*args, check=True):
    done = subprocess.run([sys.executable, "-m", "engine.cli", *args], capture_output=True, text=True, timeout=120,
                          cwd=ROOT)
    if check:
        assert done.returncode == 0, done.stderr
    return done


class Terminal:
    """One tmux session running one command, on a tmux server of the test's own (-L)."""

    def __init__(self, server: str, name: str, command: list[str], size: tuple[int, int]):
        self.server, self.name = server, name
        self.tmux("new-session", "-d", "-s", name, "-x", str(size[0]), "-y", str(size[1]),
                  f"cd {shlex.quote(str(ROOT))} && {shlex.join(command)}; echo EXITED $?; sleep 600")

    def tmux(self, *args) -> str:
        return subprocess.run(["tmux", "-L", self.server, *args], capture_output=True, text=True, check=True,
                              timeout=30).stdout

    def screen(self) -> str:
        return self.tmux("capture-pane", "-p", "-t", self.name)

    def keys(self, *keys: str) -> None:
        self.tmux("send-keys", "-t", self.name, *keys)

    def wait_for(self, condition, what: str, timeout_s: float = WAIT_S) -> str:
        # Another process's screen: there is nothing to wait on but looking at it again.
        deadline = time.monotonic() + timeout_s
        while True:
            text = self.screen()
            if condition(text):
                return text
            if time.monotonic() > deadline:
                raise AssertionError(f"timed out waiting for {what}; the screen:\n{text}")
            time.sleep(0.1)

    def kill(self) -> None:
        self.tmux("kill-session", "-t", self.name)


def next_event(client: ControlClient, what: str):
    while True:
        message = client.read(WAIT_S)
        assert message is not None, f"no {what} event from the engine"
        if message["type"] == "event" and message["event"]["what"] == what:
            return message["event"]


@pytest.mark.slow
def test_genios_tui_in_tmux_flies_the_simulated_mooring_and_outlives_its_terminal(tmp_path):
    data = yaml.safe_load(MOORING.read_text())
    data["simulation"]["speedup"] = 1200           # a surfacing every 13 s
    config = tmp_path / "mooring.yaml"
    config.write_text(yaml.safe_dump(data, sort_keys=False))
    state = tmp_path / "state"
    cfg = ["--config", str(config), "--state-dir", str(state)]
    server = f"genios-test-{tmp_path.name}"
    tui = [sys.executable, "-m", "engine.cli", "tui", *cfg]
    try:
        first = Terminal(server, "first", tui, (120, 40))
        text = first.wait_for(lambda s: "fix      31." in s and "#1 " in s, "live data in the panes")
        for title in ("Glider status", "Surfacing log", "Track", "Flow comparison"):
            assert f" {title} " in text
        assert "AUTONOMOUS" in text and "engine connected (sim 1200x)" in text and "@" in text

        # m then y: the engine switches, and says so to `genios engine status` too.
        first.keys("m")
        first.wait_for(lambda s: "Switch usf-sam from AUTONOMOUS to MANUAL?" in s, "the confirmation")
        first.keys("y")
        first.wait_for(lambda s: " MANUAL " in s and "engine: usf-sam: mode autonomous -> manual" in s,
                       "the badge after the engine's answer")
        status = json.loads(genios("engine", "status", *cfg, "--json").stdout)
        assert status["running"] is True and status["gliders"][0]["mode"] == "manual"

        # The terminal dies (an SSH session dropped): the engine flies on.
        first.kill()
        watcher = ControlClient.connect(state, client="test")
        event = next_event(watcher, "surfacing")
        assert event["glider"] == "usf-sam"
        watcher.close()
        status = json.loads(genios("engine", "status", *cfg, "--json").stdout)
        assert status["running"] is True and status["gliders"][0]["mode"] == "manual"

        # A new genios tui, in a small terminal, picks up where the last left off.
        second = Terminal(server, "second", tui, (80, 24))
        text = second.wait_for(lambda s: " MANUAL " in s and "fix      31." in s, "the same engine's state")
        assert "started the engine" not in text
        assert " Glider status " in text and " Surfacing log " in text and " Track " in text
        assert "Flow comparison" in text
        second.keys("q")
        second.wait_for(lambda s: "EXITED 0" in s, "the TUI quitting")
        assert json.loads(genios("engine", "status", *cfg, "--json").stdout)["running"] is True
    finally:
        genios("engine", "stop", *cfg, check=False)
        subprocess.run(["tmux", "-L", server, "kill-server"], capture_output=True)
    assert json.loads(genios("engine", "status", *cfg, "--json").stdout)["running"] is False


def test_outside_a_terminal_genios_tui_says_so_in_one_line(tmp_path):
    done = subprocess.run([sys.executable, "-m", "engine.cli", "tui", "--config", str(MOORING), "--state-dir",
                           str(tmp_path)], stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=60,
                          cwd=ROOT)
    assert done.returncode == 2 and done.stdout == ""
    assert done.stderr == ("genios tui: needs a terminal (run it in one; over SSH use ssh -t); `genios engine "
                           "status` prints the same facts as text\n")
    assert not (tmp_path / "engine.sock").exists()      # and no engine was started for nothing
