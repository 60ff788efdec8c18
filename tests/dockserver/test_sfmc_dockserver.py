"""SfmcDockserver against the stand-in SFMC web API (tests/sfmc_server.py, a process of its own on 127.0.0.1).

The stand-in serves a folder tree of this machine, so the tests write the dockserver's
side directly (a new log, a renamed file keeping its time) and count the requests
GENIoS made (its /_stats), which is what a poll costs an operator's SFMC.
"""
from __future__ import annotations

import hashlib
import os
import time

import pytest

from engine.dockserver import sfmc as sfmc_module
from engine.dockserver.base import Dockserver, DockserverError, RemoteFileMissing, UploadVerifyError
from engine.dockserver.sfmc import STAGING_PREFIX, SfmcDockserver
from engine.dockserver.sfmc_settings import SfmcConfig
from engine.dockserver.watch import LogWatcher

GLIDER = "unit_1033"
GOTO = "goto_l10.ma"
NEW_GOTO = b"behavior_name=goto_list\n<start:waypoints>\n-8010.500 3124.000\n<end:waypoints>\n"
LOG = f"{GLIDER}_20250126T072155_network_net_0.log"
LISTING = "GET glider-folder-file-listing"
DOWNLOAD = "GET download-glider-file"
PUT = "PUT upload-glider-files"


class Remote:
    def __init__(self, server, timeout_s: float = 3.0, **changes):
        self.server = server
        self.glider_dir = server.glider(GLIDER)
        self.cfg = SfmcConfig(url=server.url, client_id_env="SFMC_CLIENT_ID", secret_env="SFMC_SECRET",
                              timeout_s=timeout_s, **changes)
        self.opened: list[SfmcDockserver] = []

    def connect(self, **changes) -> SfmcDockserver:
        from dataclasses import replace

        ds = SfmcDockserver(replace(self.cfg, **changes), GLIDER)
        self.opened.append(ds)
        return ds

    def folder(self, name: str):
        return self.glider_dir / name

    def count(self, kind: str) -> int:
        return self.server.count(GLIDER, kind)

    def fault(self, kind: str, **how) -> None:
        """The stand-in misbehaves this way for this glider's requests (`match`, `count`: how many, -1 for all)."""
        self.server.control(faults=[{"kind": kind, "glider": GLIDER, "count": 1, **how}])

    def upload_refused(self, kind: str, match: str, error=DockserverError) -> str:
        """A fresh backend's upload of NEW_GOTO with one `kind` fault on its `match` request: what it raised."""
        ds = self.connect()
        self.fault(kind, match=match)
        with pytest.raises(error) as err:
            ds.upload_to_glider(GOTO, NEW_GOTO)
        return str(err.value)


@pytest.fixture
def remote(tmp_path, make_sfmc):
    r = Remote(make_sfmc(tmp_path / "sfmc"))
    yield r
    for ds in r.opened:
        ds.close()


def _age(path, minutes: float) -> None:
    t = time.time() - minutes * 60
    os.utime(path, (t, t))


def test_is_a_dockserver_that_finds_its_glider(remote):
    ds = remote.connect()
    assert isinstance(ds, Dockserver)
    assert ds.location == f"SFMC 127.0.0.1:{remote.server.port} glider {GLIDER}"
    assert ds.glider_state == "disconnected" and isinstance(ds.glider_id, int)


def test_an_unknown_glider_is_named_in_one_line(remote):
    with pytest.raises(DockserverError) as err:
        SfmcDockserver(remote.cfg, "unit_9999")
    assert "SFMC has no glider named unit_9999" in str(err.value) and "\n" not in str(err.value)


def test_a_grown_log_is_downloaded_again_and_the_watcher_gets_only_its_new_bytes(remote):
    logs = remote.folder("logs")
    (logs / LOG).write_bytes(b"Vehicle Name: unit_1033\r\n")
    (logs / "notes.txt").write_text("not a log")
    ds = remote.connect()
    watcher = LogWatcher(ds)
    first = watcher.poll()
    assert first.bytes_read == len(b"Vehicle Name: unit_1033\r\n")
    downloads = remote.count(DOWNLOAD)
    assert downloads == 1

    idle = watcher.poll()
    assert idle.bytes_read == 0 and remote.count(DOWNLOAD) == downloads     # unchanged: listed, not downloaded

    line = b"Curr Time: Sun Jan 26 11:59:40 2025 MT:  263958\r\n"
    with open(logs / LOG, "ab") as f:
        f.write(line)
    grown = watcher.poll()
    assert grown.bytes_read == len(line)                 # the parser is fed the new line only
    assert remote.count(DOWNLOAD) == downloads + 1       # the whole file once (the API has no ranges)
    assert ds.read_log(LOG, 14) == b"unit_1033\r\n" + line


def test_an_idle_poll_is_one_listing_request_however_many_logs(remote):
    logs = remote.folder("logs")
    for i in range(45):        # three pages of 20
        f = logs / f"{GLIDER}_202501{i % 28 + 1:02d}T{i:02d}0000_network_net_0.log"
        f.write_bytes(b"x" * 100)
        _age(f, 60 * 24 + i)
    ds = remote.connect(full_listing_every=1000)
    assert len(ds.list_logs()) == 45             # the first listing is whole: three pages (and page 0 again)
    before = remote.server.stats()
    for _ in range(5):
        assert len(ds.list_logs()) == 45
    after = remote.server.stats()
    assert after[f"{GLIDER} {LISTING}"] - before[f"{GLIDER} {LISTING}"] == 5
    assert {k: v for k, v in after.items() if k != f"{GLIDER} {LISTING}"} == \
           {k: v for k, v in before.items() if k != f"{GLIDER} {LISTING}"}     # nothing else was asked


def test_a_file_changed_in_the_same_minute_as_the_cutoff_is_seen(remote):
    logs = remote.folder("logs")
    (logs / LOG).write_bytes(b"one\r\n")
    ds = remote.connect(full_listing_every=1000)
    assert [f.size for f in ds.list_logs()] == [5]
    with open(logs / LOG, "ab") as f:        # same minute, most likely; a later one is seen anyway
        f.write(b"two\r\n")
    assert [f.size for f in ds.list_logs()] == [10]


def test_a_renamed_8_3_name_that_kept_its_old_time_is_found_by_the_next_whole_listing(remote):
    logs = remote.folder("logs")
    (logs / LOG).write_bytes(b"newest\r\n")
    ds = remote.connect(full_listing_every=4)
    assert [f.name for f in ds.list_logs()] == [LOG]
    short = logs / "01230045.log"
    short.write_bytes(b"older connection\r\n")
    _age(short, 120)            # the glider's clock, or a copy that kept the time: before the cutoff
    long_name = f"{GLIDER}_20250126T050000_network_net_0.log"
    os.rename(short, logs / long_name)
    seen = [sorted(f.name for f in ds.list_logs()) for _ in range(4)]
    assert seen[-1] == sorted([LOG, long_name])       # within full_listing_every polls


def test_a_file_stamped_ahead_of_the_servers_clock_does_not_hide_later_changes(remote):
    logs = remote.folder("logs")
    ahead = logs / f"{GLIDER}_20990101T000000_network_net_0.log"
    ahead.write_bytes(b"glider clock says 2099\r\n")
    t = time.time() + 3 * 86400
    os.utime(ahead, (t, t))
    ds = remote.connect(full_listing_every=1000)
    assert len(ds.list_logs()) == 1
    (logs / LOG).write_bytes(b"a new connection\r\n")
    assert sorted(f.name for f in ds.list_logs()) == sorted([LOG, ahead.name])


def test_upload_is_read_back_and_checked_then_withdrawn_by_delete(remote):
    ds = remote.connect()
    digest = ds.upload_to_glider(GOTO, NEW_GOTO)
    assert digest == hashlib.sha256(NEW_GOTO).hexdigest()
    assert (remote.folder("to-glider") / GOTO).read_bytes() == NEW_GOTO
    assert remote.count(DOWNLOAD) == 1           # the read-back
    assert ds.read_to_glider(GOTO) == NEW_GOTO
    assert ds.withdraw_from_to_glider(GOTO) is True
    assert not (remote.folder("to-glider") / GOTO).exists()
    assert ds.withdraw_from_to_glider(GOTO) is False
    assert ds.read_to_glider(GOTO) is None


def test_the_queued_file_is_listed_each_poll_and_downloaded_only_when_it_changed(remote):
    ds = remote.connect()
    ds.upload_to_glider(GOTO, NEW_GOTO)
    time.sleep(2.1)      # a download vouches for a listed time once that second is over (whole-second times)
    ds.read_to_glider(GOTO)
    downloads = remote.count(DOWNLOAD)
    for _ in range(3):
        assert ds.read_to_glider(GOTO) == NEW_GOTO
    assert remote.count(DOWNLOAD) == downloads


def test_the_engines_own_files_live_in_from_glider_and_an_emptied_one_is_gone(remote):
    ds = remote.connect()
    ds.write_staging("lease.json", b'{"engine_id": "x"}')
    assert (remote.folder("from-glider") / f"{STAGING_PREFIX}lease.json").read_bytes() == b'{"engine_id": "x"}'
    assert ds.read_staging("lease.json") == b'{"engine_id": "x"}'
    ds.remove_staging("lease.json")      # the API deletes nothing in from-glider: emptied instead
    assert ds.read_staging("lease.json") is None
    assert ds.read_staging("never-written") is None
    assert not any(remote.folder("to-glider").iterdir())


def test_the_write_check_leaves_nothing_in_to_glider_and_is_refused_while_the_glider_is_connected(remote):
    ds = remote.connect()
    ds.probe_to_glider()
    assert list(remote.folder("to-glider").iterdir()) == []
    remote.server.control(state={GLIDER: "connected"})
    ds = remote.connect()
    with pytest.raises(DockserverError) as err:
        ds.probe_to_glider()
    assert "while glider unit_1033 is connected" in str(err.value)
    assert remote.count(PUT) == 1


def test_an_archived_goto_file_is_listed_and_read(remote):
    archived = remote.folder("archive") / f"20250126T120000_{GOTO}"
    archived.write_bytes(NEW_GOTO)
    ds = remote.connect()
    assert [f.name for f in ds.list_archive()] == [archived.name]
    assert ds.read_archive(archived.name) == NEW_GOTO
    with pytest.raises(RemoteFileMissing):
        ds.read_archive("20250101T000000_gone.ma")


# ---------------------------------------------------------------------------- faults


def test_an_expired_token_signs_in_once_more(remote):
    (remote.folder("logs") / LOG).write_bytes(b"x\r\n")
    ds = remote.connect()
    remote.server.control(token_ttl_s=0)       # every token issued is expired from now on
    with pytest.raises(DockserverError) as err:
        ds.list_logs()
    assert "401" in str(err.value) and remote.server.count("", "POST signin") == 2     # once more, not a storm
    remote.server.control(token_ttl_s=3600)
    assert [f.name for f in ds.list_logs()] == [LOG]
    assert remote.server.count("", "POST signin") == 3


def test_wrong_credentials_are_one_line_naming_the_settings_never_the_secret(remote, monkeypatch):
    monkeypatch.setenv("SFMC_SECRET", "not-the-secret-3141")
    with pytest.raises(DockserverError) as err:
        remote.connect()
    text = str(err.value)
    assert "refused the client id and secret" in text and "secret_*" in text and "\n" not in text
    assert "not-the-secret-3141" not in text and remote.server.secret not in text


def test_a_missing_secret_variable_is_named(remote, monkeypatch):
    monkeypatch.delenv("SFMC_SECRET")
    with pytest.raises(DockserverError) as err:
        remote.connect()
    assert "environment variable SFMC_SECRET is not set (dockserver.sfmc.secret_env)" in str(err.value)


def test_a_short_429_is_waited_out_within_the_call(remote):
    ds = remote.connect()
    remote.fault("429", count=2, retry_ms=200)
    assert ds.list_logs() == []
    assert remote.count(LISTING) == 3


def test_a_long_429_holds_this_gliders_requests_back_until_then(remote):
    other = remote.server.glider("unit_2000")
    (other / "logs" / "unit_2000_20250126T072155_network_net_0.log").write_bytes(b"x\r\n")
    ds = remote.connect()
    remote.fault("429", retry_ms=30_000)
    with pytest.raises(DockserverError) as err:
        ds.list_logs()
    assert "asked to wait 30.0 s (rate limit, 429)" in str(err.value)
    asked = remote.count(LISTING)
    for _ in range(3):          # the cycle rebuilds the backend: none of them asks the server
        with pytest.raises(DockserverError):
            remote.connect().list_logs()
    assert remote.count(LISTING) == asked
    neighbour = SfmcDockserver(remote.cfg, "unit_2000")       # another glider is not held back
    assert len(neighbour.list_logs()) == 1
    neighbour.close()


@pytest.mark.parametrize("kind, delay_s", [("500", 0), ("empty200", 0), ("drop_before", 0), ("freeze", 5),
                                           ("drip", 0.3)])
def test_a_failing_listing_is_one_line_and_the_backend_is_not_reused(remote, kind, delay_s):
    ds = remote.connect(timeout_s=1.0)
    remote.fault(kind, match="listing", delay_s=delay_s)
    with pytest.raises(DockserverError) as err:
        ds.list_logs()
    assert "\n" not in str(err.value) and "listing unit_1033/logs" in str(err.value)
    with pytest.raises(DockserverError):
        ds.list_logs()               # broken for good: the cycle builds a new one
    sfmc_module._BACKOFFS.clear()
    assert remote.connect().list_logs() == []


def test_a_listing_that_changes_between_pages_is_read_again_then_given_up(remote):
    logs = remote.folder("logs")
    for i in range(25):
        (logs / f"{GLIDER}_202501{i + 1:02d}T000000_network_net_0.log").write_bytes(b"x")
    remote.fault("shift_pages", match="listing")
    ds = remote.connect()
    assert len(ds.list_logs()) == 26          # read again once, whole
    remote.fault("shift_pages", match="listing", count=-1)
    ds = remote.connect(full_listing_every=1)
    with pytest.raises(DockserverError) as err:
        ds.list_logs()
    assert "changed while it was read page by page" in str(err.value)


def test_an_upload_whose_answer_never_came_is_not_sent_again_when_it_landed(remote):
    assert "whether it was done is not known" in remote.upload_refused("drop_after", "upload")
    sfmc_module._BACKOFFS.clear()
    again = remote.connect()
    assert again.upload_to_glider(GOTO, NEW_GOTO) == hashlib.sha256(NEW_GOTO).hexdigest()
    assert remote.count(PUT) == 1             # read to-glider, found it there: no second PUT


def test_an_upload_whose_answer_never_came_and_did_not_land_waits_before_a_second(remote):
    remote.upload_refused("drop_before", "upload")
    sfmc_module._BACKOFFS.clear()
    with pytest.raises(DockserverError) as err:
        remote.connect().upload_to_glider(GOTO, NEW_GOTO)
    assert "not uploading twice" in str(err.value)
    assert remote.count(PUT) == 1
    for unknown in sfmc_module._UNKNOWN.values():
        unknown.at -= 60.0                     # long enough ago: it did not land
    assert remote.connect().upload_to_glider(GOTO, NEW_GOTO)
    assert remote.count(PUT) == 2 and (remote.folder("to-glider") / GOTO).read_bytes() == NEW_GOTO


def test_a_delete_whose_answer_never_came_is_decided_by_listing_to_glider(remote):
    ds = remote.connect()
    ds.upload_to_glider(GOTO, NEW_GOTO)
    remote.fault("drop_after", match="delete")
    assert ds.withdraw_from_to_glider(GOTO) is True
    assert remote.count("DELETE delete-glider-file") == 1


def test_a_read_back_that_differs_is_not_verified(remote):
    assert "read back differs from the upload" in remote.upload_refused("corrupt", "download", UploadVerifyError)


def test_an_empty_200_for_the_queued_file_is_never_taken_for_an_empty_goto_file(remote):
    ds = remote.connect()
    ds.upload_to_glider(GOTO, NEW_GOTO)
    remote.fault("empty200", match="download")
    with pytest.raises(DockserverError) as err:
        ds.read_to_glider(GOTO)
    assert f"0 bytes came, the listing says {len(NEW_GOTO)}" in str(err.value)
    sfmc_module._BACKOFFS.clear()
    assert remote.connect().read_to_glider(GOTO) == NEW_GOTO
