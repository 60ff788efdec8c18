"""Every write the engine acts on is in the journal for every other process, whatever else opens it.

The engine runs as its own process, flying a simulated glider live. Beside it, as a pilot's
machine does, other processes open and close the journal: the watchdog (read-write, as
`config/genios-watchdog.timer` runs it), `engine status`, `report`, the TUI's link (which
makes the engine itself open the journal for a snapshot) and a plain SQLite reader. After
every upload the engine's log claims, a fresh process that shares no code with the engine
reads the journal file and must find that plan verified; after a SIGKILL too, and the next
engine must know its own upload.

What broke it (issue 20): closing any descriptor on the journal file in the engine's process
dropped SQLite's POSIX locks, and the next process to close a read-write connection deleted
the WAL under the running engine, whose later writes went into the deleted file.
"""
from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from tests.tests_paths import REPO_ROOT
from tests.engine_process import engine_process

MOORING = REPO_ROOT / "config" / "sim-grays-reef-mooring.yaml"
UPLOADED = re.compile(r"plan (\d+) uploaded and verified")
PLANS_WANTED = 3
DEADLINE_S = 90.0

# The outside reader: plain sqlite3, read-only, in a process of its own (no engine code).
OUTSIDE_READER = """
import json, sqlite3, sys
db = sqlite3.connect(f"file:{sys.argv[1]}?mode=ro", uri=True)
print(json.dumps(dict(db.execute("SELECT id, state FROM plans").fetchall())))
db.close()
"""
# A plain read-write reader, as `sqlite3 journal.sqlite 'select ...'` is: its close checkpoints
# and deletes the WAL whenever it believes it is the last connection.
PLAIN_READER = """
import sqlite3, sys
db = sqlite3.connect(sys.argv[1])
db.execute("SELECT count(*) FROM plans").fetchone()
db.close()
"""
# The TUI's link: attach, take one snapshot (the engine opens the journal to build it), leave.
TUI_LINK = """
import sys, threading
from genios_tui.link import EngineLink
got = threading.Event()
link = EngineLink(sys.argv[1], lambda m: got.set() if type(m).__name__ == "SnapshotArrived" else None)
threading.Thread(target=link.run, daemon=True).start()
got.wait(10)
link.close()
"""


def _config(tmp_path: Path) -> Path:
    """The shipped mooring, flown fast on a uniform ocean (no demo ADCIRC file to write)."""
    data = yaml.safe_load(MOORING.read_text())
    flow = {"type": "uniform", "speed_mps": 0.1, "toward_deg": 30}
    data.update(state_dir=str(tmp_path / "state"), poll_interval_s=1)
    glider = data["gliders"][0]
    glider["flow"] = flow
    glider["safety"].pop("max_forecast_age_h", None)
    data["simulation"]["speedup"] = 2400          # a surfacing every 6 s
    data["simulation"]["gliders"][0]["flow"] = flow
    path = tmp_path / "mooring-fast.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def _python(code: str, *args: str, timeout: float = 60) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, timeout=timeout,
                          cwd=REPO_ROOT)


def _genios(*args: str, timeout: float = 120) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "engine.cli", *args], capture_output=True, text=True,
                          timeout=timeout, cwd=REPO_ROOT)


def _outside_view(journal: Path) -> dict[int, str]:
    import json

    done = _python(OUTSIDE_READER, str(journal))
    assert done.returncode == 0, done.stderr
    return {int(k): v for k, v in json.loads(done.stdout).items()}


def _engine_holds_a_lock(pid: int, journal: Path) -> bool:
    st = journal.stat()
    where = f"{os.major(st.st_dev):02x}:{os.minor(st.st_dev):02x}:{st.st_ino}"
    for line in Path("/proc/locks").read_text().splitlines():
        fields = line.split()
        if len(fields) >= 6 and fields[4] == str(pid) and fields[5] == where:
            return True
    return False


@pytest.mark.slow
def test_every_upload_the_engine_claims_is_in_the_journal_for_everyone_else(tmp_path):
    config = _config(tmp_path)
    cfg = ["--config", str(config)]
    state = tmp_path / "state"
    journal = state / "journal.sqlite"
    log_path = tmp_path / "engine.log"
    engine = engine_process(config, log=log_path)
    disturbers = [
        lambda: _genios("engine", "watchdog", *cfg),
        lambda: _python(PLAIN_READER, str(journal)),
        lambda: _genios("engine", "status", "--json", *cfg),
        lambda: _python(TUI_LINK, str(state)),
        lambda: _python(PLAIN_READER, str(journal)),
    ]
    checked: dict[int, str] = {}
    try:
        started = time.monotonic()
        turn = 0
        while len(checked) < PLANS_WANTED:
            assert time.monotonic() - started < DEADLINE_S, f"only {len(checked)} uploads in {DEADLINE_S:g} s"
            assert engine.poll() is None, log_path.read_text()[-2000:]
            disturbers[turn % len(disturbers)]()
            turn += 1
            claimed = [int(n) for n in UPLOADED.findall(log_path.read_text())]
            if not claimed or not journal.exists():
                continue
            seen = _outside_view(journal)
            for plan_id in claimed:
                if plan_id not in checked:
                    # verified when claimed; by now perhaps delivered, withdrawn or superseded: never less
                    assert seen.get(plan_id) in ("verified", "delivered", "withdrawn", "superseded"), \
                        f"the engine said plan {plan_id} was uploaded and verified; another process reads {seen}"
                    checked[plan_id] = seen[plan_id]
        report = _genios("report", *cfg, "--out", str(tmp_path / "report"))
        assert report.returncode == 0, report.stderr
        if Path("/proc/locks").exists():
            assert _engine_holds_a_lock(engine.pid, journal), "the running engine holds no lock on its journal"
        assert not any(link.endswith("(deleted)") for link in
                       (os.readlink(f"/proc/{engine.pid}/fd/{fd}") for fd in os.listdir(f"/proc/{engine.pid}/fd"))
                       if "journal" in link)
    finally:
        engine.send_signal(signal.SIGKILL)
        engine.wait(30)
    claimed = [int(n) for n in UPLOADED.findall(log_path.read_text())]
    after = _outside_view(journal)
    assert all(after.get(p) in ("verified", "delivered", "withdrawn", "superseded") for p in claimed), (claimed, after)
    # The next engine knows every file it wrote: nothing in to-glider is "a goto file GENIoS did not write".
    again = _genios("engine", "run", "--once", *cfg)
    assert "did not write" not in again.stderr, again.stderr


# --- the engine notices when something in its own process broke SQLite's locks ----------------

def _engine(site):
    from engine.config import load_config
    from engine.run.loop import Engine

    return Engine(load_config(site.config)).open()


@pytest.mark.skipif(not Path("/proc/locks").exists(), reason="Linux tells a process's locks in /proc/locks")
def test_a_descriptor_closed_outside_sqlite_stops_uploads_until_a_restart(site, real_logs):
    site.write_config(mode="autonomous")
    site.drop_log(real_logs[0])
    engine = _engine(site)
    try:
        open(site.state / "journal.sqlite", "rb").close()     # e.g. a header check: every lock of ours is gone
        [report] = engine.run_once()
        assert "holds no lock on the journal" in report.error and "restart the engine" in report.error
        assert not site.goto.exists()
    finally:
        engine.close()
    engine = _engine(site)      # a restart takes the locks again, and nothing was lost
    try:
        [report] = engine.run_once()
        assert report.error is None and [p.id for p in report.uploads] == [1]
        assert site.goto.exists()
    finally:
        engine.close()


@pytest.mark.skipif(not Path("/proc/self/fd").exists(), reason="Linux tells a process's open files in /proc")
def test_a_write_ahead_log_deleted_under_the_engine_is_told_and_never_acted_on(site, real_logs):
    site.write_config(mode="autonomous")
    site.drop_log(real_logs[0])
    engine = _engine(site)
    journal = site.state / "journal.sqlite"
    try:
        open(journal, "rb").close()
        done = _python(PLAIN_READER, str(journal))        # another process closes last: it deletes the WAL
        assert done.returncode == 0, done.stderr
        assert not Path(f"{journal}-wal").exists()
        [report] = engine.run_once()
        assert "deleted write-ahead log" in report.error
        assert not site.goto.exists()
    finally:
        engine.close()
    assert (site.state / "JOURNAL-LOST.txt").exists()      # the next start refuses until a pilot has looked
