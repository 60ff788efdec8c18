"""`genios mode set`, `plan approve`, `engine status`, `engine stop` with a real engine process running."""
from __future__ import annotations

import json
import subprocess
import sys

import pytest

from engine.control.client import ControlClient
from engine.control.launch import engine_log, start_engine
from engine.run.lock import GliderLock
from tests.control.conftest import WAIT_S


def genios(*args, check=True):
    done = subprocess.run([sys.executable, "-m", "engine.cli", *args], capture_output=True, text=True, timeout=120)
    if check:
        assert done.returncode == 0, done.stderr
    return done


@pytest.mark.slow
def test_the_pilots_commands_go_through_the_running_engine(site, real_logs):
    site.write_config(mode="manual")
    cfg = ["--config", str(site.config)]
    status = json.loads(genios("engine", "status", *cfg, "--json").stdout)
    assert status["running"] is False

    pid = start_engine(site.config, site.state)
    try:
        status = json.loads(genios("engine", "status", *cfg, "--json").stdout)
        assert status["running"] is True and status["gliders"][0]["engine_pid"] == pid

        # The engine answers at once and says what it did.
        done = genios("mode", "set", "autonomous", *cfg)
        assert done.stdout == "unit_1033: mode manual -> autonomous\n"
        refused = genios("plan", "approve", *cfg, check=False)
        assert refused.returncode == 2
        assert refused.stderr == "genios plan: unit_1033: no plan to approve\n"
        genios("mode", "set", "manual", *cfg)

        watcher = ControlClient.connect(site.state, client="test")
        site.drop_log(real_logs[0])
        while True:     # the engine polls every second; in manual mode the plan waits for the pilot
            message = watcher.read(WAIT_S)
            assert message is not None, "no plan proposed"
            if message["type"] == "event" and message["event"]["what"] == "plan held":
                break
        watcher.close()
        plans = json.loads(genios("plan", "list", *cfg, "--json").stdout)
        assert plans[-1]["state"] == "proposed"
        approved = genios("plan", "approve", *cfg)
        plan_id = plans[-1]["id"]
        assert approved.stdout.splitlines()[0] == f"plan #{plan_id} approved; uploading it now"
        assert approved.stdout.splitlines()[1].startswith(f"plan #{plan_id} verified: in to-glider, read back")
        assert site.goto.read_text() == genios("plan", "show", *cfg).stdout.split("\n", 1)[1]

        stopped = genios("engine", "stop", *cfg)
        assert stopped.stdout == f"engine stopped (pid {pid})\n"
        assert not GliderLock(site.state, site.glider).is_held_elsewhere()
        assert json.loads(genios("engine", "status", *cfg, "--json").stdout)["running"] is False
        assert genios("engine", "stop", *cfg).stdout == f"no engine is running for {site.state}\n"
        assert "engine stopped cleanly" in engine_log(site.state).read_text()
        # With no engine, mode set writes the journal itself, as before.
        assert genios("mode", "set", "autonomous", *cfg).stdout == "unit_1033: mode manual -> autonomous\n"
    finally:
        genios("engine", "stop", *cfg, check=False)


@pytest.mark.slow
def test_engine_stop_without_a_socket_sends_sigterm_to_the_lock_holder(site):
    site.write_config(mode="autonomous")
    pid = start_engine(site.config, site.state)
    (site.state / "engine.sock").unlink()       # the socket gone (deleted by hand): the lock still says who
    try:
        stopped = genios("engine", "stop", "--config", str(site.config))
        assert stopped.stdout == f"engine stopped (pid {pid})\n"
        assert not GliderLock(site.state, site.glider).is_held_elsewhere()
        assert "engine stopped cleanly" in engine_log(site.state).read_text()
    finally:
        genios("engine", "stop", "--config", str(site.config), check=False)
