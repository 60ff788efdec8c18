"""SftpDockserver against a real OpenSSH server on 127.0.0.1: the Dockserver promises, over SFTP.

Every test talks to a real sshd (tests/sshd.py) through a TCP relay (tests/tcp_relay.py)
that counts the bytes on the wire. The tree it serves is a folder of this machine, so
the tests write the dockserver's side directly and look at what GENIoS left there.
"""
from __future__ import annotations

import hashlib
import os
import stat
import time
from dataclasses import replace
from pathlib import Path

import pytest

from engine.dockserver.base import Dockserver, DockserverError, RemoteFileError, RemoteFileMissing
from engine.dockserver.watch import LogWatcher
from engine.dockserver.base import STAGING
from engine.dockserver.listing import SETTLE_S
from engine.dockserver.sftp import SftpDockserver
from engine.dockserver.ssh import SshConfig
from tests.folder_events import FolderEvents

GLIDER = "unit_1033"
GOTO = "goto_l10.ma"
OLD_GOTO = b"behavior_name=goto_list\n# old plan\n<start:waypoints>\n-8008.000 3124.000\n<end:waypoints>\n"
NEW_GOTO = OLD_GOTO.replace(b"old plan", b"new plan").replace(b"-8008.000", b"-8010.500")
FIRST_LOG = f"{GLIDER}_20250126T072155_network_net_0.log"
SECOND_LOG = f"{GLIDER}_20250126T115841_network_net_0.log"


class Remote:
    """A dockserver tree served by a real sshd, and how GENIoS reaches it (through a counting relay)."""

    def __init__(self, root: Path, sshd, relay, timeout_s: float = 3.0):
        self.root, self.sshd, self.relay = root, sshd, relay
        self.glider_dir = root / GLIDER
        for sub in ("logs", "to-glider", "from-glider", "archive"):
            (self.glider_dir / sub).mkdir(parents=True, exist_ok=True)
        sshd.pin_host_key(relay.port)
        self.ssh = SshConfig(host="127.0.0.1", port=relay.port, user=sshd.user, key_file=sshd.client_key,
                             known_hosts=sshd.known_hosts, timeout_s=timeout_s, reconnect_max_s=1.0)
        self.opened: list[SftpDockserver] = []

    def connect(self, **changes) -> SftpDockserver:
        ds = SftpDockserver(replace(self.ssh, **changes), self.root, GLIDER)
        self.opened.append(ds)
        return ds

    def folder(self, name: str) -> Path:
        return self.glider_dir / name


@pytest.fixture
def remote(tmp_path, make_sshd, make_relay):
    server = make_sshd()
    r = Remote(tmp_path / "gliders", server, make_relay(server.port))
    yield r
    for ds in r.opened:
        ds.close()


def test_is_a_dockserver_named_by_where_it_is(remote):
    ds = remote.connect()
    assert isinstance(ds, Dockserver)
    assert ds.location == f"{remote.sshd.user}@127.0.0.1:{remote.relay.port}:{remote.glider_dir}"
    assert ds.host_key.startswith("ssh-ed25519 SHA256:")


def test_lists_logs_by_name_and_reads_only_what_was_appended(remote):
    logs = remote.folder("logs")
    (logs / SECOND_LOG).write_bytes(b"second connection\r\n")
    (logs / FIRST_LOG).write_bytes(b"Vehicle Name: unit_1033\r\n")
    (logs / "notes.txt").write_text("not a log")
    (logs / "folder.log").mkdir()
    ds = remote.connect()
    listed = ds.list_logs()
    assert [f.name for f in listed] == [FIRST_LOG, SECOND_LOG]
    assert listed[0].size == len(b"Vehicle Name: unit_1033\r\n")
    assert ds.read_log(FIRST_LOG, 14) == b"unit_1033\r\n"
    assert ds.read_log(FIRST_LOG, 1000) == b""

    line = b"Curr Time: Sun Jan 26 11:59:40 2025 MT:  263958\r\n"
    with open(logs / SECOND_LOG, "ab") as f:
        f.write(line)
    grown = ds.list_logs()[1]      # the newest log is stat'ed on every poll
    assert grown.size == len(b"second connection\r\n") + len(line)
    before = remote.relay.counted()
    assert ds.read_log(SECOND_LOG, len(b"second connection\r\n")) == line
    assert remote.relay.counted() - before < 1500     # the new line, not the file again


def test_a_file_added_in_the_same_second_as_a_listing_is_not_missed(remote):
    """SFTP mtimes are whole seconds: a folder changed twice within one second looks unchanged."""
    logs = remote.folder("logs")
    (logs / FIRST_LOG).write_bytes(b"one\r\n")
    ds = remote.connect()
    stamp = os.stat(logs).st_mtime
    assert [f.name for f in ds.list_logs()] == [FIRST_LOG]
    (logs / SECOND_LOG).write_bytes(b"two\r\n")
    os.utime(logs, (stamp, stamp))   # as if in the same second: the folder's stamp is unchanged
    deadline = time.monotonic() + 3 * SETTLE_S
    while time.monotonic() < deadline and len(ds.list_logs()) < 2:
        time.sleep(0.2)
    assert [f.name for f in ds.list_logs()] == [FIRST_LOG, SECOND_LOG]


def test_an_idle_poll_costs_the_same_with_3_or_300_logs(remote):
    logs = remote.folder("logs")
    ds = remote.connect()

    def idle_poll_bytes() -> int:
        ds.list_logs()
        time.sleep(SETTLE_S)     # the listing is vouched for once a second has passed since the change
        ds.list_logs()
        costs = []
        for _ in range(3):     # the least of three: SSH flow control may add a window adjust to one
            before = remote.relay.counted()
            ds.list_logs()
            costs.append(remote.relay.counted() - before)
        return min(costs)

    for i in range(3):
        (logs / f"{GLIDER}_202501{i + 1:02d}T000000_network_net_0.log").write_bytes(b"x" * 50_000)
    few = idle_poll_bytes()
    for i in range(3, 300):
        (logs / f"{GLIDER}_2025{i // 28 + 1:02d}{i % 28 + 1:02d}T000000_network_net_0.log").write_bytes(b"x" * 50_000)
    many = idle_poll_bytes()
    assert len(ds.list_logs()) == 300
    assert many == few and many < 1000     # a stat of logs/ and of the newest log, whatever else is there


def test_a_log_that_vanished_is_named_in_the_error(remote):
    ds = remote.connect()
    with pytest.raises(RemoteFileMissing) as err:
        ds.read_log("unit_1033_gone.log", 0)
    assert str(remote.folder("logs") / "unit_1033_gone.log") in str(err.value) and "\n" not in str(err.value)
    assert ds.list_logs() == []      # one file's trouble leaves the session usable


def test_upload_renames_a_finished_file_into_to_glider_and_reads_it_back(remote):
    ds = remote.connect()
    to_glider = remote.folder("to-glider")
    events = FolderEvents(to_glider)
    digest = ds.upload_to_glider(GOTO, NEW_GOTO)
    assert digest == hashlib.sha256(NEW_GOTO).hexdigest()
    assert (to_glider / GOTO).read_bytes() == NEW_GOTO and ds.read_to_glider(GOTO) == NEW_GOTO
    assert events.names() == [("moved in", GOTO)]     # never written inside to-glider
    assert os.listdir(to_glider) == [GOTO]
    staging = remote.glider_dir / STAGING
    assert os.stat(staging).st_dev == os.stat(to_glider).st_dev and os.listdir(staging) == []


def test_upload_replaces_an_existing_goto_atomically(remote):
    final = remote.folder("to-glider") / GOTO
    final.write_bytes(OLD_GOTO)
    ds = remote.connect()
    with open(final, "rb") as reader_of_old:     # e.g. the dockserver starting to send it
        events = FolderEvents(remote.folder("to-glider"))
        ds.upload_to_glider(GOTO, NEW_GOTO)
        assert reader_of_old.read() == OLD_GOTO
    assert final.read_bytes() == NEW_GOTO
    assert events.names() == [("moved in", GOTO)]


def test_leftovers_of_a_cut_upload_are_cleared_by_the_next(remote):
    staging = remote.glider_dir / STAGING
    staging.mkdir()
    (staging / f"{GOTO}.deadbeef.tmp").write_bytes(NEW_GOTO[:10])
    remote.connect().upload_to_glider(GOTO, NEW_GOTO)
    assert os.listdir(staging) == []


def test_a_rename_that_cannot_replace_leaves_nothing_staged(remote):
    (remote.folder("to-glider") / GOTO).mkdir()     # in the way: rename cannot replace a folder
    ds = remote.connect()
    with pytest.raises(RemoteFileError) as err:
        ds.upload_to_glider(GOTO, NEW_GOTO)
    assert f"cannot move {GOTO} into {remote.folder('to-glider')}" in str(err.value)
    assert "to-glider left unchanged" in str(err.value)
    assert os.listdir(remote.glider_dir / STAGING) == []
    assert ds.list_logs() == []


def test_a_queued_file_changed_by_someone_else_is_read_again(remote):
    final = remote.folder("to-glider") / GOTO
    final.write_bytes(OLD_GOTO)
    ds = remote.connect()
    assert ds.read_to_glider(GOTO) == OLD_GOTO
    time.sleep(SETTLE_S)
    assert ds.read_to_glider(GOTO) == OLD_GOTO      # now vouched for by its stamp: not read again
    final.write_bytes(NEW_GOTO[: len(OLD_GOTO)])    # same size, written by hand
    os.utime(final, (os.stat(final).st_mtime + 2,) * 2)
    assert ds.read_to_glider(GOTO) == NEW_GOTO[: len(OLD_GOTO)]
    final.unlink()
    assert ds.read_to_glider(GOTO) is None


def test_withdraw_and_the_engines_own_small_files(remote):
    ds = remote.connect()
    assert ds.withdraw_from_to_glider(GOTO) is False
    ds.upload_to_glider(GOTO, NEW_GOTO)
    assert ds.withdraw_from_to_glider(GOTO) is True and not (remote.folder("to-glider") / GOTO).exists()
    assert ds.read_staging("lease.json") is None
    ds.write_staging("lease.json", b'{"engine_id": "a"}')
    assert ds.read_staging("lease.json") == b'{"engine_id": "a"}'
    ds.write_staging("lease.json", b'{"engine_id": "b"}')
    assert ds.read_staging("lease.json") == b'{"engine_id": "b"}'
    assert os.listdir(remote.glider_dir / STAGING) == ["lease.json"]     # written by rename, no leftovers
    ds.remove_staging("lease.json")
    ds.remove_staging("lease.json")
    assert ds.read_staging("lease.json") is None


def test_archive_is_listed_and_read(remote):
    archive = remote.folder("archive")
    (archive / f"20250126T072301_{GOTO}").write_bytes(NEW_GOTO)
    ds = remote.connect()
    [sent] = ds.list_archive()
    assert sent.name == f"20250126T072301_{GOTO}" and sent.size == len(NEW_GOTO)
    assert ds.read_archive(sent.name) == NEW_GOTO


def test_the_write_probe_leaves_nothing_behind(remote):
    ds = remote.connect()
    events = FolderEvents(remote.folder("to-glider"))
    ds.probe_to_glider()
    assert os.listdir(remote.folder("to-glider")) == [] and os.listdir(remote.glider_dir / STAGING) == []
    assert all(name.startswith(".genios-write-check") for _, name in events.names())  # a folder, never a file


@pytest.mark.slow
def test_the_watcher_over_a_slow_link_gets_the_whole_log_in_pieces(remote, real_logs):
    """A 4 KB/s link: each read hands over what it could within the deadline; the next poll goes on."""
    (remote.folder("logs") / real_logs[0].name).write_bytes(real_logs[0].read_bytes())
    ds = remote.connect(timeout_s=2.0)
    watcher = LogWatcher(ds)
    size = real_logs[0].stat().st_size
    remote.relay.throttle(4096)
    found, polls = [], 0
    while watcher.file_states().get(real_logs[0].name, ("", 0))[1] < size and polls < 40:
        found += watcher.poll().surfacings
        polls += 1
    remote.relay.forward()
    assert watcher.file_states()[real_logs[0].name][1] == size
    assert polls > 2 and found        # several polls, each within its deadline, and the surfacing came out


@pytest.fixture
def real_logs(dialog_logs) -> list[Path]:
    return [dialog_logs / FIRST_LOG, dialog_logs / SECOND_LOG]


# ------------------------------------------------------------------------------ refusing to connect


def test_an_unknown_host_key_is_refused_naming_the_host_and_what_to_do(remote):
    remote.sshd.known_hosts.write_text("")
    with pytest.raises(DockserverError) as err:
        remote.connect()
    text = str(err.value)
    assert f"127.0.0.1:{remote.relay.port}" in text and "is not in" in text and str(remote.sshd.known_hosts) in text
    assert f"ssh-keyscan -p {remote.relay.port} 127.0.0.1" in text and "\n" not in text


def test_a_changed_host_key_is_refused(remote):
    remote.sshd.restart_with_new_host_key()
    remote.relay.target = ("127.0.0.1", remote.sshd.port)
    with pytest.raises(DockserverError) as err:
        remote.connect()
    assert "host key has CHANGED" in str(err.value) and "refusing to connect" in str(err.value)


def test_a_key_the_server_does_not_accept_is_named(remote):
    remote.sshd.revoke()
    with pytest.raises(DockserverError) as err:
        remote.connect()
    assert f"refused key {remote.sshd.client_key}" in str(err.value) and "authorized_keys" in str(err.value)


@pytest.mark.parametrize("setting, words", [
    ("key_file", "key file {path} does not exist (ssh.key_file)"),
    ("known_hosts", "known_hosts file {path} does not exist (ssh.known_hosts)"),
])
def test_a_missing_local_file_is_one_line(remote, tmp_path, setting, words):
    path = tmp_path / "nowhere"
    with pytest.raises(DockserverError) as err:
        remote.connect(**{setting: path})
    assert words.format(path=path) in str(err.value) and "\n" not in str(err.value)


def test_a_known_hosts_file_with_bytes_that_are_not_text_is_one_line_naming_it(remote, tmp_path):
    damaged = tmp_path / "known_hosts"
    damaged.write_bytes(remote.sshd.known_hosts.read_bytes()[:40] + b"\xff\xfe\x00garbage\n")
    with pytest.raises(DockserverError) as err:
        remote.connect(known_hosts=damaged)
    assert str(err.value) == (f"{remote.sshd.user}@127.0.0.1:{remote.relay.port}: known_hosts file {damaged} is not "
                              "UTF-8 text (at byte 40): it must be an OpenSSH known_hosts file (ssh.known_hosts)")


def test_a_key_with_a_passphrase_is_refused_with_the_reason(remote, tmp_path):
    import subprocess

    key = tmp_path / "locked"
    subprocess.run(["ssh-keygen", "-q", "-t", "ed25519", "-N", "secret", "-f", str(key)], check=True)
    with pytest.raises(DockserverError) as err:
        remote.connect(key_file=key)
    assert "needs a passphrase" in str(err.value)


def test_a_missing_glider_folder_is_named(remote):
    ds_root = remote.root
    (ds_root / "other").mkdir()
    with pytest.raises(DockserverError) as err:
        SftpDockserver(remote.ssh, ds_root, "other")
    assert "dockserver folder" in str(err.value) and "other/logs is missing" in str(err.value)
    with pytest.raises(DockserverError) as err:
        SftpDockserver(remote.ssh, ds_root / "nowhere", GLIDER)
    assert f"dockserver folder {ds_root / 'nowhere'} does not exist" in str(err.value)


def test_reconnecting_backs_off_instead_of_hammering_a_failing_server(remote):
    remote.relay.close()            # every connection closed at once: the server is in trouble
    with pytest.raises(DockserverError) as first:
        remote.connect()
    assert remote.relay.accepted == 1 and "closed the connection" in str(first.value)
    with pytest.raises(DockserverError) as again:   # a pilot's `poll` right after: no new attempt
        remote.connect()
    assert remote.relay.accepted == 1
    assert "waiting before reconnecting (1 failed attempt in a row; last:" in str(again.value)
    remote.relay.forward()
    time.sleep(remote.ssh.reconnect_max_s)          # at most reconnect_max_s later it tries again
    assert remote.connect().list_logs() == [] and remote.relay.accepted == 2


def test_a_black_holed_call_returns_at_its_deadline_and_the_connection_is_never_reused(remote, timings):
    ds = remote.connect(timeout_s=1.0)
    remote.relay.freeze()
    started = time.monotonic()
    with pytest.raises(DockserverError) as err:
        ds.list_logs()                              # without the deadline it would wait for ever
    waited = time.monotonic() - started
    assert "no answer within 1 s (connection dropped)" in str(err.value)
    accepted = remote.relay.accepted
    started = time.monotonic()
    with pytest.raises(DockserverError) as again:
        ds.read_to_glider(GOTO)                     # the broken session is not tried again
    ds.close()
    assert "listing" in str(again.value) and "connection dropped" in str(again.value)   # the first call's fault
    assert remote.relay.accepted == accepted        # nor a new one opened behind the pilot's back
    timings("a call on the broken session", time.monotonic() - started,
            "the black-holed call it follows (deadline 1 s)", waited, 1.0)


# ---------------------------------------------------------------------------- files that are not files


def test_a_named_pipe_in_to_glider_is_refused_before_the_server_opens_it(remote):
    fifo = remote.folder("to-glider") / GOTO
    os.mkfifo(fifo)
    ds = remote.connect()
    with pytest.raises(RemoteFileError) as err:
        ds.read_to_glider(GOTO)     # sftp-server would block opening it, and the session with it
    assert str(err.value) == (f"{remote.sshd.user}@127.0.0.1:{remote.relay.port}: cannot read queued file {fifo}: "
                              "is a named pipe, not a regular file")
    with pytest.raises(RemoteFileError, match="the goto_l10.ma there is a named pipe, not a regular file: refusing to "
                                              "replace it; to-glider left unchanged"):
        ds.upload_to_glider(GOTO, NEW_GOTO)
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    assert os.listdir(remote.glider_dir / STAGING) == []
    assert ds.list_logs() == []                 # the session carries on


def test_links_to_dev_zero_or_out_of_the_folder_are_never_read(remote, tmp_path):
    staging = remote.glider_dir / STAGING
    staging.mkdir()
    (staging / "lease.json").symlink_to("/dev/zero")
    outside = tmp_path / "elsewhere.ma"
    outside.write_bytes(OLD_GOTO)
    (remote.folder("to-glider") / GOTO).symlink_to(outside)
    ds = remote.connect()
    with pytest.raises(RemoteFileError, match=f"cannot read staging file {staging / 'lease.json'}: is a link to "
                                              f"/dev/zero, outside {remote.glider_dir}: not read"):
        ds.read_staging("lease.json")
    with pytest.raises(RemoteFileError, match=f"is a link to {outside}, outside {remote.glider_dir}"):
        ds.read_to_glider(GOTO)
    # A link that stays in the glider's folder is the dockserver's own business.
    (remote.folder("to-glider") / GOTO).unlink()
    (remote.folder("archive") / f"20250126T072301_{GOTO}").write_bytes(OLD_GOTO)
    (remote.folder("to-glider") / GOTO).symlink_to(Path("..") / "archive" / f"20250126T072301_{GOTO}")
    assert ds.read_to_glider(GOTO) == OLD_GOTO


def test_a_goto_file_far_too_big_is_refused_without_reading_it(remote):
    goto = remote.folder("to-glider") / GOTO
    with open(goto, "wb") as f:
        f.truncate(100_000_000)                 # 100 MB, sparse
    ds = remote.connect()
    before = remote.relay.counted()
    with pytest.raises(RemoteFileError, match=f"cannot read queued file {goto}: is 100 MB, larger than such a file "
                                              "can be \\(at most 16 KB\\): not read"):
        ds.read_to_glider(GOTO)
    assert remote.relay.counted() - before < 5000    # a stat, not the file
