"""The engine's heartbeat file: written whole, read back, and still found where an older engine put it."""
from __future__ import annotations

import json

from engine.journal.heartbeat import OLD_FOLDER, heartbeat_path, read_heartbeat, write_heartbeat


def test_a_beat_is_read_back(tmp_path):
    path = heartbeat_path(tmp_path, "usf-sam")
    assert read_heartbeat(path) is None
    assert write_heartbeat(path, {"glider": "usf-sam", "time": "2023-03-10T08:52:00Z"})
    assert read_heartbeat(path) == {"glider": "usf-sam", "time": "2023-03-10T08:52:00Z"}
    assert [p.name for p in path.parent.iterdir()] == ["usf-sam.json"]     # no temporary file left


def test_the_last_beat_of_an_older_engine_is_still_read(tmp_path):
    old = tmp_path / OLD_FOLDER / "usf-sam.json"
    old.parent.mkdir()
    old.write_text(json.dumps({"glider": "usf-sam", "time": "2023-03-10T08:00:00Z"}))
    path = heartbeat_path(tmp_path, "usf-sam")
    assert read_heartbeat(path)["time"] == "2023-03-10T08:00:00Z"
    write_heartbeat(path, {"glider": "usf-sam", "time": "2023-03-10T09:00:00Z"})   # the new one wins
    assert read_heartbeat(path)["time"] == "2023-03-10T09:00:00Z"


def test_a_beat_that_cannot_be_written_is_false_not_an_error(tmp_path):
    (tmp_path / "heartbeat").write_text("a file where the folder should be")
    assert write_heartbeat(heartbeat_path(tmp_path, "usf-sam"), {"glider": "usf-sam"}) is False
