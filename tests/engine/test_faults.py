"""Every input can be wrong: the engine notices, says so in one line, and never loses or sends the wrong thing.

Each test stages one fault for real (a journal locked by another connection, a full
filesystem, a second engine with its own state folder, a journal deleted under a
running engine, a glider clock a day ahead) and checks what a pilot would see: the
files in to-glider, the journal, `genios engine status`.
"""
from __future__ import annotations

import json
import os
import sqlite3
import subprocess
import sys
from datetime import datetime, timedelta, timezone
from pathlib import Path

import pytest
import yaml

import engine.journal.store
from engine.cli import main
from engine.commands.common import setup_logging
from engine.config import load_config
from engine.errors import StartupError
from engine.journal.store import Journal
from engine.run.loop import Engine
from tests.relive import relive_bytes, relive_name, shift_to_now


def run(*args) -> int:
    return main(list(args))


def status(site, capsys) -> dict:
    capsys.readouterr()
    run("engine", "status", "--config", str(site.config), "--json")
    return json.loads(capsys.readouterr().out)["gliders"][0]


def test_a_fix_a_day_in_the_future_never_becomes_the_latest_surfacing(site, real_logs, capsys):
    site.write_config(mode="autonomous")
    ahead = shift_to_now(datetime.now(timezone.utc) + timedelta(hours=24))   # the glider's clock a day ahead
    (site.logs / relive_name(real_logs[0].name, ahead)).write_bytes(relive_bytes(real_logs[0].read_bytes(), ahead))
    assert run("engine", "run", "--once", "--config", str(site.config)) == 0
    assert "in the future" in capsys.readouterr().err
    assert not site.goto.exists()

    site.drop_log(real_logs[1])                 # a real surfacing, now: it is planned and sent
    assert run("engine", "run", "--once", "--config", str(site.config)) == 0
    j = Journal(site.state / "journal.sqlite", readonly=True)
    future, real = sorted(j.surfacings("unit_1033"), key=lambda s: s.id)
    [plan] = j.plans("unit_1033")
    assert "in the future" in future.rejected and real.rejected is None
    assert plan.surfacing_id == real.id and plan.state == "verified"
    j.close()
    g = status(site, capsys)
    assert g["last_surfacing"]["lat"] == pytest.approx(real.lat)
    assert "in the future" in g["last_rejected_fix"]["why"]


def test_a_locked_journal_loses_no_surfacing(site, real_logs, capsys, monkeypatch):
    monkeypatch.setattr(engine.journal.store, "BUSY_TIMEOUT_S", 0.2)      # the engine's wait, shortened for the test
    site.write_config(mode="autonomous")
    engine_ = Engine(load_config(site.config)).open()
    try:
        holder = sqlite3.connect(site.state / "journal.sqlite", isolation_level=None)
        holder.execute("BEGIN IMMEDIATE")                             # a backup holding the write lock
        site.drop_log(real_logs[0])
        [report] = engine_.run_once()
        assert "locked" in report.error
        assert engine_.journal.surfacings("unit_1033") == []          # read, but not recorded...
        assert not site.goto.exists()
        g = status(site, capsys)                                      # readers still read, and are told
        assert g["outage"]["kind"] == "journal" and "locked" in g["health"]
        holder.execute("ROLLBACK")
        holder.close()
        [report] = engine_.run_once()                                 # ...so it is read again, and recorded
        assert report.error is None and len(report.new_surfacings) == 1 and report.uploads
        assert len(engine_.journal.surfacings("unit_1033")) == 1
    finally:
        engine_.close()


@pytest.fixture
def tiny_filesystem(tmp_path):
    """A real 1 MB filesystem (tmpfs, as root): the state folder lives here and fills up."""
    mount = tmp_path / "small"
    mount.mkdir()
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=1m", "tmpfs", str(mount)], capture_output=True)
    if done.returncode != 0:
        why = f"cannot mount a tmpfs here ({done.stderr.decode().strip() or 'not root?'})"
        if os.environ.get("CI") == "true":
            pytest.fail(why + " (CI runs as root and must)")
        pytest.skip(why)
    yield mount
    subprocess.run(["umount", "-l", str(mount)], check=False)


def test_a_full_state_folder_makes_the_glider_degraded_not_the_engine_dead(site, real_logs, tiny_filesystem, capfd):
    setup_logging()          # stderr as `genios engine run` writes it (the autouse fixture gives the logger back)
    site.state = tiny_filesystem / "state"
    site.write_config(mode="autonomous")
    engine_ = Engine(load_config(site.config)).open()
    try:
        filler = tiny_filesystem / "filler"
        with open(filler, "wb", buffering=0) as f:                    # fill the disk to the last block
            for block in (65536, 512):
                try:
                    while True:
                        f.write(b"\0" * block)
                except OSError:
                    pass
        site.drop_log(real_logs[0])
        for _ in range(3):
            [report] = engine_.run_once()                             # never raises, whatever fails
            assert report.error
        err = capfd.readouterr().err
        assert "Traceback" not in err
        assert len([line for line in err.splitlines() if "degraded" in line]) == 1   # said once
        assert not site.goto.exists()
        filler.unlink()                                               # space again
        [report] = engine_.run_once()
        assert report.error is None and report.uploads                # and nothing was lost
        assert "recovered after" in capfd.readouterr().err
    finally:
        engine_.close()


def _fill(filesystem: Path) -> Path:
    filler = filesystem / "filler"
    with open(filler, "wb", buffering=0) as f:                    # fill the disk to the last block
        for block in (65536, 512, 1):
            try:
                while True:
                    f.write(b"\0" * block)
            except OSError:
                pass
    return filler


def test_status_never_says_ok_while_a_full_state_disk_keeps_the_heartbeat_from_being_written(
        site, real_logs, tiny_filesystem):
    from engine.run.status import engine_status, stale_after_s

    site.state = tiny_filesystem / "state"
    site.write_config(mode="autonomous")
    config = load_config(site.config)
    engine_ = Engine(config).open()
    try:
        engine_.run_once()                                            # one good cycle: a heartbeat
        assert engine_status(config)["gliders"][0]["health"] == "ok"
        filler = _fill(tiny_filesystem)
        site.drop_log(real_logs[0])                                   # a surfacing the engine cannot record
        [report] = engine_.run_once()
        assert report.error
        later = datetime.now(timezone.utc) + timedelta(seconds=stale_after_s(config.poll_interval_s) + 1)
        health = engine_status(config, wall=later)["gliders"][0]["health"]
        assert health.startswith("stale: last heartbeat") and "cannot write its state folder" in health
        filler.unlink()
        [report] = engine_.run_once()
        assert report.error is None and report.new_surfacings         # nothing lost
        assert engine_status(config)["gliders"][0]["health"] == "ok"
    finally:
        engine_.close()


def test_two_engines_with_their_own_state_folders_never_both_upload(site, real_logs, tmp_path, capsys):
    site.write_config(mode="autonomous")
    site.drop_log(real_logs[0])
    first = Engine(load_config(site.config)).open()
    second = Engine(load_config(site.config, state_dir=tmp_path / "other-state")).open()
    try:
        [a] = first.run_once()
        assert a.uploads and a.error is None
        sent = site.goto.read_bytes()
        [b] = second.run_once()                     # the same glider, another state folder
        assert "held on the dockserver by another GENIoS engine" in b.error
        assert site.goto.read_bytes() == sent       # nothing overwritten
        assert [p.state for p in second.journal.plans("unit_1033")] == ["proposed"]   # never "verified"
        capsys.readouterr()
        run("engine", "status", "--config", str(site.config), "--state-dir", str(tmp_path / "other-state"), "--json")
        [g] = json.loads(capsys.readouterr().out)["gliders"]
        assert g["outage"]["kind"] == "conflict"
    finally:
        first.close()                               # a clean stop gives the glider up...
    try:
        site.goto.rename(site.goto.parent.parent / "archive" / "20991231T000000_goto_l10.ma")   # (sent)
        site.drop_log(real_logs[1])
        [b] = second.run_once()                     # ...and the other engine may take over
        assert b.error is None and b.uploads
    finally:
        second.close()


def test_a_goto_file_someone_else_put_in_to_glider_is_never_overwritten(site, real_logs):
    site.write_config(mode="autonomous")
    site.goto.write_text("behavior_name=goto_list\n# the pilot's own file\n")
    site.drop_log(real_logs[0])
    engine_ = Engine(load_config(site.config)).open()
    try:
        [report] = engine_.run_once()
        assert "did not write" in report.error
        assert site.goto.read_text().endswith("the pilot's own file\n")
        [plan] = engine_.journal.plans("unit_1033")
        assert plan.state == "proposed" and "GENIoS did not write" in engine_.journal.decisions(
            "unit_1033", "plan held")[-1]["reason"]
        site.goto.unlink()                          # the pilot takes it back
        [report] = engine_.run_once()
        assert report.error is None and report.uploads
    finally:
        engine_.close()


@pytest.mark.parametrize("how", ["deleted", "truncated"])
def test_a_journal_lost_under_a_running_engine_stops_uploads_and_the_next_start(site, real_logs, how):
    site.write_config(mode="autonomous")
    site.drop_log(real_logs[0])
    engine_ = Engine(load_config(site.config)).open()
    path = site.state / "journal.sqlite"
    try:
        [report] = engine_.run_once()
        assert report.uploads
        first = site.goto.read_bytes()
        if how == "deleted":
            for p in site.state.glob("journal.sqlite*"):
                p.unlink()
        else:
            os.truncate(path, 0)
        site.drop_log(real_logs[1])
        [report] = engine_.run_once()
        assert f"was {'removed' if how == 'deleted' else 'truncated'} while the engine ran" in report.error
        assert site.goto.read_bytes() == first       # nothing sent on a journal that is gone
    finally:
        engine_.close()
    with pytest.raises(StartupError, match="restore the journal from a backup, then remove"):
        Engine(load_config(site.config)).open()      # never silently replaced by an empty one
    assert site.goto.read_bytes() == first


@pytest.mark.parametrize("what, content, words", [
    ("corrupt", b"SQLite format 3\0" + b"\x13" * 4000, "damaged or not a database"),
    ("foreign", None, "not a GENIoS journal"),
    ("not sqlite", b"journal of the 2019 cruise\n", "not an SQLite file"),
])
def test_a_journal_that_is_not_ours_is_refused_by_every_command(site, what, content, words, capsys):
    site.write_config(mode="autonomous")
    path = site.state / "journal.sqlite"
    path.parent.mkdir(parents=True)
    if content is None:
        db = sqlite3.connect(path)
        db.execute("CREATE TABLE cruise (day TEXT)")
        db.commit()
        db.close()
    else:
        path.write_bytes(content)
    before = path.read_bytes()
    for args in (("engine", "run", "--once"), ("engine", "status"), ("plan", "list"), ("plan", "show"),
                 ("plan", "approve"), ("mode", "show"), ("mode", "set", "manual")):
        capsys.readouterr()
        code = run(*args, "--config", str(site.config))
        out = capsys.readouterr()
        assert code in (1, 2), args
        assert "Traceback" not in out.err + out.out
        assert words in out.err + out.out, (args, out)
    assert path.read_bytes() == before                # never replaced


def test_a_pilot_account_that_cannot_write_the_journal_still_reads_status(site, real_logs, tmp_path):
    # A real second user: the journal belongs to the engine's account, the pilot's may only read it.
    shared = Path(os.environ.get("TMPDIR", "/tmp")) / f"genios-ro-{os.getpid()}"
    shared.mkdir(mode=0o755)
    try:
        site.state = shared / "state"
        site.write_config(mode="autonomous")
        config = shared / "genios.yaml"
        config.write_text(site.config.read_text())
        site.drop_log(real_logs[0])
        assert run("engine", "run", "--once", "--config", str(config)) == 0
        for p in [shared, site.state, *site.state.rglob("*")]:
            p.chmod(0o755 if p.is_dir() else 0o644)
        done = subprocess.run(["setpriv", "--reuid=nobody", "--regid=nogroup", "--clear-groups",
                               sys.executable, "-m", "engine.cli", "engine", "status", "--config", str(config)],
                              capture_output=True, text=True, cwd=Path(__file__).resolve().parents[2])
        if "setpriv" in done.stderr and done.returncode == 127:
            pytest.skip("setpriv is not available")
        assert done.returncode == 0, done.stderr
        assert "Traceback" not in done.stderr
        assert "last plan: #1 verified" in done.stdout
    finally:
        subprocess.run(["rm", "-rf", str(shared)], check=False)


def test_a_config_that_sends_the_glider_where_it_may_not_go_refuses_to_start(site, capsys):
    site.write_config(mode="autonomous", mission={"type": "virtual_mooring", "target": [63.0, 2.75]})
    assert run("engine", "run", "--once", "--config", str(site.config)) == 2
    err = capsys.readouterr().err
    assert "gliders[0].mission.target: [63, 2.75] is outside safety.operating_area" in err
    assert not site.state.exists()
    data = yaml.safe_load(site.config.read_text())
    data["gliders"][0]["mission"]["target"] = [61.25, 2.75]
    data["gliders"][0]["safety"]["exclusion_areas"] = [[[61.2, 2.7], [61.3, 2.7], [61.3, 2.8], [61.2, 2.8]]]
    site.config.write_text(yaml.safe_dump(data))
    assert run("engine", "run", "--once", "--config", str(site.config)) == 2
    assert "is inside safety.exclusion_areas[0]" in capsys.readouterr().err
