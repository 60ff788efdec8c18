"""A journal row changed by hand (or by a disk) is DamagedRow naming the table, the row and the field.

A real journal is written through `Journal`, damaged with the sqlite3 module as a
hand would, and read back: each reader says which row is not what GENIoS wrote,
in one line, instead of a Python error from wherever the value was first used.
"""
import sqlite3
from datetime import datetime, timedelta, timezone

import pytest

from engine.journal.store import DamagedRow, Journal, JournalError

T0 = datetime(2023, 3, 10, 4, 0, tzinfo=timezone.utc)


@pytest.fixture
def path(tmp_path):
    """A journal with one surfacing, its plan, a flow estimate, an alert and a state value."""
    path = tmp_path / "journal.sqlite"
    j = Journal(path)
    s, _ = j.record_surfacing("usf-sam", T0, 31.4, -80.87, "a.log", {"dialogs": 1}, T0)
    j.record_plan("usf-sam", s.id, created_at=T0, planner="track", sha256="ab" * 32, goto_text="x",
                  state="proposed", reason="test", target_index=0, predicted=(31.3, -80.2, T0 + timedelta(hours=4)),
                  details={"waypoints": [[31.3, -80.2]]})
    j.record_flow_estimate("usf-sam", s.id, "glider", T0, 31.4, -80.87, 0.1, 0.05)
    j.record_alert("usf-sam", "fix", "fix", "raised", "open", "no fix", T0, {"why": "test"}, ["email"])
    j.set_state("usf-sam", "target_index", 0)
    j.close()
    return path


def damage(path, sql: str) -> Journal:
    db = sqlite3.connect(path)
    with db:
        db.execute(sql)
    db.close()
    return Journal(path, create=False, readonly=True)


@pytest.mark.parametrize("sql, read, what", [
    ("UPDATE surfacings SET data = '{not json'", lambda j: j.surfacings("usf-sam"),
     "surfacings row 1 is damaged (data is not the JSON GENIoS writes: Expecting property name enclosed in double "
     "quotes: line 1 column 2 (char 1))"),
    ("UPDATE surfacings SET data = '[1, 2]'", lambda j: j.last_surfacing("usf-sam"),
     "surfacings row 1 is damaged (data '[1, 2]' is not a JSON object)"),
    ("UPDATE surfacings SET data = '{\"u\": NaN}'", lambda j: j.surfacing(1),
     "surfacings row 1 is damaged (data is not the JSON GENIoS writes: NaN is not a number GENIoS writes)"),
    ("UPDATE surfacings SET fix_time = 'yesterday'", lambda j: j.surfacings("usf-sam"),
     "surfacings row 1 is damaged (fix_time 'yesterday' is not a UTC time)"),
    ("UPDATE surfacings SET recorded_at = '2023-03-10T04:00:00'", lambda j: j.surfacings("usf-sam"),
     "surfacings row 1 is damaged (recorded_at '2023-03-10T04:00:00' is not a UTC time)"),
    ("UPDATE surfacings SET lat = 9e999", lambda j: j.surfacings("usf-sam"),
     "surfacings row 1 is damaged (lat inf is not a finite number within ±90)"),
    ("UPDATE surfacings SET lon = 'west'", lambda j: j.surfacings("usf-sam"),
     "surfacings row 1 is damaged (lon 'west' is not a finite number within ±180)"),
    ("UPDATE surfacings SET predicted_lat = 91", lambda j: j.surfacings("usf-sam"),
     "surfacings row 1 is damaged (predicted_lat 91.0 is not a finite number within ±90)"),
    ("UPDATE plans SET details = '{oops'", lambda j: j.plans("usf-sam"),
     "plans row 1 is damaged (details is not the JSON GENIoS writes: Expecting property name enclosed in double "
     "quotes: line 1 column 2 (char 1))"),
    ("UPDATE plans SET details = '{\"waypoints\": [[1e999, 0]]}'", lambda j: j.last_plan("usf-sam"),
     "plans row 1 is damaged (details is not the JSON GENIoS writes: 1e999 is not a finite number)"),
    ("UPDATE plans SET created_at = 12", lambda j: j.plan(1),
     "plans row 1 is damaged (created_at '12' is not a UTC time)"),
    ("UPDATE plans SET predicted_time = 'soon'", lambda j: j.plan_for_surfacing(1),
     "plans row 1 is damaged (predicted_time 'soon' is not a UTC time)"),
    ("UPDATE plans SET state = 'lost'", lambda j: j.plans("usf-sam"),
     "plans row 1 is damaged (state 'lost' is not a plan state)"),
    ("UPDATE flow_estimates SET time = 'noon'", lambda j: j.flow_estimates("usf-sam"),
     "flow_estimates row 1 is damaged (time 'noon' is not a UTC time)"),
    ("UPDATE flow_estimates SET u_mps = -9e999", lambda j: j.flow_estimates("usf-sam", "glider"),
     "flow_estimates row 1 is damaged (u_mps -inf is not a finite number)"),
    ("UPDATE decisions SET time = 'x'", lambda j: j.decisions("usf-sam"),
     "decisions row 1 is damaged (time 'x' is not a UTC time)"),
    ("UPDATE alerts SET details = '[1'", lambda j: j.alerts(),
     "alerts row 1 is damaged (details is not the JSON GENIoS writes: Expecting ',' delimiter: line 1 column 3 "
     "(char 2))"),
    ("UPDATE alerts SET time = ''", lambda j: j.open_alerts("usf-sam"),
     "alerts row 1 is damaged (time '' is not a UTC time)"),
    ("UPDATE glider_state SET value = 'zero'", lambda j: j.get_state("usf-sam", "target_index"),
     "glider_state row usf-sam/target_index is damaged (value 'zero' is not the JSON GENIoS writes: Expecting "
     "value: line 1 column 1 (char 0))"),
])
def test_a_row_changed_by_hand_is_one_line_naming_the_table_row_and_field(path, sql, read, what):
    journal = damage(path, sql)
    with pytest.raises(DamagedRow) as err:
        read(journal)
    journal.close()
    assert str(err.value) == f"the journal {path}: {what}: restore the journal from a backup"
    assert isinstance(err.value, JournalError)          # every command's one-line journal error


def test_a_listing_may_leave_the_damaged_row_out_and_say_so(path):
    journal = Journal(path)
    s, _ = journal.record_surfacing("usf-sam", T0 + timedelta(hours=4), 31.41, -80.86, "b.log", {}, T0)
    journal.record_plan("usf-sam", s.id, created_at=T0, planner="track", sha256="cd" * 32, goto_text="y",
                        state="proposed", reason="second", target_index=0, predicted=None, details={})
    journal.close()
    journal = damage(path, "UPDATE plans SET details = 'x' WHERE id = 1")
    found = []
    assert [p.reason for p in journal.plans("usf-sam", damaged=found)] == ["second"]
    assert [(e.table, e.row_id) for e in found] == [("plans", 1)]
    with pytest.raises(DamagedRow):
        journal.plans("usf-sam")
    journal.close()


def test_rows_as_written_read_back_unchanged(path):
    journal = Journal(path, create=False, readonly=True)
    s = journal.last_surfacing("usf-sam")
    assert (s.fix_time, s.lat, s.lon, s.data, s.predicted_lat) == (T0, 31.4, -80.87, {"dialogs": 1}, None)
    p = journal.last_plan("usf-sam")
    assert (p.state, p.details, p.predicted_time) == ("proposed", {"waypoints": [[31.3, -80.2]]},
                                                      T0 + timedelta(hours=4))
    assert journal.alerts()[0]["details"] == {"why": "test"}
    assert journal.get_state("usf-sam", "target_index") == 0
    journal.close()
