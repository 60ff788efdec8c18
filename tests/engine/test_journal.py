"""The journal is what makes restarts safe: these tests use a real SQLite file."""
import sqlite3
from datetime import datetime, timedelta, timezone

import pytest

from engine.journal.store import Journal

T0 = datetime(2023, 3, 10, 4, 0, tzinfo=timezone.utc)


@pytest.fixture
def journal(tmp_path):
    j = Journal(tmp_path / "journal.sqlite")
    yield j
    j.close()


def test_same_fix_is_one_surfacing_even_with_a_drifting_fix_time(journal):
    first, new = journal.record_surfacing("usf-sam", T0, 31.4, -80.87, "a.log", {"dialogs": 1}, T0)
    again, new_again = journal.record_surfacing(
        "usf-sam", T0 + timedelta(seconds=0.6), 31.4, -80.87, "b.log", {"dialogs": 3}, T0)
    assert new and not new_again
    assert again.id == first.id
    assert again.data == {"dialogs": 3}          # later dialogs refresh what we know
    assert again.log_file == "a.log"              # but not where it was first seen


def test_another_fix_or_glider_is_another_surfacing(journal):
    a, _ = journal.record_surfacing("usf-sam", T0, 31.4, -80.87, "a.log", {}, T0)
    b, new_b = journal.record_surfacing("usf-sam", T0 + timedelta(hours=4), 31.41, -80.86, "c.log", {}, T0)
    c, new_c = journal.record_surfacing("other", T0, 31.4, -80.87, "a.log", {}, T0)
    assert new_b and new_c and len({a.id, b.id, c.id}) == 3
    assert [s.id for s in journal.surfacings("usf-sam")] == [a.id, b.id]
    assert journal.last_surfacing("usf-sam").id == b.id


def test_rows_survive_reopening(tmp_path):
    path = tmp_path / "journal.sqlite"
    j = Journal(path)
    s, _ = j.record_surfacing("usf-sam", T0, 31.4, -80.87, "a.log", {}, T0)
    plan = j.record_plan("usf-sam", s.id, created_at=T0, planner="track", sha256="ab" * 32,
                         goto_text="x", state="proposed", reason="test", target_index=0,
                         predicted=(31.3, -80.2, T0 + timedelta(hours=4)), details={"waypoints": [[31.3, -80.2]]})
    j.set_plan_state(plan.id, "verified", "read back", T0)
    j.set_mode("usf-sam", "autonomous", T0, by="test")
    j.close()
    j = Journal(path)
    assert j.plan(plan.id).state == "verified"
    assert j.plan(plan.id).predicted_time == T0 + timedelta(hours=4)
    assert j.plan_for_surfacing(s.id).id == plan.id
    assert j.mode("usf-sam") == "autonomous"
    kinds = [d["kind"] for d in j.decisions("usf-sam")]
    assert kinds == ["plan proposed", "plan verified", "mode"]
    j.close()


def test_one_plan_per_surfacing(journal):
    s, _ = journal.record_surfacing("usf-sam", T0, 31.4, -80.87, "a.log", {}, T0)
    kwargs = dict(created_at=T0, planner="track", sha256="0" * 64, goto_text="x", state="proposed",
                  reason="r", target_index=0, predicted=None, details={})
    journal.record_plan("usf-sam", s.id, **kwargs)
    with pytest.raises(sqlite3.IntegrityError, match="UNIQUE constraint failed: plans.surfacing_id"):
        journal.record_plan("usf-sam", s.id, **kwargs)
    assert len(journal.plans("usf-sam")) == 1


def test_mode_changes_are_audited_and_validated(journal):
    assert journal.mode("usf-sam") is None
    assert journal.set_mode("usf-sam", "manual", T0, by="config")
    assert not journal.set_mode("usf-sam", "manual", T0, by="pilot")  # no-op, no audit row
    assert journal.set_mode("usf-sam", "dry_run", T0, by="pilot alice", reason="model run failed")
    modes = journal.decisions("usf-sam", "mode")
    assert [d["reason"] for d in modes][-1] == "model run failed"
    with pytest.raises(ValueError, match="unknown mode"):
        journal.set_mode("usf-sam", "yolo", T0, by="pilot")


def test_unknown_plan_state_is_refused(journal):
    s, _ = journal.record_surfacing("usf-sam", T0, 31.4, -80.87, "a.log", {}, T0)
    with pytest.raises(ValueError):
        journal.record_plan("usf-sam", s.id, created_at=T0, planner="track", sha256="0", goto_text="",
                            state="sent-ish", reason="", target_index=0, predicted=None, details={})


def test_log_file_bookkeeping(journal):
    journal.record_log_file("usf-sam", "a.log", "dev:ino", 2000, complete=True)
    assert journal.log_file_complete("usf-sam", "a.log", "dev:ino", 2000)
    assert not journal.log_file_complete("usf-sam", "a.log", "dev:ino", 2500)   # it grew
    assert not journal.log_file_complete("usf-sam", "a.log", "dev:other", 2000)  # replaced


def _plan(journal, state="proposed"):
    s, _ = journal.record_surfacing("usf-sam", T0, 31.4, -80.87, "a.log", {}, T0)
    return journal.record_plan("usf-sam", s.id, created_at=T0, planner="track", sha256="0" * 64,
                               goto_text="x", state=state, reason="r", target_index=0, predicted=None, details={})


@pytest.mark.parametrize("path", [
    ("proposed", "uploading", "verified", "delivered"),
    ("proposed", "approved", "uploading", "verified", "withdrawn"),
    ("proposed", "uploading", "withheld"),
    ("proposed", "superseded"),
])
def test_a_plan_moves_along_its_allowed_path(journal, path):
    plan = _plan(journal)
    for state in path[1:]:
        plan = journal.set_plan_state(plan.id, state, "next", T0)
    assert plan.state == path[-1]


@pytest.mark.parametrize("path, bad", [
    (("proposed", "uploading", "verified"), "proposed"),     # verified never back to proposed
    (("proposed", "uploading", "verified"), "uploading"),    # nor uploaded again
    (("proposed", "superseded"), "uploading"),               # an outdated plan never leaves
    (("proposed", "uploading", "withheld"), "verified"),
    (("proposed", "uploading", "verified", "delivered"), "withdrawn"),
])
def test_a_plan_never_goes_back(journal, path, bad):
    plan = _plan(journal)
    for state in path[1:]:
        plan = journal.set_plan_state(plan.id, state, "next", T0)
    with pytest.raises(ValueError, match=f"cannot go from {path[-1]} to {bad}"):
        journal.set_plan_state(plan.id, bad, "wrong", T0)
    assert journal.plan(plan.id).state == path[-1]           # and nothing was written
    assert journal.decisions("usf-sam")[-1]["reason"] != "wrong"


def test_a_new_plan_starts_proposed_or_refused(journal):
    with pytest.raises(ValueError):
        _plan(journal, state="verified")


def test_a_fix_seven_seconds_from_another_is_another_surfacing(journal):
    # Same position, 7 s apart: the parser calls these two fixes (5 s tolerance), so must the journal.
    a, _ = journal.record_surfacing("usf-sam", T0, 31.4, -80.87, "a.log", {}, T0)
    b, new = journal.record_surfacing("usf-sam", T0 + timedelta(seconds=7), 31.4, -80.87, "a.log", {}, T0)
    assert new and a.id != b.id


def test_the_same_fix_across_the_antimeridian_is_one_surfacing(journal):
    a, _ = journal.record_surfacing("usf-sam", T0, -16.5, 179.9999996, "a.log", {}, T0)
    b, new = journal.record_surfacing("usf-sam", T0 + timedelta(seconds=1), -16.5, -179.9999996, "b.log", {}, T0)
    assert not new and a.id == b.id


def test_journal_and_parser_agree_on_what_is_the_same_surfacing(tmp_path):
    from hypothesis import given, settings, strategies as st

    from engine.slocum.dialog import same_fix
    from engine.slocum.surfacing import Surfacing

    j = Journal(tmp_path / "journal.sqlite")
    examples = iter(range(10 ** 6))

    @settings(max_examples=200)
    @given(dt=st.floats(-8, 8), dlat=st.sampled_from([0.0, 5e-7, 2e-6]), dlon=st.sampled_from([0.0, 5e-7, 2e-6]),
           lon=st.sampled_from([-80.87, 179.9999999, -179.9999999]))
    def check(dt, dlat, dlon, lon):
        glider = f"g{next(examples)}"       # a fresh glider per example, one journal
        lon2 = ((lon + dlon + 180.0) % 360.0) - 180.0
        first = Surfacing(glider, T0, 31.4, lon, "a.log")
        second = Surfacing(glider, T0 + timedelta(seconds=dt), 31.4 + dlat, lon2, "a.log")
        j.record_surfacing(glider, first.fix_time, first.lat, first.lon, "a.log", {}, T0)
        _, new = j.record_surfacing(glider, second.fix_time, second.lat, second.lon, "a.log", {}, T0)
        assert new == (not same_fix(first, second))

    try:
        check()
    finally:
        j.close()


def test_a_journal_whose_creation_was_cut_short_is_made_again(tmp_path):
    # Killed between SQLite writing the file's header and the schema: an empty database, nothing in it.
    import sqlite3

    path = tmp_path / "journal.sqlite"
    db = sqlite3.connect(path)
    db.execute("PRAGMA journal_mode=WAL")
    db.close()
    assert path.read_bytes()[:16] == b"SQLite format 3\0"
    j = Journal(path)
    assert j.surfacings("usf-sam") == [] and j.id
    j.close()


def test_an_empty_database_where_a_journal_was_is_refused(tmp_path):
    import sqlite3

    from engine.journal.store import JournalError

    path = tmp_path / "journal.sqlite"
    Journal(path).close()                       # this folder held a journal...
    path.unlink()
    for p in tmp_path.glob("journal.sqlite-*"):
        p.unlink()
    db = sqlite3.connect(path)                  # ...and now holds an empty database
    db.execute("PRAGMA journal_mode=WAL")
    db.close()
    with pytest.raises(JournalError, match="not a GENIoS journal"):
        Journal(path)
