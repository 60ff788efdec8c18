"""Kill the engine anywhere and start it again: no surfacing lost, no plan uploaded twice."""
from __future__ import annotations

import collections
import json
import os
import signal
from datetime import datetime, timezone

import pytest

from engine.config import load_config
from engine.dockserver.local import LocalDockserver
from engine.run.loop import Engine
from engine.run.cycle import GliderCycle
from engine.journal.store import Journal, JournalError
from tests.engine_process import engine_process
from tests.in_process import genios
from tests.waiting import wait_for


class Crash(BaseException):
    """The process dies here (BaseException: nothing in the engine may swallow it)."""


class CountingDockserver(LocalDockserver):
    uploads: collections.Counter = collections.Counter()

    def upload_to_glider(self, name, data):
        digest = super().upload_to_glider(name, data)
        CountingDockserver.uploads[digest] += 1
        return digest


def engine_for(site):
    config = load_config(site.config)
    return Engine(config, dockserver_for=lambda g: CountingDockserver(g.dockserver.path, g.name)).open()


def crash_once(monkeypatch, target, name, *, after: bool):
    original = getattr(target, name)
    fired = []

    def wrapper(*args, **kwargs):
        if not fired:
            fired.append(True)
            if after:
                original(*args, **kwargs)
            raise Crash(name)
        return original(*args, **kwargs)

    monkeypatch.setattr(target, name, wrapper)


CRASH_POINTS = {
    "before planning": (GliderCycle, "_plan_latest", False),
    "plan recorded, not uploaded": (Journal, "record_plan", True),
    "intent written, upload not started": (CountingDockserver, "upload_to_glider", False),
    "uploaded, not yet verified": (CountingDockserver, "upload_to_glider", True),
    "verified, delivery not checked": (GliderCycle, "_confirm_delivery", False),
}


@pytest.mark.parametrize("point", list(CRASH_POINTS))
def test_crash_at_every_step_of_the_cycle(site, real_logs, monkeypatch, point):
    CountingDockserver.uploads.clear()
    site.write_config(mode="autonomous")
    site.drop_log(real_logs[0])
    target, name, after = CRASH_POINTS[point]
    crash_once(monkeypatch, target, name, after=after)

    engine = engine_for(site)
    with pytest.raises(Crash):
        engine.run_once()
    engine.close()                      # the process is gone; the kernel frees its locks

    for _ in range(2):                  # restart, then one more cycle for good measure
        engine = engine_for(site)
        engine.run_once()
        engine.close()

    j = Journal(site.state / "journal.sqlite")
    [surfacing] = j.surfacings("unit_1033")
    [plan] = j.plans("unit_1033")
    assert plan.surfacing_id == surfacing.id
    assert plan.state == "verified"
    assert site.goto.read_text() == plan.goto_text
    assert CountingDockserver.uploads[plan.sha256] == 1      # sent exactly once
    j.close()


def _states(site):
    path = site.state / "journal.sqlite"
    if not path.exists():
        return []
    try:
        j = Journal(path, readonly=True)
    except JournalError:      # being created this very moment
        return []
    try:
        return [p.state for p in j.plans("unit_1033")]
    finally:
        j.close()


def test_sigkill_of_the_running_engine(site, real_logs):
    site.write_config(mode="autonomous")
    site.drop_log(real_logs[0])
    proc = engine_process(site.config)
    try:
        assert wait_for(lambda: _states(site) == ["verified"]), proc.stderr.read() if proc.poll() else "timeout"
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    first = site.goto.read_text()

    # The glider surfaced again while the engine was dead: the restart catches up.
    site.drop_log(real_logs[1])
    assert genios("engine", "run", "--once", "--config", str(site.config)).returncode == 0
    j = Journal(site.state / "journal.sqlite")
    assert len(j.surfacings("unit_1033")) == 2
    plans = j.plans("unit_1033")
    assert [p.state for p in plans] == ["superseded", "verified"]
    assert plans[0].goto_text == first and site.goto.read_text() == plans[1].goto_text
    uploads = collections.Counter(d["plan_id"] for d in j.decisions("unit_1033", "plan uploading"))
    assert uploads == {plans[0].id: 1, plans[1].id: 1}
    j.close()


def _journal_now(site) -> tuple[int, list[str]]:
    """(surfacings, plan states) as another process reads the journal at this moment."""
    path = site.state / "journal.sqlite"
    if not path.exists():
        return 0, []
    try:
        j = Journal(path, readonly=True)
    except JournalError:      # being created this very moment
        return 0, []
    try:
        return len(j.surfacings("unit_1033")), [p.state for p in j.plans("unit_1033")]
    finally:
        j.close()


# Where a real SIGKILL lands, chosen by what the journal shows (the first moment it shows it): the
# engine's process is killed mid-run, wherever it is in its cycle then, and the test records where.
KILL_AFTER = {
    "the journal opened": lambda n, states: True,
    "the first surfacing journaled": lambda n, states: n >= 1,
    "the first plan proposed": lambda n, states: len(states) >= 1,
    "the first plan verified": lambda n, states: states[:1] == ["verified"],
    "the second surfacing journaled": lambda n, states: n >= 2,
}


@pytest.mark.parametrize("moment", list(KILL_AFTER))
def test_sigkill_at_arbitrary_moments(site, real_logs, moment):
    site.write_config(mode="autonomous")
    site.drop_log(real_logs[0])
    site.drop_log(real_logs[1])
    proc = engine_process(site.config)
    reached = KILL_AFTER[moment]
    journal = site.state / "journal.sqlite"
    try:
        assert wait_for(lambda: journal.exists() and reached(*_journal_now(site)) or proc.poll() is not None), \
            f"the engine never reached {moment}"
        assert proc.poll() is None, f"the engine ended before {moment}: {proc.stderr.read()}"
    finally:
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait()
    landed = _journal_now(site)
    # the kill landed after the engine started, at or past the moment chosen (never before it)
    assert proc.returncode == -signal.SIGKILL
    assert journal.exists() and reached(*landed), f"the kill landed at {landed}, before {moment}"
    done = genios("engine", "run", "--once", "--config", str(site.config))     # the restart
    assert done.returncode == 0, done.stderr
    j = Journal(site.state / "journal.sqlite")
    surfacings = j.surfacings("unit_1033")
    assert len(surfacings) == 2                             # none lost, none doubled
    plans = j.plans("unit_1033")
    assert len({p.surfacing_id for p in plans}) == len(plans)  # at most one plan per surfacing
    assert plans[-1].surfacing_id == surfacings[-1].id and plans[-1].state == "verified"
    assert site.goto.read_text() == plans[-1].goto_text
    verified = collections.Counter(d["plan_id"] for d in j.decisions("unit_1033", "plan verified"))
    assert all(n == 1 for n in verified.values())
    j.close()


def _status(site) -> dict:
    done = genios("engine", "status", "--json", "--config", str(site.config))
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)["gliders"][0]


def test_status_of_a_running_engine_and_a_clean_sigterm(site, real_logs):
    site.write_config(mode="autonomous")
    site.drop_log(real_logs[0])
    proc = engine_process(site.config)
    try:
        assert wait_for(lambda: _states(site) == ["verified"])
        status = _status(site)
        assert status["engine_running"] is True and status["engine_pid"] == proc.pid
        assert status["health"] == "ok"
        assert status["last_plan"]["state"] == "verified"
        # A second engine for the same glider is refused while this one runs.
        second = genios("engine", "run", "--once", "--config", str(site.config))
        assert second.returncode == 2 and f"pid {proc.pid}" in second.stderr
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(timeout=15) == 0
    finally:
        if proc.poll() is None:
            proc.kill()
    assert "engine stopped cleanly" in proc.stderr.read()
    assert _status(site)["engine_running"] is False


class SentBeforeReadBack(LocalDockserver):
    """The dockserver's zmodem takes the file in the instant between rename and read-back."""

    def upload_to_glider(self, name, data):
        from engine.dockserver.base import UploadVerifyError

        super().upload_to_glider(name, data)
        to_glider = self.glider_dir / "to-glider" / name
        sent = datetime.now(timezone.utc)   # the dockserver stamps what it sent with its (UTC) clock
        to_glider.rename(self.glider_dir / "archive" / f"{sent:%Y%m%dT%H%M%S}_{name}")
        CountingDockserver.uploads["sent early"] += 1
        raise UploadVerifyError(f"{to_glider}: gone before it could be read back (look in archive/)")


def test_a_file_sent_before_its_read_back_is_found_delivered_not_uploaded_again(site, real_logs):
    CountingDockserver.uploads.clear()
    site.write_config(mode="autonomous")
    site.drop_log(real_logs[0])
    config = load_config(site.config)
    engine = Engine(config, dockserver_for=lambda g: SentBeforeReadBack(g.dockserver.path, g.name)).open()
    [report] = engine.run_once()
    assert "read back" in report.error
    engine.close()
    engine = engine_for(site)
    engine.run_once()
    engine.close()
    j = Journal(site.state / "journal.sqlite")
    [plan] = j.plans("unit_1033")
    assert plan.state == "delivered" and "archive" in plan.reason
    assert sum(CountingDockserver.uploads.values()) == 1       # never uploaded a second time
    assert not site.goto.exists()
    j.close()
