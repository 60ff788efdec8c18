"""Start an engine in the background for a state folder: what `genios tui` does when none runs.

The engine is a process of its own, in a session of its own (`start_new_session`), with
no terminal: closing the TUI, the terminal or the SSH session (SIGHUP to the terminal's
session) leaves it flying. Its log goes to `<state_dir>/engine.log`, appended.
"""
from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

from engine.control.server import socket_answers
from engine.control.protocol import socket_path
from engine.errors import StartupError

LOG_NAME = "engine.log"
START_WAIT_S = 60.0     # opening the journal and the flow fields; a first start on a slow disk


def engine_log(state_dir: Path | str) -> Path:
    return Path(state_dir) / LOG_NAME


def start_engine(config_path: Path | str, state_dir: Path | str) -> int:
    """Start `genios engine run` detached and wait until its socket answers; returns its pid.

    StartupError (one line: the engine's own last words, and where its log is) when it
    exits instead, or does not answer within START_WAIT_S.
    """
    state_dir = Path(state_dir)
    state_dir.mkdir(parents=True, exist_ok=True)
    log_path = engine_log(state_dir)
    command = [sys.executable, "-m", "engine.cli", "engine", "run", "--config", str(Path(config_path).resolve()),
               "--state-dir", str(state_dir.resolve())]
    with open(log_path, "ab") as log:
        start = log.tell()
        process = subprocess.Popen(command, stdin=subprocess.DEVNULL, stdout=log, stderr=log, close_fds=True,
                                   start_new_session=True, cwd=str(state_dir), env=_env())
    path = socket_path(state_dir)
    deadline = time.monotonic() + START_WAIT_S
    while not socket_answers(path):
        if process.poll() is not None:
            raise StartupError(f"the engine did not start: {_last_words(log_path, start)} (log: {log_path})")
        if time.monotonic() > deadline:
            raise StartupError(f"the engine (pid {process.pid}) did not open {path} within {START_WAIT_S:g} s "
                               f"(log: {log_path})")
        time.sleep(0.05)    # another process's socket appearing: nothing to wait on but the file
    return process.pid


def _env() -> dict:
    env = dict(os.environ)
    # The engine must import this very checkout, wherever it is started from.
    root = str(Path(__file__).resolve().parents[2])
    env["PYTHONPATH"] = root + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    return env


def _last_words(log_path: Path, start: int) -> str:
    try:
        with open(log_path, "rb") as f:
            f.seek(start)
            lines = [ln.strip() for ln in f.read().decode("utf-8", "replace").splitlines() if ln.strip()]
    except OSError:
        lines = []
    return lines[-1] if lines else "it exited without a word"
