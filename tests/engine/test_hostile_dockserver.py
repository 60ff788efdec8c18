"""A dockserver folder that lies: files that are not files, leases from the future, garbage.

Each test stages the trouble for real (a named pipe made with os.mkfifo, a link to
/dev/zero, a lease.json written by hand) and checks what a pilot would notice: the
engine's cycle still completes (the surfacing is in the journal), the trouble is one
line naming the file, and the engine still stops when told.
"""
from __future__ import annotations

import json
import os
import signal
from pathlib import Path

import pytest

from engine.config import load_config
from engine.journal.heartbeat import heartbeat_path, read_heartbeat
from engine.journal.store import Journal
from engine.run.loop import Engine
from tests.engine_process import engine_process
from tests.waiting import WAIT_S, wait_for

def health_error(site) -> str:
    health = read_heartbeat(heartbeat_path(site.state, site.glider)) or {}
    return health.get("error") or ""


def test_a_named_pipe_as_the_goto_file_is_one_line_and_sigterm_still_stops_the_engine(site, real_logs):
    site.write_config(mode="autonomous")
    site.drop_log(real_logs[0])
    os.mkfifo(site.goto)
    log = site.root / "engine.log"
    proc = engine_process(site.config, log=log)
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


def lease_file(site) -> Path:
    return site.ds / site.glider / ".genios-staging" / "lease.json"


def a_lease(**fields) -> bytes:
    lease = {"engine_id": "another-engine", "host": "far-away", "pid": 4242, "state_dir": "/elsewhere",
             "heartbeat": "2099-01-01T00:00:00Z"}
    lease.update(fields)
    return json.dumps(lease).encode()


def warnings_about(caplog, words: str) -> list[str]:
    return [r.getMessage() for r in caplog.records if r.levelname == "WARNING" and words in r.getMessage()]


def test_a_lease_with_a_heartbeat_in_the_future_is_stale_said_once_and_taken_over(site, real_logs, caplog):
    site.write_config(mode="autonomous")
    site.drop_log(real_logs[0])
    lease_file(site).parent.mkdir()
    lease_file(site).write_bytes(a_lease())
    engine = Engine(load_config(site.config)).open()
    try:
        [report] = engine.run_once()
        assert report.error is None and report.uploads        # not "held by another engine, 0 s ago"
        [warning] = warnings_about(caplog, "in the future")
        assert warning.startswith(f"unit_1033: the lease {lease_file(site)} of host far-away (pid 4242) has its "
                                  "heartbeat 2099-01-01T00:00:00Z, ")
        assert warning.endswith("s in the future (a clock is wrong): taken as stale, taking the glider over")
        assert json.loads(lease_file(site).read_text())["engine_id"] == engine.journal.id
        lease_file(site).write_bytes(a_lease())                # the same lease again: no second warning
        engine.run_once()
        engine.run_once()
        assert len(warnings_about(caplog, "in the future")) == 1
    finally:
        engine.close()


@pytest.mark.parametrize("content, why", [
    (a_lease(heartbeat="yesterday"), "its heartbeat 'yesterday' is not a UTC time"),
    (a_lease(heartbeat="2025-01-26T07:21:55"), "its heartbeat '2025-01-26T07:21:55' is not a UTC time"),
    (b"\xff\xfe\x00 binary garbage", "not UTF-8 text"),
    (b"{not json", "not JSON: Expecting property name enclosed in double quotes: line 1 column 2 (char 1)"),
    (b"[" * 10000, "not JSON: maximum recursion depth exceeded"),
    (b'{"engine_id": "x"}', "no host field"),
    (b'["a", "list"]', "not an object with engine_id, host, pid, state_dir and heartbeat"),
    (a_lease(pid=1e999), "not an object with engine_id"),
])
def test_a_garbage_lease_is_one_line_naming_the_file_never_an_internal_error(site, real_logs, caplog, content, why):
    site.write_config(mode="autonomous")
    site.drop_log(real_logs[0])
    lease_file(site).parent.mkdir()
    lease_file(site).write_bytes(content)
    engine = Engine(load_config(site.config)).open()
    try:
        [report] = engine.run_once()
        assert report.error is None and report.uploads
        [warning] = warnings_about(caplog, str(lease_file(site)))
        assert warning.startswith(f"unit_1033: the lease {lease_file(site)} cannot be read ({why}")
        assert warning.endswith(": taking the glider over") and "\n" not in warning
        lease_file(site).write_bytes(content)
        [report] = engine.run_once()
        assert report.error is None
        assert len(warnings_about(caplog, str(lease_file(site)))) == 1      # said once, not every cycle
    finally:
        engine.close()
