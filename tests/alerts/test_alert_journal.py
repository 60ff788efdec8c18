"""Alerts in the journal: a schema-2 journal migrates forward, open alerts are the newest message of each trouble."""
from __future__ import annotations

import sqlite3
from datetime import datetime, timedelta, timezone

from engine.journal.store import SCHEMA_VERSION, Journal

T = datetime(2023, 3, 10, tzinfo=timezone.utc)


def test_a_schema_2_journal_gets_the_alert_tables_and_keeps_its_rows(tmp_path):
    path = tmp_path / "journal.sqlite"
    j = Journal(path)
    j.record_decision(T, "usf-sam", "mode", "manual")
    j.close()
    db = sqlite3.connect(path)
    db.executescript("DROP TABLE alert_deliveries; DROP TABLE alerts;"
                     "UPDATE meta SET value = '2' WHERE key = 'schema_version';")
    db.close()
    j = Journal(path)
    try:
        assert SCHEMA_VERSION == 3
        assert j._db.execute("SELECT value FROM meta WHERE key = 'schema_version'").fetchone()[0] == "3"
        assert [d["reason"] for d in j.decisions("usf-sam")] == ["manual"]
        alert_id = j.record_alert("usf-sam", "overdue", "overdue", "7", "raised", "late", T, {}, ["mail"])
        assert [(d["channel"], d["state"]) for d in j.pending_deliveries()] == [("mail", "pending")]
        assert j.alerts()[0]["id"] == alert_id
    finally:
        j.close()


def test_open_alerts_are_the_newest_message_of_each_trouble_not_cleared(tmp_path):
    j = Journal(tmp_path / "journal.sqlite")
    try:
        j.record_alert("usf-sam", "overdue", "overdue", "7", "raised", "late", T, {}, [])
        j.record_alert("usf-sam", "overdue", "overdue", "7", "reminder", "still late", T + timedelta(hours=2), {}, [])
        j.record_alert("usf-sam", "abort", "abort", "9", "raised", "abort", T, {}, [])
        j.record_alert("usf-sam", "abort", "abort", "9", "cleared", "normal again", T + timedelta(hours=4), {}, [])
        j.record_alert("usf-sam", "test", "test", "x", "raised", "a test", T, {}, [])
        j.record_alert("unit_1033", "health", "limit:m_vacuum", "", "raised", "vacuum", T, {"sensor": "m_vacuum"}, [])
        assert [(a["glider"], a["key"], a["state"]) for a in j.open_alerts()] == [
            ("usf-sam", "overdue", "reminder"), ("unit_1033", "limit:m_vacuum", "raised")]
        [vacuum] = j.open_alerts("unit_1033")
        assert vacuum["details"] == {"sensor": "m_vacuum"}
    finally:
        j.close()
