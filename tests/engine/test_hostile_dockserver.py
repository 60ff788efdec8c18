"""A dockserver folder that lies: files that are not files, claims from the future, garbage.

Each test stages the trouble for real (a named pipe made with os.mkfifo, a link to
/dev/zero, a lease.json written by hand) and checks what a pilot would notice: the
engine's cycle still completes (the surfacing is in the journal), the trouble is one
line naming the file, and the engine still stops when told.
"""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from datetime import datetime, timedelta, timezone
from pathlib import Path

from engine.config import load_config
from engine.health import health_path, read_health
from engine.journal import Journal
from engine.loop import Engine

ROOT = Path(__file__).resolve().parents[2]
WAIT_S = 60.0       # an upper bound for a few polls on a loaded machine; never a speed assertion


def wait_for(predicate, timeout_s: float = WAIT_S) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(0.1)
    return False


def health_error(site) -> str:
    health = read_health(health_path(site.state, site.glider)) or {}
    return health.get("error") or ""


def test_a_named_pipe_as_the_goto_file_is_one_line_and_sigterm_still_stops_the_engine(site, real_logs):
    site.write_config(mode="autonomous")
    site.drop_log(real_logs[0])
    os.mkfifo(site.goto)
    log = site.root / "engine.log"
    with open(log, "wb") as out:
        proc = subprocess.Popen([sys.executable, "-m", "engine.cli", "engine", "run", "--config", str(site.config)],
                                stdout=out, stderr=subprocess.STDOUT, cwd=ROOT)
    try:
        assert wait_for(lambda: "is a named pipe" in health_error(site)), log.read_text()[-2000:]
        assert health_error(site) == f"cannot read queued file {site.goto}: is a named pipe, not a regular file"
        journal = Journal(site.state / "journal.sqlite", readonly=True)
        assert len(journal.surfacings(site.glider)) == 1       # the cycle went on around the pipe
        journal.close()
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(timeout=WAIT_S) == 0
    finally:
        if proc.poll() is None:
            os.close(os.open(site.goto, os.O_WRONLY | os.O_NONBLOCK))   # free a worker blocked on the pipe
            proc.kill()
            proc.wait()
    text = log.read_text()
    assert "engine stopped cleanly" in text and "Traceback" not in text
    assert os.path.exists(site.goto) and not os.path.isfile(site.goto)   # left as it was
