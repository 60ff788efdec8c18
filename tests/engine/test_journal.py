"""The journal is what makes restarts safe: these tests use a real SQLite file."""
from datetime import datetime, timedelta, timezone

import pytest

from engine.store import Journal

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
    plan = j.record_plan("usf-sam", s.id, created_at=T0, controller="genios", sha256="ab" * 32,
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
    kwargs = dict(created_at=T0, controller="genios", sha256="0" * 64, goto_text="x", state="proposed",
                  reason="r", target_index=0, predicted=None, details={})
    journal.record_plan("usf-sam", s.id, **kwargs)
    with pytest.raises(Exception):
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
        journal.record_plan("usf-sam", s.id, created_at=T0, controller="genios", sha256="0", goto_text="",
                            state="sent-ish", reason="", target_index=0, predicted=None, details={})


def test_log_file_bookkeeping(journal):
    journal.record_log_file("usf-sam", "a.log", "dev:ino", 2000, complete=True)
    assert journal.log_file_complete("usf-sam", "a.log", "dev:ino", 2000)
    assert not journal.log_file_complete("usf-sam", "a.log", "dev:ino", 2500)   # it grew
    assert not journal.log_file_complete("usf-sam", "a.log", "dev:other", 2000)  # replaced
